"""The page's example queries on the demo knowledge (the real corpus and the paper's fixtures, imported as
``load_demo`` does) return what a walk over the same graphs in plain Python finds; the page renders them
as a table under the site's CSP (no inline script or style)."""

from __future__ import annotations

import re

import pytest
import rdflib
from django.contrib.auth import get_user_model
from rdflib import OWL, RDF, RDFS
from rdflib.collection import Collection

from roboearth_web.knowledge import corpus
from roboearth_web.knowledge.models import Document
from roboearth_web.knowledge.services import document_import, revision_graph
from roboearth_web.sparql import services
from roboearth_web.sparql.examples import EXAMPLES_BY_KEY

pytestmark = pytest.mark.django_db

CAP = rdflib.Namespace("http://ias.cs.tum.edu/kb/srdl2-cap.owl#")
KNOWROB = rdflib.Namespace("http://ias.cs.tum.edu/kb/knowrob.owl#")


@pytest.fixture
def demo_knowledge() -> dict[str, rdflib.Graph]:
    """Every corpus file that parses and every fixture, as load_demo imports them; their graphs by slug."""
    owner = get_user_model().objects.create_user("demo", password="pw-demo-12345")
    for path in sorted(corpus.corpus_owl_dir().glob("*.owl")):
        try:
            document_import(owner=owner, source=path.read_bytes(), file_name=path.name)
        except Exception:  # noqa: BLE001, S112 (the corpus has malformed files on purpose; load_demo skips them)
            continue
    for path in corpus.fixture_files():
        document_import(owner=owner, source=path.read_bytes(), file_name=path.name, kind=corpus.fixture_kind(path))
    return {d.slug: revision_graph(d.current_revision) for d in Document.objects.select_related("current_revision")}


def _restriction_targets(graph: rdflib.Graph, cls, prop) -> set:
    """What ``cls`` is said (in ``graph``) to have ``prop some X`` of: a direct subClassOf restriction, or
    one inside a subClassOf intersection."""
    found = set()
    for sup in graph.objects(cls, RDFS.subClassOf):
        candidates = [sup]
        for members in graph.objects(sup, OWL.intersectionOf):
            candidates += list(Collection(graph, members))
        for r in candidates:
            if (r, OWL.onProperty, prop) in graph:
                found |= set(graph.objects(r, OWL.someValuesFrom))
    return found


def test_grasping_robots_example(client, demo_knowledge):
    expected = set()
    union = rdflib.Graph()
    for g in demo_knowledge.values():
        union += g
    for slug, g in demo_knowledge.items():
        for cls in set(g.subjects(RDFS.subClassOf, None)):
            if CAP.GraspingCapability in _restriction_targets(g, cls, CAP.hasCapability):
                robots = set(union.subjects(RDF.type, cls)) or {None}
                expected |= {(str(r) if r else None, str(cls), services.graph_iri(slug)) for r in robots}
    answer = services.sparql_query(user=None, query=EXAMPLES_BY_KEY["grasping-robots"].query)
    got = {
        (row["robot"].value if row["robot"] else None, row["robotClass"].value, row["g"].value) for row in answer.rows
    }
    assert got == expected
    robots = {r for r, _, _ in got}
    for robot in (
        "http://roboearth-deliberation.org/kb/amigo.owl#amigo-robot1",
        "http://roboearth-deliberation.org/kb/cob3-4.owl#cob3-4-robot1",
        "http://ias.cs.tum.edu/kb/PR2.owl#PR2Robot1",
    ):
        assert robot in robots

    page = client.get("/sparql/", {"example": "grasping-robots"})
    assert page.status_code == 200
    assert b"amigo-robot1" in page.content and b'id="sparql-results"' in page.content
    csp = page["Content-Security-Policy"]
    assert "script-src 'self'" in csp and "unsafe-inline" not in csp
    html = page.content.decode()
    assert not re.search(r"<script(?![^>]*\bsrc=)", html) and " style=" not in html and "<style" not in html


def test_move_base_recipes_example(client, demo_knowledge):
    union = rdflib.Graph()
    for g in demo_knowledge.values():
        union += g

    def ancestors(cls) -> set:
        seen, todo = {cls}, [cls]
        while todo:
            for sup in union.objects(todo.pop(), RDFS.subClassOf):
                if isinstance(sup, rdflib.URIRef) and sup not in seen:
                    seen.add(sup)
                    todo.append(sup)
        return seen

    expected = set()
    for recipe in set(union.subjects(RDFS.subClassOf, None)):
        for step in _restriction_targets(union, recipe, KNOWROB.subAction):
            if any(CAP.move_base in _restriction_targets(union, a, CAP.dependsOnCapability) for a in ancestors(step)):
                expected.add((str(recipe), str(step)))
    answer = services.sparql_query(user=None, query=EXAMPLES_BY_KEY["move-base-recipes"].query)
    got = {(row["recipe"].value, row["step"].value) for row in answer.rows}
    assert got == expected
    assert (
        "http://roboearth-deliberation.org/kb/transport-drink.owl#TransportADrink",
        "http://roboearth-deliberation.org/kb/transport-drink.owl#CarryTheDrink",
    ) in got
    page = client.get("/sparql/", {"example": "move-base-recipes"})
    assert b"TransportADrink" in page.content


def test_the_page_shows_a_malformed_query_with_its_position(client, demo_knowledge):
    page = client.get("/sparql/", {"query": "SELECT * WHERE {\n ?s ?p }"})
    assert page.status_code == 400
    assert b"line 2, column" in page.content
    assert b'href="/sparql/"' in client.get("/").content  # in the site's navigation
