"""A semantic map's page shows the facts derived from its geometry (roboearth_web/knowledge/map_facts.py,
planner/deliberation/map_geometry.py) and lets who may change it save them as a new revision of its
overlay, where they take precedence: after a save nothing more is derived."""

from __future__ import annotations

import pytest
import rdflib
from django.urls import reverse

from planner.deliberation.knowledge import Knowledge
from planner.deliberation.map_geometry import derive_map_facts
from roboearth_web.knowledge import services
from roboearth_web.knowledge.overlays import map_overlay_for, map_overlay_namespace

pytestmark = pytest.mark.django_db

IAS_MAP = "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl"
KITCHEN = rdflib.URIRef("http://ias.cs.tum.edu/kb/ias_semantic_map.owl#F360-Containers-revised-walls")
CORE = rdflib.Namespace("http://roboearth-deliberation.org/kb/core.owl#")


@pytest.fixture
def kitchen(owner, corpus_path):
    return services.document_create(
        owner=owner,
        kind="environment",
        slug="ias-kitchen",
        title="IAS kitchen",
        source=corpus_path(IAS_MAP).read_bytes(),
        format="xml",
    )


def _page(client, slug):
    response = client.get(reverse("pages:document-detail", args=[slug]))
    assert response.status_code == 200
    return response.content.decode()


def _section(page):
    start = page.index('id="derived-facts"')
    return page[start : page.index("</section>", start)]


def test_the_map_page_shows_regions_adjacency_and_named_warnings(client, kitchen):
    section = _section(_page(client, "ias-kitchen"))
    assert "cupboard4-reachable-space (1.06, 1.38, 180): cupboard4, cupboard5, cupboard6" in section
    assert "adjacency (core:adjacentTo, both ways):" in section
    assert "<strong>zero-thickness-wall</strong>" in section and "max_X_0" in section
    assert "<strong>no-floor</strong>" in section and "<strong>start-assumed</strong>" in section
    assert "core:Region" in section  # the Turtle a save would store
    assert "Sign in to save" in section and "map-facts-save" not in section and "<form" not in section


def test_who_may_change_the_map_saves_the_facts_into_its_overlay_where_they_take_precedence(client, owner, kitchen):
    client.force_login(owner)
    section = _section(_page(client, "ias-kitchen"))
    assert reverse("pages:map-facts-save", args=["ias-kitchen"]) in section
    response = client.post(reverse("pages:map-facts-save", args=["ias-kitchen"]))
    overlay = map_overlay_for(kitchen)
    assert overlay is not None
    assert response.status_code == 302 and response["Location"] == reverse("pages:document-detail", args=[overlay.slug])
    graph = services.revision_graph(overlay.current_revision, slug=overlay.slug)
    ns = rdflib.Namespace(map_overlay_namespace(kitchen))
    assert (ns["cupboard4-reachable-space"], rdflib.RDF.type, CORE.Region) in graph
    assert (KITCHEN, CORE.robotStartRegion, ns["start-region"]) in graph
    # the planner reads the map with its overlay: everything is stated, nothing is derived
    map_graph = services.revision_graph(kitchen.current_revision, slug=kitchen.slug)
    assert derive_map_facts(Knowledge.merge([map_graph, graph]), KITCHEN).empty
    again = _section(_page(client, "ias-kitchen"))
    assert "nothing to derive" in again and "<form" not in again
    assert reverse("pages:document-detail", args=[overlay.slug]) in again
    assert "<strong>zero-thickness-wall</strong>" not in again  # no geometry read any more: the overlay's places


def test_someone_who_may_not_change_the_map_cannot_save(client, stranger, kitchen):
    client.force_login(stranger)
    assert "<form" not in _section(_page(client, "ias-kitchen"))
    response = client.post(reverse("pages:map-facts-save", args=["ias-kitchen"]))
    assert response.status_code == 403
    assert map_overlay_for(kitchen) is None


def test_a_map_without_geometry_shows_one_clear_error_and_saves_nothing(client, owner):
    source = """@prefix knowrob: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
<http://example.org/bare.owl> a owl:Ontology .
<http://example.org/bare.owl#map> a knowrob:SemanticEnvironmentMap .
<http://example.org/bare.owl#table1> a knowrob:Table ; knowrob:describedInMap <http://example.org/bare.owl#map> .
"""
    bare = services.document_create(
        owner=owner, kind="environment", slug="bare-map", title="Bare map", source=source, format="turtle"
    )
    client.force_login(owner)
    section = _section(_page(client, "bare-map"))
    assert 'role="alert"' in section and "has a pose" in section and "table1" in section
    response = client.post(reverse("pages:map-facts-save", args=["bare-map"]), follow=True)
    assert "has a pose" in response.content.decode()
    assert map_overlay_for(bare) is None


def test_other_documents_have_no_derived_facts(client, test_bot):
    assert 'id="derived-facts"' not in _page(client, "test-bot")
