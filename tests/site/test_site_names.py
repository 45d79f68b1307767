"""Issue 14 items 2, 4 and 9 without a browser: names people read (labels, else local names; IRIs on
hover and copy; documents named as their files are, with the slug the URL uses), the decomposition tree
as SVG, the capability verdict as a robots x capabilities table, the triple diff sorted to read at a
glance, the start page and the 404 page's text."""

from __future__ import annotations

import re
from html import unescape

import pytest
from django.urls import reverse

from planner.deliberation.capabilities import CapabilityReport
from planner.owl.diff import GraphDiff
from roboearth_web.knowledge.services import document_create, document_import
from roboearth_web.pages.names import document_name, iri_labels, iri_name
from roboearth_web.pages.templatetags.names import sentence, statement_rows
from roboearth_web.planning.selectors import RobotFeasibility
from roboearth_web.planning.templatetags.verdict_table import verdict_matrix
from roboearth_web.planning.tree_svg import action_numbers, tree_list_html, tree_svg
from tests.paper import COB, KB, TASK

pytestmark = pytest.mark.django_db

LABELLED = b"""@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
<http://example.org/kb/named.owl> a owl:Ontology .
<http://example.org/kb/named.owl#Gripper> a owl:Class ; rdfs:label "Parallel gripper" .
<http://example.org/kb/named.owl#Plain> a owl:Class .
"""


@pytest.fixture
def ada(django_user_model):
    return django_user_model.objects.create_user("ada", password="pw-ada-123")


def test_a_corpus_document_is_named_as_its_file_and_listed_with_the_slug_its_url_uses(client, ada, corpus_dir):
    path = corpus_dir / "owl" / "knowrob_knowrob__mod_srdl_owl_PR2.owl"
    document = document_import(owner=ada, source=path.read_bytes(), file_name=path.name, kind="robot").document
    assert document.slug == "knowrob_knowrob__mod_srdl_owl_pr2" and document_name(document) == "PR2"
    page = client.get(reverse("pages:document-list")).content.decode()
    row = re.search(r'<a href="(/documents/[^"]+/)">([^<]+)</a> <code class="slug"[^>]*>([^<]+)</code>', page)
    assert row is not None, page
    href, shown, slug = row.groups()
    assert (shown, slug) == ("PR2", document.slug) and href == f"/documents/{slug}/"
    assert client.get(href).status_code == 200
    assert "<h1>PR2</h1>" in client.get(href).content.decode()


def test_a_document_whose_title_is_a_label_keeps_it(ada):
    document = document_create(
        owner=ada, kind="ontology", slug="named", title="Grippers", source=LABELLED, format="turtle"
    )
    assert document_name(document) == "Grippers"


def test_iris_are_shown_by_label_else_local_name_and_private_labels_stay_private(ada, django_user_model):
    document_create(owner=ada, kind="ontology", slug="named", title="Named", source=LABELLED, format="turtle")
    gripper, plain = "http://example.org/kb/named.owl#Gripper", "http://example.org/kb/named.owl#Plain"
    labels = iri_labels([gripper, plain])
    assert labels == {gripper: "Parallel gripper"}
    assert iri_name(gripper, labels) == "Parallel gripper" and iri_name(plain, labels) == "Plain"
    secret = LABELLED.replace(b"named.owl", b"secret.owl").replace(b"Parallel gripper", b"Secret gripper")
    document_create(
        owner=ada, kind="ontology", slug="secret", title="S", source=secret, format="turtle", is_public=False
    )
    hidden = "http://example.org/kb/secret.owl#Gripper"
    other = django_user_model.objects.create_user("bob", password="pw-bob-12345")
    assert iri_labels([hidden], user=other) == {} and iri_labels([hidden], user=ada) == {hidden: "Secret gripper"}


def test_the_name_tag_puts_the_iri_on_hover_and_on_a_copy_button(rf, ada):
    from django.template import Context, Template

    document_create(owner=ada, kind="ontology", slug="named", title="Named", source=LABELLED, format="turtle")
    request = rf.get("/")
    request.user = ada
    iri = "http://example.org/kb/named.owl#Gripper"
    html = Template("{% load names %}{% iri_label iri %}").render(Context({"iri": iri, "request": request}))
    assert f'<span class="name" title="{iri}">Parallel gripper</span>' in html
    assert f'data-copy="{iri}"' in html and 'aria-label="Copy the IRI of Parallel gripper"' in html
    bad = Template("{% load names %}{% iri_label iri copy=False %}").render(
        Context({"iri": 'http://x.org/a#"><script>', "request": request})
    )
    assert "<script>" not in bad and "copy-iri" not in bad


TREE = {
    "roots": [
        {
            "task": ["carry", "r1", "cup"],
            "method": "carry",
            "branch": "with-tray",
            "children": [
                {"task": ["!!visit", "start"], "step": 0},
                {"task": ["!move-to", "r1", "start", "table"], "step": 1},
                {
                    "task": ["lift", "r1", "<cup>"],
                    "method": "lift",
                    "branch": "one-arm",
                    "children": [
                        {"task": ["!grasp", "arm", "cup"], "step": 2},
                    ],
                },
                {"task": ["!!unvisit", "start"], "step": 3},
                {"task": ["!put-on-tray", "arm", "cup"], "step": 4},
            ],
        }
    ]
}
STEPS = [
    ["!!visit", "start"],
    ["!move-to", "r1", "start", "table"],
    ["!grasp", "arm", "cup"],
    ["!!unvisit", "start"],
    ["!put-on-tray", "arm", "cup"],
]


def test_the_tree_picture_numbers_actions_as_the_plan_counts_them():
    assert action_numbers(STEPS) == {1: 1, 2: 2, 4: 3}
    svg = tree_svg(TREE, STEPS, highlight={"!put-on-tray", "carry/with-tray"})
    assert svg.startswith('<svg class="plan-tree"') and svg.endswith("</svg>")
    assert re.findall(r'<text class="number"[^>]*>(\d+)</text>', svg) == ["1", "2", "3"]
    assert svg.count('class="node internal"') == 2
    assert "method carry, branch with-tray" in svg and "method lift, branch one-arm" in svg
    assert svg.count("differs") == 2  # the tray operator and the tray branch
    assert "&lt;cup&gt;" in svg and "<cup>" not in svg  # every text escaped
    assert svg.count('class="edge"') == 6 and svg.count('role="button"') == 2
    listed = tree_list_html(TREE, STEPS)
    assert listed.count("<li") == 7 and listed.count("<ul") == 3 and "action 3" in listed
    assert tree_svg(None) == "" and tree_svg({"roots": []}) == ""


def test_the_verdict_is_a_robots_by_capabilities_table_with_the_missing_marked():
    def report(robot, missing=()):
        return CapabilityReport(
            action=TASK,
            robot=robot,
            required_capabilities=(KB + "cap#nav", KB + "cap#grip"),
            required_components=(KB + "comp#Arm",),
            missing_capabilities=tuple(missing),
            missing_components=(),
        )

    rows = [
        RobotFeasibility(COB, None, report(COB)),
        RobotFeasibility("r:pr2", None, report("r:pr2", [KB + "cap#grip"])),
    ]
    from django.template import Context

    matrix = verdict_matrix(Context({}), rows)
    # what a robot misses comes first
    assert [(c.iri.rsplit("#")[1], c.kind) for c in matrix.columns] == [
        ("grip", "capability"),
        ("nav", "capability"),
        ("Arm", "component"),
    ]
    assert [[cell.state for cell in cells] for _, cells in matrix.rows] == [
        ["has", "has", "has"],
        ["lacks", "has", "has"],
    ]


def test_the_recipe_page_shows_the_verdict_table(client, ada):
    from roboearth_web.knowledge.corpus import fixture_files, fixture_kind

    for path in fixture_files():
        document_import(owner=ada, source=path.read_bytes(), file_name=path.name, kind=fixture_kind(path))
    client.force_login(ada)
    page = client.get(reverse("planning:recipe", args=["transport-drink"])).content.decode()
    table = page[page.index('<table class="grid feasibility verdict"') : page.index("</table>")]
    assert table.count('<th scope="col" class="cap"') >= 3
    assert table.count('<td class="has">') >= 6 and '<td class="lacks">' not in table  # both paper robots can
    assert "amigo-robot1" in table and "plan for this robot" in table


def test_the_triple_diff_reads_old_above_new():
    diff = GraphDiff(
        added=('A label "new"', 'B comment "c"'),
        removed=('A label "old"',),
        added_ntriples="",
        removed_ntriples="",
        added_count=2,
        removed_count=1,
        text_diff="",
    )
    rows = statement_rows(diff)
    assert [(r["kind"], r["subject"], r["value"], r["same"]) for r in rows] == [
        ("removed", "A", '"old"', False),
        ("added", "A", '"new"', True),
        ("added", "B", '"c"', False),
    ]


def test_the_start_page_says_what_the_site_is_and_old_searches_still_work(client, ada):
    document_create(owner=ada, kind="ontology", slug="named", title="Named", source=LABELLED, format="turtle")
    page = unescape(client.get("/").content.decode())
    assert "Robot knowledge that becomes robot plans" in page and "Run the paper's experiment" in page
    assert re.search(r'kind=ontology"><span class="count">1</span>', page)
    assert 'id="recent-changes"' in page and "/documents/named/revisions/1/" in page
    old = client.get("/", {"q": "Gripper"})
    assert old.status_code == 301 and old["Location"] == "/documents/?q=Gripper"
    assert "Named" in client.get(old["Location"]).content.decode()


def test_the_404_page_speaks_in_sentences(client):
    response = client.get("/documents/does-not-exist/")
    assert response.status_code == 404
    text = unescape(response.content.decode())
    reason = re.search(r'<p class="lead" id="not-found-reason">(.*?)</p>', text, re.S).group(1)
    assert reason == "There is no document with the identifier “does-not-exist”."
    assert "..".join(["", ""]) not in reason and "'" not in reason
    assert sentence("no such thing 'x'..") == "No such thing “x”."
    plain = unescape(client.get("/no/such/page").content.decode())
    assert "There is no page at <code>/no/such/page</code>." in plain
