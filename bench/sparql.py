"""SPARQL benchmark: query latency on the whole OWL corpus (fixtures/corpus/owl, every file that parses,
one named graph per file, as the endpoint stores documents), pyoxigraph against rdflib's own SPARQL engine
on the same queries and the same triples. Prints the medians, their ratio and the machine.

    .venv/bin/python bench/sparql.py [--repeat N]

Both engines get the graphs the same way the site builds them (the project's safe parser), so the figures
compare query evaluation only; load times are printed beside them.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from machine import describe  # bench/machine.py, beside this script

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import pyoxigraph as ox  # noqa: E402
import rdflib  # noqa: E402

from planner.owl.parsing import OwlParseError, parse_rdf  # noqa: E402
from roboearth_web.knowledge.corpus import corpus_owl_dir  # noqa: E402
from roboearth_web.sparql.examples import EXAMPLES_BY_KEY, PREFIXES  # noqa: E402
from roboearth_web.sparql.store import graph_ntriples  # noqa: E402

QUERIES = {
    "grasping robots (example)": EXAMPLES_BY_KEY["grasping-robots"].query,
    "labels of classes": PREFIXES
    + "SELECT ?c ?l WHERE { GRAPH ?g { ?c a owl:Class ; rdfs:label ?l } } ORDER BY ?c LIMIT 500",
    "triples per graph": EXAMPLES_BY_KEY["documents"].query,
}


def median_ms(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times) * 1000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    graphs: dict[str, rdflib.Graph] = {}
    for path in sorted(corpus_owl_dir().glob("*.owl")):
        try:
            graphs[f"urn:roboearth:document:{path.stem}"] = parse_rdf(path.read_bytes(), source=path.name)
        except OwlParseError:
            continue  # the corpus has malformed files on purpose
    triples = sum(len(g) for g in graphs.values())

    start = time.perf_counter()
    dataset = rdflib.Dataset(default_union=True)  # the default graph is the union, as on the endpoint
    for iri, g in graphs.items():
        target = dataset.graph(rdflib.URIRef(iri))
        for t in g:
            target.add(t)
    rdflib_load = time.perf_counter() - start
    start = time.perf_counter()
    store = ox.Store()
    for iri, g in graphs.items():
        data, _ = graph_ntriples(g)
        store.load(data.encode(), format=ox.RdfFormat.N_TRIPLES, to_graph=ox.NamedNode(iri))
    oxigraph_load = time.perf_counter() - start
    names = [ox.NamedNode(iri) for iri in graphs]

    print(describe())
    print(f"corpus: {len(graphs)} files that parse, {triples:,} triples, one named graph each")
    print(f"load: rdflib Dataset {rdflib_load:.2f} s, pyoxigraph {oxigraph_load:.2f} s")
    print(f"{'query':<28} {'rows':>5} {'rdflib ms':>10} {'pyoxigraph ms':>14} {'ratio':>7}")
    for name, query in QUERIES.items():
        ox_rows = len(list(store.query(query, default_graph=names, named_graphs=names)))
        rdf_rows = len(list(dataset.query(query)))
        ox_ms = median_ms(lambda q=query: list(store.query(q, default_graph=names, named_graphs=names)), args.repeat)
        rdf_ms = median_ms(lambda q=query: list(dataset.query(q)), args.repeat)
        same = "" if ox_rows == rdf_rows else f"  (rows differ: rdflib {rdf_rows})"
        print(f"{name:<28} {ox_rows:>5} {rdf_ms:>10.1f} {ox_ms:>14.2f} {rdf_ms / ox_ms:>6.0f}x{same}")


if __name__ == "__main__":
    main()
