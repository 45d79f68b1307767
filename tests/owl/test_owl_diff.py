"""Graph diffs: re-serialising shows no change, blank-node restrictions read like OWL, and the
stored triples are exactly the changed ones."""

from __future__ import annotations

import rdflib

from planner.owl.diff import graph_diff
from planner.owl.parsing import parse_rdf
from tests.owl.hostile import counting_view, diff_output_bytes


def _corpus(corpus_dir, name):
    return (corpus_dir / "owl" / name).read_bytes()


def test_reserialising_the_same_ontology_shows_no_change(corpus_dir):
    graph = parse_rdf(_corpus(corpus_dir, "flavoi_roboearth__re_ontology_owl_amigo.owl"))
    for fmt, serializer in (("turtle", "turtle"), ("xml", "pretty-xml"), ("nt", "nt"), ("json-ld", "json-ld")):
        again = parse_rdf(graph.serialize(format=serializer), format=fmt)
        diff = graph_diff(graph, again)
        assert diff.is_empty and diff.added_count == diff.removed_count == 0, fmt


def test_changing_one_restriction_filler_reads_as_one_changed_axiom(corpus_dir):
    text = _corpus(corpus_dir, "flavoi_roboearth__re_ontology_owl_amigo.owl").decode()
    changed = text.replace("&srdl2-cap;move_base", "&srdl2-cap;move_arm", 1)
    diff = graph_diff(parse_rdf(text), parse_rdf(changed), old_text=text, new_text=changed)
    assert len(diff.added) == 1 and len(diff.removed) == 1
    assert diff.removed[0].startswith("Amigo subClassOf (")
    assert "(srdl2-cap:hasCapability some srdl2-cap:move_base)" in diff.removed[0]
    assert "(srdl2-cap:hasCapability some srdl2-cap:move_base)" not in diff.added[0]
    assert " and " in diff.added[0]  # the intersectionOf list is rendered, not shown as rdf:first/rest
    assert '-                        <owl:someValuesFrom rdf:resource="&srdl2-cap;move_base"/>' in diff.text_diff
    # the stored triples re-parse as N-Triples and include the new filler
    added = rdflib.Graph().parse(data=diff.added_ntriples, format="nt")
    assert (None, rdflib.OWL.someValuesFrom, rdflib.URIRef("http://ias.cs.tum.edu/kb/srdl2-cap.owl#move_arm")) in added
    assert len(added) == diff.added_count


def test_plain_triples_added_and_removed():
    old = parse_rdf(
        """@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
k:Cup rdfs:subClassOf k:Container . k:Cup rdfs:label "cup" .""",
        format="turtle",
    )
    new = parse_rdf(
        """@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
k:Cup rdfs:subClassOf k:Container . k:Cup rdfs:label "drinking cup"@en .""",
        format="turtle",
    )
    diff = graph_diff(old, new)
    assert diff.added == ('k:Cup label "drinking cup"@en',)
    assert diff.removed == ('k:Cup label "cup"',)
    assert diff.added_ntriples == (
        '<http://ias.cs.tum.edu/kb/knowrob.owl#Cup> <http://www.w3.org/2000/01/rdf-schema#label> "drinking cup"@en .\n'
    )
    assert diff.unchanged_count == 1


def test_first_revision_adds_every_triple_even_repeated_restrictions():
    text = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix cap: <http://ias.cs.tum.edu/kb/srdl2-cap.owl#> .
<http://e.org/r#R> rdfs:subClassOf
    [ a owl:Restriction ; owl:onProperty cap:hasCapability ; owl:someValuesFrom cap:move_base ] ,
    [ a owl:Restriction ; owl:onProperty cap:hasCapability ; owl:someValuesFrom cap:move_base ] ."""
    graph = parse_rdf(text, format="turtle")
    diff = graph_diff(None, graph)
    assert diff.added_count == len(graph) == 8
    assert diff.added == ("<http://e.org/r#R> subClassOf (cap:hasCapability some cap:move_base)",) * 2


def test_cardinality_and_union_render_readably():
    text = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
k:TwoArmedRobot rdfs:subClassOf [ a owl:Restriction ; owl:onProperty k:hasArm ; owl:minCardinality 2 ] .
k:Utensil owl:equivalentClass [ owl:unionOf ( k:Fork k:Knife ) ] .
k:NotCup owl:complementOf k:Cup ."""
    diff = graph_diff(None, parse_rdf(text, format="turtle"))
    assert "k:TwoArmedRobot subClassOf (k:hasArm min 2)" in diff.added
    assert "k:Utensil equivalentClass (k:Fork or k:Knife)" in diff.added


def test_rdfxml_download_never_loses_list_assertions():
    from planner.owl.formats import RDF_XML, serialize_graph

    text = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
k:Utensil owl:equivalentClass [ owl:unionOf _:l1 ] .
_:l1 a rdf:List ; rdf:first k:Fork ; rdf:rest _:l2 .
_:l2 a rdf:List ; rdf:first k:Knife ; rdf:rest rdf:nil ."""
    graph = parse_rdf(text, format="turtle")
    again = parse_rdf(serialize_graph(graph, RDF_XML), format="xml")
    assert len(again) == len(graph) == 8
    assert graph_diff(graph, again).is_empty


def test_blank_node_cycles_are_never_dropped():
    text = """@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
_:a k:next _:b . _:b k:next _:a .
k:Cup k:related _:c . _:c k:next _:c ."""
    graph = parse_rdf(text, format="turtle")
    diff = graph_diff(None, graph)
    assert diff.added_count == len(graph) == 4
    assert len(rdflib.Graph().parse(data=diff.added_ntriples, format="nt")) == 4
    assert any("cycle" in line for line in diff.added)


def _list_and_chain(length: int) -> tuple[str, str]:
    items = " ".join(f"k:waypoint{i}" for i in range(length))
    old_text = (
        "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
        "@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .\n"
        f"k:Waypoint owl:equivalentClass [ owl:oneOf ( {items} ) ] .\n"
    )
    new_text = old_text.replace(f"k:waypoint{length // 2} ", f"k:waypoint{length // 2}b ")
    chain = "".join(f"_:n{i} k:next _:n{i + 1} .\n" for i in range(length))
    return old_text + f"k:route k:next _:n0 .\n{chain}", new_text + f"k:route k:next _:n0 .\n{chain}"


def _diff_work(old_text: str, new_text: str) -> tuple[int, int, int]:
    """(triples read, output bytes, triples) of diffing the two revisions."""
    old = counting_view(parse_rdf(old_text, format="turtle"))
    new = counting_view(parse_rdf(new_text, format="turtle"))
    diff = graph_diff(old, new)
    return old.reads + new.reads, diff_output_bytes(diff), len(old) + len(new)


def test_long_lists_and_blank_node_chains_diff_with_work_linear_in_their_length():
    # A semantic map's owl:oneOf of 3000 waypoints: every list cell is a blank node whose tree is
    # the rest of the list. This used to exhaust the recursion limit (a 500 on upload) and took
    # time quadratic in the length (a 500-item list: 1.7 s per save, 4000 items: 110 s); the CPU
    # time is printed by bench/owl_limits.py, here the triples read are counted.
    old_text, new_text = _list_and_chain(3000)  # waypoint1500 becomes waypoint1500b
    old, new = parse_rdf(old_text, format="turtle"), parse_rdf(new_text, format="turtle")
    assert graph_diff(old, parse_rdf(old_text, format="turtle")).is_empty  # a re-parse changes nothing
    diff = graph_diff(old, new)
    assert len(diff.added) == len(diff.removed) == 1  # one statement: the equivalentClass axiom
    assert diff.added[0].startswith("k:Waypoint equivalentClass {k:waypoint0, k:waypoint1, ")
    added = rdflib.Graph().parse(data=diff.added_ntriples, format="nt")
    # the changed cell and every cell before it (their trees contain it), nothing after it
    assert (None, rdflib.RDF.first, rdflib.URIRef("http://ias.cs.tum.edu/kb/knowrob.owl#waypoint1500b")) in added
    assert (None, rdflib.RDF.first, rdflib.URIRef("http://ias.cs.tum.edu/kb/knowrob.owl#waypoint2999")) not in added
    assert graph_diff(None, new).added_count == len(new)
    reads, _, triples = _diff_work(old_text, new_text)
    assert reads < 20 * triples
    twice, _, _ = _diff_work(*_list_and_chain(6000))
    assert twice < 2.2 * reads


def test_text_diff_is_bounded_for_scattered_changes_and_unchanged_otherwise(corpus_dir, monkeypatch):
    import difflib

    from planner.owl.diff import TEXT_DIFF_BUDGET, _BudgetedMatcher, unified_text_diff

    # every other line of a 20,000-line N-Triples file changed: difflib alone takes ~25 s here,
    # and the API's diff endpoint is open to anonymous readers of public documents
    old = [f'<http://e.org/s{i}> <http://e.org/p> "{i}" .\n' for i in range(20000)]
    new = [line if i % 2 else line.replace('"', '"v', 1) for i, line in enumerate(old)]
    work = []
    original = _BudgetedMatcher.find_longest_match

    def counted(self, alo=0, ahi=None, blo=0, bhi=None):
        work.append((len(self.a) if ahi is None else ahi) - alo + (len(self.b) if bhi is None else bhi) - blo)
        return original(self, alo, ahi, blo, bhi)

    monkeypatch.setattr(_BudgetedMatcher, "find_longest_match", counted)
    text = unified_text_diff("".join(old), "".join(new), old_name="map@1", new_name="map@2")
    assert sum(work) <= TEXT_DIFF_BUDGET + 40_001  # gave up once the budget was spent (the CPU time: bench/)
    assert text.startswith("--- map@1\n+++ map@2\n(no text diff: 20,000 and 20,000 lines")
    # ordinary edits of a real file: exactly difflib's unified diff
    knowrob = _corpus(corpus_dir, "knowrob_knowrob__ias_knowledge_base_owl_knowrob.owl").decode()
    lines = knowrob.splitlines(keepends=True)
    edited = lines[:40] + ["<!-- a new comment -->\n"] + lines[41:5000] + lines[5003:-1] + [lines[-1].rstrip()]
    edited_text = "".join(edited)
    expected = "".join(difflib.unified_diff(lines, edited_text.splitlines(keepends=True), fromfile="a", tofile="b"))
    assert expected.count("@@ ") == 3
    assert unified_text_diff(knowrob, edited_text, old_name="a", new_name="b") == expected
    assert unified_text_diff(knowrob, knowrob) == ""
