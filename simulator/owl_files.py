"""Reading the OWL files the simulator is given (a semantic map, an SRDL description) through the
project's one safe parser (:func:`planner.owl.cache.parse_cached`, the cached front of
:func:`planner.owl.parsing.parse_rdf`): hostile XML (nested or external entities, an external DTD) is
refused in well under a second, and every refusal names file and line."""

from __future__ import annotations

from pathlib import Path

import rdflib

from planner.owl.cache import parse_cached
from planner.owl.parsing import OwlParseError

from .errors import SimulatorError


def read_owl_file(path: Path, *, what: str, error: type[SimulatorError]) -> rdflib.Graph:
    """The graph in ``path`` (RDF/XML, Turtle, N-Triples or JSON-LD, told by name and content), or
    ``error`` saying ``FILE[:LINE[:COLUMN]]: cannot read the WHAT: why``. Relative IRIs resolve against
    the file, as they do when rdflib reads a file itself. An empty graph is refused too: no semantic
    map or robot description is empty, so the file is not what it was given as. The graph is shared
    with other readers of the same bytes (the parse cache): read it, never change it."""
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise error(f"{path}: cannot read the {what}: {exc.strerror or exc}") from None
    try:
        graph = parse_cached(raw, source_name=str(path), base_iri=path.resolve().as_uri())
    except OwlParseError as exc:
        where = str(path)
        if exc.line is not None:
            where += f":{exc.line}" + (f":{exc.column}" if exc.column is not None else "")
        raise error(f"{where}: cannot read the {what} (RDF/XML, Turtle, N-Triples or JSON-LD): {exc.message}") from None
    if len(graph) == 0:
        raise error(f"{path}: the {what} holds no RDF statements; is it the right file?")
    return graph
