"""Property: for any graph of blank-node DAGs with sharing, cycles and RDF lists shared by several
subjects, the rendering and the diff are at most a constant factor larger than the input, and the
work (triples read) is at most a constant factor more than its triples. Counted, not timed."""

from __future__ import annotations

import rdflib
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rdflib import RDF, BNode, Literal, URIRef
from rdflib.compare import isomorphic

from planner.owl.diff import graph_diff, graph_statements
from planner.owl.parsing import parse_rdf
from tests.owl.hostile import counting_view, diff_output_bytes

E = "http://e.org/#"
PREDICATES = [URIRef(E + name) for name in ("l", "r", "p", "q")]

# Output bytes per input byte (N-Triples) and triples read per triple. Measured on the issue's
# files: about 1.1 and 8; inlining a node reached twice made the first grow as 2^depth.
OUTPUT_FACTOR = 6
READ_FACTOR = 40


@st.composite
def graphs(draw: st.DrawFn) -> rdflib.Graph:
    graph = rdflib.Graph()
    graph.bind("", E)
    size = draw(st.integers(min_value=1, max_value=40))
    nodes = [BNode() for _ in range(size)]
    for i, node in enumerate(nodes):
        # edges only forward (a DAG), several to the same target allowed: that is sharing
        targets = draw(st.lists(st.integers(min_value=i + 1, max_value=size), max_size=3))
        for target in targets:
            predicate = draw(st.sampled_from(PREDICATES))
            graph.add((node, predicate, nodes[target] if target < size else Literal(f"leaf {i}")))
        if not targets:
            graph.add((node, PREDICATES[2], Literal(f"leaf {i}")))
    if draw(st.booleans()) and size > 1:  # a back edge: a blank-node cycle
        graph.add((nodes[-1], PREDICATES[3], nodes[draw(st.integers(min_value=0, max_value=size - 1))]))
    for lists in range(draw(st.integers(min_value=0, max_value=3))):
        cells = [BNode() for _ in range(draw(st.integers(min_value=1, max_value=30)))]
        for n, cell in enumerate(cells):
            graph.add((cell, RDF.first, URIRef(f"{E}item{n}") if n % 2 else nodes[n % size]))
            graph.add((cell, RDF.rest, cells[n + 1] if n + 1 < len(cells) else RDF.nil))
        for subject in range(draw(st.integers(min_value=1, max_value=20))):
            graph.add((URIRef(f"{E}s{lists}_{subject}"), PREDICATES[2], cells[0]))
    for subject in range(draw(st.integers(min_value=1, max_value=10))):
        target = draw(st.integers(min_value=0, max_value=size - 1))
        graph.add((URIRef(f"{E}root{subject}"), PREDICATES[0], nodes[target]))
    return graph


def _input_bytes(graph: rdflib.Graph) -> int:
    return len(graph.serialize(format="nt", encoding="utf-8"))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(graphs())
def test_rendering_is_linear_in_the_graph(graph):
    size = _input_bytes(graph)
    view = counting_view(graph)
    statements = graph_statements(view)
    rendered = sum(len(s.text) + sum(len(line) + 1 for line in s.triples) for g in statements.values() for s in g)
    assert rendered <= OUTPUT_FACTOR * size
    assert view.reads <= READ_FACTOR * len(graph)
    # every triple is carried by exactly one statement
    carried = [line for group in statements.values() for s in group for line in s.triples]
    assert len(carried) == len(set(carried)) == len(graph)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(graphs(), st.data())
def test_diffs_are_linear_and_exact(graph, data):
    # the same graph re-parsed (new blank-node ids) diffs empty unless it has a blank cycle, whose
    # labels are per parse by design
    again = parse_rdf(graph.serialize(format="nt"), format="nt")
    changed = rdflib.Graph()
    changed += again
    victim = data.draw(st.sampled_from(sorted(again, key=lambda t: t[1:] + (str(t[0]),))))
    changed.remove(victim)
    changed.add((URIRef(E + "new"), PREDICATES[1], Literal("added")))
    old, new = counting_view(graph), counting_view(changed)
    diff = graph_diff(old, new)
    assert diff_output_bytes(diff) <= OUTPUT_FACTOR * (_input_bytes(graph) + _input_bytes(changed))
    assert old.reads + new.reads <= READ_FACTOR * (len(graph) + len(changed))
    # the triple-level diff is exact: applied to the old graph's triples it gives the new graph
    old_lines = {line for group in graph_statements(graph).values() for s in group for line in s.triples}
    removed, added = set(diff.removed_ntriples.splitlines()), set(diff.added_ntriples.splitlines())
    assert diff.added_count == len(added) and diff.removed_count == len(removed)
    assert removed <= old_lines and not added & old_lines
    patched = rdflib.Graph().parse(data="\n".join((old_lines - removed) | added) + "\n", format="nt")
    assert isomorphic(patched, changed)
