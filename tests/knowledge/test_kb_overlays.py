"""Overlay documents of a map (roboearth_web/knowledge/overlays.py): created on the first save, revised
by each further save (people's edits kept, same-subject measurements replaced), provenance in the OWL
and the revision message, permissions as for any document, and bad facts refused with nothing stored."""

from __future__ import annotations

import datetime as dt

import pytest
import rdflib
from django.contrib.auth import get_user_model
from django.core.exceptions import PermissionDenied
from rdflib import RDF, URIRef

from roboearth_web.knowledge import services
from roboearth_web.knowledge.corpus import REPO_ROOT
from roboearth_web.knowledge.exceptions import DocumentParseError, InvalidInputError
from roboearth_web.knowledge.models import Document, Revision
from roboearth_web.knowledge.overlays import (
    PLAN,
    PROV,
    map_overlay_for,
    map_overlay_iri,
    map_overlay_namespace,
    map_overlay_save,
)
from roboearth_web.knowledge.selectors import document_imports, revision_diff
from tests.factories import make_document

pytestmark = pytest.mark.django_db

WORLD = "http://roboearth-deliberation.org/kb/paper-world.owl#"
RUN = "http://roboearth-deliberation.org/kb/runs/simulation/7"


@pytest.fixture
def owner():
    return get_user_model().objects.create_user("mapper", password="pw-mapper-1")


@pytest.fixture
def world_map(owner) -> Document:
    for name, kind in (("ontology/core.owl", "ontology"), ("environment/paper-world.owl", "environment")):
        path = REPO_ROOT / "fixtures" / name
        result = services.document_import(owner=owner, source=path.read_bytes(), file_name=path.name, kind=kind)
    return result.document


def duration_facts(ns: str, seconds: str = "12.5", to: str = "cabinet1-reachable-space") -> str:
    return f"""
@prefix plan: <http://roboearth-deliberation.org/kb/plan.owl#> .
@prefix world: <{WORLD}> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
<{ns}move-to-start-region-{to}> a plan:MeasuredDuration ;
    plan:operator "!move-to" ;
    plan:fromRegion world:start-region ;
    plan:toRegion world:{to} ;
    plan:seconds "{seconds}"^^xsd:decimal .
world:door1 plan:observedOpenFor "44.9"^^xsd:decimal .
"""


def save(user, document, turtle, run=RUN, message="measured"):
    return map_overlay_save(
        user=user,
        map_document=document,
        turtle=turtle,
        provenance={"run": run, "label": "simulation run 7", "time": dt.datetime(2026, 12, 16, 11, 0, tzinfo=dt.UTC)},
        message=message,
    )


def graph_of(revision: Revision) -> rdflib.Graph:
    return services.revision_graph(revision)


def test_first_save_creates_an_overlay_that_imports_the_map(owner, world_map):
    assert map_overlay_for(world_map) is None
    ns = map_overlay_namespace(world_map)
    assert map_overlay_iri(world_map) == "http://roboearth-deliberation.org/kb/paper-world-overlay.owl"
    revision = save(owner, world_map, duration_facts(ns))
    overlay = map_overlay_for(world_map)
    assert overlay is not None and overlay.current_revision == revision and revision.number == 1
    assert overlay.kind == "environment" and overlay.slug == "paper-world-overlay"
    assert overlay.ontology_iri == map_overlay_iri(world_map)
    assert [d for _, d in document_imports(revision=revision)] == [world_map]
    g = graph_of(revision)
    duration = URIRef(ns + "move-to-start-region-cabinet1-reachable-space")
    assert (duration, RDF.type, PLAN.MeasuredDuration) in g
    assert float(g.value(duration, PLAN.seconds)) == 12.5
    # provenance: the run, when, who, in PROV-O, and in the revision's message
    assert g.value(duration, PROV.wasGeneratedBy) == URIRef(RUN)
    assert str(g.value(duration, PROV.generatedAtTime)).startswith("2026-12-16T11:00:00")
    assert (URIRef(RUN), RDF.type, PROV.Activity) in g
    agent = g.value(URIRef(RUN), PROV.wasAssociatedWith)
    assert str(g.value(agent, rdflib.RDFS.label)) == "mapper"
    door_axioms = list(g.subjects(rdflib.OWL.annotatedSource, URIRef(WORLD + "door1")))
    assert len(door_axioms) == 1 and g.value(door_axioms[0], PROV.wasGeneratedBy) == URIRef(RUN)
    assert "simulation run 7" in revision.message and "2026-12-16 11:00:00" in revision.message
    assert "mapper" in revision.message
    # the overlay defines none of the map's individuals: plan requests for the map stay unambiguous
    defined = set(revision.entities.values_list("iri", flat=True))
    assert not {i for i in defined if i.startswith(WORLD)}


def test_second_save_is_a_new_revision_keeping_the_users_edit(owner, world_map):
    ns = map_overlay_namespace(world_map)
    save(owner, world_map, duration_facts(ns, "12.5"))
    overlay = map_overlay_for(world_map)
    # a person corrects the overlay by hand between the saves
    edited = overlay.current_revision.source + (
        f'\n<{WORLD}door1> <http://www.w3.org/2000/01/rdf-schema#comment> "the door sticks in winter" .\n'
        f"<{ns}my-note> a <http://www.w3.org/2002/07/owl#NamedIndividual> ;"
        ' <http://www.w3.org/2000/01/rdf-schema#label> "kept" .\n'
    )
    services.revision_create(
        document=overlay, author=owner, source=edited, format="turtle", message="note", base_revision_number=1
    )
    third = save(owner, world_map, duration_facts(ns, "10.25"), run=RUN + "-b")
    assert third.number == 3 and Revision.objects.filter(document=overlay).count() == 3
    g = graph_of(third)
    duration = URIRef(ns + "move-to-start-region-cabinet1-reachable-space")
    assert [float(v) for v in g.objects(duration, PLAN.seconds)] == [10.25]  # replaced, not added
    assert list(g.objects(duration, PROV.wasGeneratedBy)) == [URIRef(RUN + "-b")]
    assert str(g.value(URIRef(WORLD + "door1"), rdflib.RDFS.comment)) == "the door sticks in winter"
    assert str(g.value(URIRef(ns + "my-note"), rdflib.RDFS.label)) == "kept"
    axioms = list(g.subjects(rdflib.OWL.annotatedSource, URIRef(WORLD + "door1")))
    assert len(axioms) == 1 and g.value(axioms[0], PROV.wasGeneratedBy) == URIRef(RUN + "-b")
    # a new drive is added next to the old one
    fourth = save(owner, world_map, duration_facts(ns, "8", to="bed1-reachable-space"), run=RUN + "-c")
    g = graph_of(fourth)
    assert len(set(g.subjects(RDF.type, PLAN.MeasuredDuration))) == 2
    # history works as for any document: diff and revert
    diff = revision_diff(document=overlay, from_number=1, to_number=3)
    assert diff.added_count > 0 and diff.removed_count > 0
    overlay.refresh_from_db()
    reverted = services.revision_revert(document=overlay, author=owner, to_number=1)
    assert float(graph_of(reverted).value(duration, PLAN.seconds)) == 12.5


def test_readers_may_not_save_and_editors_of_the_map_may(owner, world_map):
    reader = get_user_model().objects.create_user("reader", password="pw-reader-1")
    editor = get_user_model().objects.create_user("editor", password="pw-editor-1")
    services.role_grant(document=world_map, user=reader, role="viewer", granted_by=owner)
    services.role_grant(document=world_map, user=editor, role="editor", granted_by=owner)
    ns = map_overlay_namespace(world_map)
    with pytest.raises(PermissionDenied):
        save(reader, world_map, duration_facts(ns))
    assert map_overlay_for(world_map) is None and not Document.objects.filter(slug="paper-world-overlay").exists()
    save(editor, world_map, duration_facts(ns))
    overlay = map_overlay_for(world_map)
    assert services.role_of(owner, overlay) == "owner" and services.role_of(reader, overlay) == "viewer"
    before = Revision.objects.filter(document=overlay).count()
    with pytest.raises(PermissionDenied):
        save(reader, world_map, duration_facts(ns, "3"))
    assert Revision.objects.filter(document=overlay).count() == before
    save(owner, world_map, duration_facts(ns, "3"))  # the map's owner may change the overlay an editor made


@pytest.mark.parametrize(
    "turtle, message",
    [
        ("plan:x plan:y", "rejected|line"),
        ("", "no facts"),
        ('<@NS@d> plan:seconds "fast" .', "not a number"),
        ('<@NS@d> plan:seconds "-3"^^xsd:decimal .', "negative"),
        ('<@NS@d> plan:seconds "NaN"^^xsd:decimal .', "finite|not a number"),
        ("<@NS@d> plan:fromRegion world:nowhere .", "not a region of the map"),
        ('world:door1 plan:observedOpenFor "-1"^^xsd:decimal .', "negative"),
        ("<http://elsewhere.org/x#a> plan:seconds 1.0 .", "does not describe"),
        ("world:door1 a plan:Door .", "restate the type"),
        ('<@NS@d> a plan:MeasuredDuration ; plan:operator "!move-to" .', "no plan:seconds"),
        ("<http://x.org/o> a <http://www.w3.org/2002/07/owl#Ontology> .", "declare an ontology"),
    ],
)
def test_bad_facts_are_refused_and_nothing_is_stored(owner, world_map, turtle, message):
    prefixes = (
        "@prefix plan: <http://roboearth-deliberation.org/kb/plan.owl#> .\n"
        f"@prefix world: <{WORLD}> .\n@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n"
    )
    text = prefixes + turtle.replace("@NS@", map_overlay_namespace(world_map))
    if not turtle:
        text = ""
    revisions = Revision.objects.count()
    with pytest.raises((InvalidInputError, DocumentParseError), match=message):
        save(owner, world_map, text)
    assert Revision.objects.count() == revisions and map_overlay_for(world_map) is None


def test_a_document_that_is_not_a_map_gets_no_overlay(owner):
    robot = make_document(owner=owner)
    with pytest.raises(InvalidInputError, match="is not a map"):
        save(owner, robot, "@prefix plan: <http://roboearth-deliberation.org/kb/plan.owl#> .")
    assert map_overlay_for(robot) is None
    not_a_map = make_document(owner=owner, slug="env-without-map", kind="environment")
    with pytest.raises(InvalidInputError, match="describes no knowrob:SemanticEnvironmentMap"):
        save(owner, not_a_map, "@prefix plan: <http://roboearth-deliberation.org/kb/plan.owl#> .")


def test_saving_the_same_facts_twice_changes_nothing(owner, world_map):
    ns = map_overlay_namespace(world_map)
    save(owner, world_map, duration_facts(ns))
    with pytest.raises(InvalidInputError, match="already holds these facts"):
        save(owner, world_map, duration_facts(ns))
    assert Revision.objects.filter(document=map_overlay_for(world_map)).count() == 1


def test_missing_provenance_run_is_refused(owner, world_map):
    with pytest.raises(InvalidInputError, match="provenance needs 'run'"):
        map_overlay_save(
            user=owner,
            map_document=world_map,
            turtle=duration_facts(map_overlay_namespace(world_map)),
            provenance={},
            message="x",
        )
    assert map_overlay_for(world_map) is None
