"""Generators of the hostile documents of issue 9 and instruments that count work, shared by the
tests in this folder and by ``bench/owl_limits.py`` (which prints the time they take)."""

from __future__ import annotations

from collections.abc import Generator
from typing import Any

import rdflib

PREFIX = "@prefix : <http://e.org/#> .\n"
RDF_PREFIX = "@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .\n"


def exponential_blank_nodes(levels: int) -> bytes:
    """Issue 9, item 1, verbatim: each blank node points twice to the next one (707 bytes at 24
    levels; inlining each reference doubled the rendering per level: 300 MB)."""
    text = (
        "@prefix : <http://e.org/#> .\n:root :p _:b0 .\n"
        + "".join(f"_:b{i} :l _:b{i + 1} ; :r _:b{i + 1} .\n" for i in range(levels))
        + f'_:b{levels} :v "leaf" .'
    )
    return (text + "\n").encode()


def long_turtle_string(lines: int) -> bytes:
    """Issue 9, item 2: one ``\"\"\"...\"\"\"`` literal of many short lines (450,000 lines: 4.95 MB)."""
    body = "\n".join(f"line {i:05d}" for i in range(lines))
    return (PREFIX + ':s :p """' + body + '""" .\n').encode()


def long_turtle_string_value(lines: int) -> str:
    return "\n".join(f"line {i:05d}" for i in range(lines))


def shared_list(subjects: int, items: int) -> bytes:
    """Issue 9, item 3: one RDF list whose head every subject points to (1000 x 1000: about 20 KB).
    The head is a labelled blank node whose rest is a Turtle collection."""
    cells = " ".join(":i" for _ in range(items - 1))
    head = f"_:list rdf:first :i ; rdf:rest ( {cells} ) .\n"
    return (PREFIX + RDF_PREFIX + head + "".join(f":s{n} :p _:list .\n" for n in range(subjects))).encode()


class CountingGraph(rdflib.Graph):
    """A view of a graph (same store) that counts the triples its readers are handed: every rdflib
    accessor (``objects``, ``predicate_objects``, ``value``, iteration) goes through ``triples``."""

    reads = 0

    def triples(self, triple: Any) -> Generator[Any, None, None]:  # type: ignore[override]
        for found in super().triples(triple):
            self.reads += 1
            yield found


def counting_view(graph: rdflib.Graph) -> CountingGraph:
    return CountingGraph(store=graph.store, identifier=graph.identifier, namespace_manager=graph.namespace_manager)


def diff_output_bytes(diff: Any) -> int:
    """Everything a diff hands to a page or stores: readable statements and N-Triples."""
    return (
        sum(len(line) for line in diff.added)
        + sum(len(line) for line in diff.removed)
        + len(diff.added_ntriples)
        + len(diff.removed_ntriples)
    )
