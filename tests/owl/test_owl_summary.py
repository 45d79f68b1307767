"""Ontology summaries, kind guessing and import resolution on real KnowRob/RoboEarth files."""

from __future__ import annotations

import pytest

from planner.owl.imports import BY_FILE_NAME, BY_IRI, ImportTarget, file_name, resolve_import
from planner.owl.kinds import guess_kind
from planner.owl.names import local_name
from planner.owl.parsing import OwlParseError, parse_rdf
from planner.owl.summary import summarize
from tests.corpus_index import corpus_kinds


def _parse(corpus_dir, name):
    return parse_rdf((corpus_dir / "owl" / name).read_bytes(), source=name, base_iri="http://example.org/doc")


def test_summary_of_the_amigo_srdl(corpus_dir):
    summary = summarize(_parse(corpus_dir, "flavoi_roboearth__re_ontology_owl_amigo.owl"))
    assert summary.ontology_iri == "http://www.roboearth.org/kb/amigo.owl"
    assert summary.imports == (
        "file:///home/flavio/Works/Roboearth_iaslab/stacks/roboearth/re_ontology/owl/roboearth.owl",
    )
    assert "http://www.roboearth.org/kb/amigo.owl#Amigo" in {e.iri for e in summary.classes}
    assert len(summary.individuals) == 171 and summary.triple_count == 727
    # classes merely restated from imported vocabularies are not "defined" here
    assert all(
        e.iri.startswith("http://www.roboearth.org/kb/amigo.owl#") or e.kind != "class"
        for e in summary.classes
        if e.iri != "http://www.roboearth.org/kb/amigo.owl#Amigo"
    )


def test_summary_of_knowrob_has_labels_classes_and_properties(corpus_dir):
    summary = summarize(_parse(corpus_dir, "knowrob_knowrob__ias_knowledge_base_owl_knowrob.owl"))
    classes = {e.iri: e for e in summary.classes}
    action = classes["http://ias.cs.tum.edu/kb/knowrob.owl#ActionOnObject"]
    assert action.label == "Object manipulation actions" and action.local_name == "ActionOnObject"
    assert len(summary.classes) > 800 and len(summary.properties) > 250
    assert ("http://ias.cs.tum.edu/kb/knowrob.owl#ActionOnObject", "Object manipulation actions") in summary.labels


def test_kinds_of_every_well_formed_corpus_file_match_the_index(corpus_dir):
    expected = corpus_kinds(corpus_dir)
    checked = 0
    for name, kind in expected.items():
        try:
            graph = _parse(corpus_dir, name)
        except OwlParseError:
            continue
        assert guess_kind(graph) == kind, name
        checked += 1
    assert checked == 18


def test_annotation_kind_from_plan_ontology_individuals():
    text = """@prefix plan: <http://roboearth-deliberation.org/kb/plan.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
<http://roboearth-deliberation.org/kb/navigate.owl> a owl:Ontology .
<http://roboearth-deliberation.org/kb/navigate.owl#move-to> a plan:Operator ."""
    assert guess_kind(parse_rdf(text, format="turtle")) == "annotation"


@pytest.mark.parametrize(
    ("iri", "name"),
    [
        ("package://ias_knowledge_base/owl/knowrob.owl", "knowrob.owl"),
        ("file:///home/flavio/Works/Roboearth_iaslab/stacks/roboearth/re_ontology/owl/roboearth.owl", "roboearth.owl"),
        ("http://ias.cs.tum.edu/kb/knowrob.owl#", "knowrob.owl"),
        ("http://ias.cs.tum.edu/kb/PR2.owl", "pr2.owl"),
        ("package://knowrob.owl", "knowrob.owl"),
    ],
)
def test_file_name_of_import_forms(iri, name):
    assert file_name(iri) == name


def test_resolution_prefers_the_exact_ontology_iri_then_the_file_name():
    knowrob = ImportTarget(1, "http://ias.cs.tum.edu/kb/knowrob.owl")
    mirror = ImportTarget(2, "http://mirror.example/kb/knowrob.owl")
    assert resolve_import("http://mirror.example/kb/knowrob.owl#", [knowrob, mirror]) == (mirror, BY_IRI)
    assert resolve_import("package://ias_knowledge_base/owl/knowrob.owl", [knowrob, mirror]) == (knowrob, BY_FILE_NAME)
    assert resolve_import("package://mod_srdl/owl/srdl2.owl", [knowrob, mirror]) == (None, "")
    assert local_name("http://ias.cs.tum.edu/kb/knowrob.owl#Cup") == "Cup"


def test_summary_entities_are_named_by_the_one_local_name_even_with_a_trailing_separator():
    text = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
<http://e.org/kb/> a owl:Ontology .
<http://e.org/kb/Cup#> a owl:Class .
<http://e.org/kb/Plates/> a owl:Class .
<http://e.org/kb/Mug> a owl:Class ."""
    names = {e.iri: e.local_name for e in summarize(parse_rdf(text, format="turtle")).classes}
    # the summary's own local_name used to give "Cup#" for the first (and disagreed with the planner's)
    assert names == {"http://e.org/kb/Cup#": "Cup", "http://e.org/kb/Plates/": "Plates", "http://e.org/kb/Mug": "Mug"}
    assert all(name == local_name(iri) for iri, name in names.items())


def test_readable_names_use_the_longest_bound_namespace_among_thousands():
    from planner.owl.diff import graph_diff

    bindings = "".join(f"@prefix p{i}: <http://e.org/ns/{i}/> .\n" for i in range(3000))
    text = (
        bindings
        + "@prefix deep: <http://e.org/ns/7/sub/> .\n@prefix odd: <http://e.org/ns/7/sub/x_> .\n"
        + "p7:a p7:b deep:c .\np7:a p7:b odd:d .\n<http://e.org/other/e> p2999:f <http://e.org/ns/7/sub/x_> ."
    )
    diff = graph_diff(None, parse_rdf(text, format="turtle"))
    assert set(diff.added) == {"p7:a p7:b deep:c", "p7:a p7:b odd:d", "<http://e.org/other/e> p2999:f deep:x_"}
