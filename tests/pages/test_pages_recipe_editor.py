"""The structured recipe editor (issue 14 item 7): recipes read as steps, orderings and capabilities and
written back changing only the recipe's statements (round trips on the paper's recipe and the real
corpus' KnowRob recipes, hand-edited sources read back), cycles refused naming the cycle, bad input
keeping what was typed, the same permission rules and conflict detection as every edit, the draft's
capability verdicts without saving, and the KnowRob action classes offered."""

from __future__ import annotations

from dataclasses import replace
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import quote

import pytest
import rdflib
from django.urls import reverse
from rdflib import BNode, URIRef

from planner.deliberation.namespaces import KNOWROB, SRDL_CAP
from roboearth_web.knowledge import recipe_editor
from roboearth_web.knowledge.corpus import REPO_ROOT, fixture_files, fixture_kind
from roboearth_web.knowledge.models import Document, Revision
from roboearth_web.knowledge.services import document_import, revision_create, source_parse

TD = "http://roboearth-deliberation.org/kb/transport-drink.owl#"
TRANSPORT = TD + "TransportADrink"
TRANSPORT_FILE = REPO_ROOT / "fixtures" / "recipes" / "transport-drink.owl"
# the corpus' KnowRob recipes that parse (exploration-recipe.owl is malformed XML in its repository)
CORPUS_RECIPES = (
    "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
    "knowrob_knowrob__knowrob_actions_owl_pancake-making.owl",
    "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
    "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
)


def recipe_files(corpus_dir) -> list[tuple[Path, str]]:
    out = [(TRANSPORT_FILE, TRANSPORT)]
    for name in CORPUS_RECIPES:
        path = corpus_dir / "owl" / name
        for iri in recipe_editor.recipes_defined(path.read_text(encoding="utf-8"), format="xml"):
            out.append((path, iri))
    return out


def graph(text: str) -> rdflib.Graph:
    return source_parse(source=text, format="xml").graph


def named_subject_triples(g: rdflib.Graph, leave_out: set) -> set:
    """The triples about named subjects other than ``leave_out``, with no blank node in them."""
    return {
        t for t in g if isinstance(t[0], URIRef) and t[0] not in leave_out and not any(isinstance(x, BNode) for x in t)
    }


# ------------------------------------------------------------------------------------------ the service


def test_the_paper_recipe_reads_as_the_planner_orders_it():
    s = recipe_editor.recipe_structure(TRANSPORT_FILE.read_text(), TRANSPORT, format="xml")
    assert [step.iri for step in s.steps] == [TD + "PickUpTheDrink", TD + "CarryTheDrink", TD + "PutDownTheDrink"]
    put_down = s.step(TD + "PutDownTheDrink")
    assert put_down.action_classes == (str(KNOWROB.PuttingDownAnObject),)
    assert put_down.parameter(KNOWROB.toLocation).value == "http://roboearth-deliberation.org/kb/core.owl#SymbolicPose"
    assert put_down.parameter(KNOWROB.objectActedOn).value == str(KNOWROB.Drink)
    assert set(put_down.capabilities) == {str(SRDL_CAP.gripper_action), str(SRDL_CAP.move_arm)}
    assert {(o.before, o.after) for o in s.orderings} == {
        (TD + "PickUpTheDrink", TD + "CarryTheDrink"),
        (TD + "CarryTheDrink", TD + "PutDownTheDrink"),
        (TD + "PickUpTheDrink", TD + "PutDownTheDrink"),
    }


def test_round_trip_on_the_paper_and_the_corpus_recipes(corpus_dir):
    cases = recipe_files(corpus_dir)
    assert len(cases) >= 6  # the paper's recipe, KnowRob's serve_drink (2), pancakes, flavoi's (3)
    for path, iri in cases:
        text = path.read_text(encoding="utf-8")
        s = recipe_editor.recipe_structure(text, iri, format="xml")
        assert s.steps, iri
        # unchanged: the same text, so the same triples
        same = recipe_editor.write_recipe(s, text, format="xml")
        assert same == text
        # changed: one more step after the last, ordered; read back as written, the rest of the document kept
        ns = iri[: max(iri.rfind("#"), iri.rfind("/")) + 1]
        extra = recipe_editor.Step(
            iri=recipe_editor.new_iri(graph(text), ns, "Wave Goodbye"),
            action_classes=(str(KNOWROB.Reaching),),
            label="wave goodbye",
            parameters=(recipe_editor.Parameter(str(KNOWROB.toLocation), str(KNOWROB.Place)),),
            capabilities=(str(SRDL_CAP.move_arm),),
        )
        changed = replace(
            s,
            steps=(*s.steps, extra),
            orderings=(*s.orderings, recipe_editor.Ordering(s.steps[-1].iri, extra.iri)),
            label=s.label + " (edited)",
        )
        out = recipe_editor.write_recipe(changed, text, format="xml")
        back = recipe_editor.recipe_structure(out, iri, format="xml")
        assert back == recipe_editor.normalized(changed), iri
        assert back.steps[-1].iri == extra.iri
        before, after = graph(text), graph(out)
        untouched = named_subject_triples(before, {URIRef(iri)})
        assert untouched <= set(after), (iri, sorted(untouched - set(after))[:3])
        # and back to what it was: the same structure again
        restored = recipe_editor.write_recipe(s, out, format="xml")
        assert recipe_editor.recipe_structure(restored, iri, format="xml") == s
        assert named_subject_triples(graph(restored), {URIRef(iri), URIRef(extra.iri)}) >= untouched - {
            t for t in untouched if t[0] == URIRef(extra.iri)
        }


def test_a_hand_edited_source_reads_back():
    text = TRANSPORT_FILE.read_text()
    # by hand: the drink is put down at any place, and carried before it is picked up (orderings swapped)
    edited = text.replace(
        '<owl:someValuesFrom rdf:resource="&core;SymbolicPose"/>', '<owl:someValuesFrom rdf:resource="&knowrob;Place"/>'
    ).replace(
        """<knowrob:occursBeforeInOrdering rdf:resource="&recipe;PickUpTheDrink"/>
        <knowrob:occursAfterInOrdering rdf:resource="&recipe;CarryTheDrink"/>""",
        """<knowrob:occursBeforeInOrdering rdf:resource="&recipe;CarryTheDrink"/>
        <knowrob:occursAfterInOrdering rdf:resource="&recipe;PickUpTheDrink"/>""",
    )
    assert edited != text
    s = recipe_editor.recipe_structure(edited, TRANSPORT, format="xml")
    assert s.step(TD + "PutDownTheDrink").parameter(KNOWROB.toLocation).value == str(KNOWROB.Place)
    assert [step.iri.split("#")[1] for step in s.steps] == ["CarryTheDrink", "PickUpTheDrink", "PutDownTheDrink"]
    assert recipe_editor.write_recipe(s, edited, format="xml") == edited


def test_a_cycle_is_refused_naming_it():
    s = recipe_editor.recipe_structure(TRANSPORT_FILE.read_text(), TRANSPORT, format="xml")
    cyclic = replace(s, orderings=(*s.orderings, recipe_editor.Ordering(TD + "PutDownTheDrink", TD + "PickUpTheDrink")))
    with pytest.raises(recipe_editor.RecipeCycleError) as refused:
        recipe_editor.write_recipe(cyclic, TRANSPORT_FILE.read_text(), format="xml")
    text = str(refused.value)
    assert "cycle" in text and "PutDownTheDrink before PickUpTheDrink" in text
    assert set(refused.value.cycle) >= {TD + "PutDownTheDrink", TD + "PickUpTheDrink"}


# ------------------------------------------------------------------------------------------ the pages


class FormValues(HTMLParser):
    """The values a browser without JavaScript would send for the form ``form_id``."""

    def __init__(self, form_id: str) -> None:
        super().__init__()
        self.form_id, self.inside, self.values, self.select, self.in_template = form_id, False, {}, None, 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "form" and a.get("id") == self.form_id:
            self.inside = True
        if tag == "template":
            self.in_template += 1
        if not self.inside or self.in_template:
            return
        if tag == "input" and a.get("name") and a.get("type") not in ("checkbox", "submit"):
            self.values[a["name"]] = a.get("value", "")
        if tag == "input" and a.get("type") == "checkbox" and "checked" in a:
            self.values[a["name"]] = "on"
        if tag == "select":
            self.select = a["name"]
            self.values.setdefault(self.select, "")
        if tag == "option" and self.select and "selected" in a:
            self.values[self.select] = a.get("value", "")

    def handle_endtag(self, tag):
        if tag == "form":
            self.inside = False
        if tag == "template":
            self.in_template -= 1
        if tag == "select":
            self.select = None


def form_values(html: str) -> dict:
    parser = FormValues("recipe-form")
    parser.feed(html)
    assert parser.values, "no recipe form on the page"
    return parser.values


@pytest.fixture
def paper(db, owner):
    """Every file of the paper's fixtures as a public document owned by ``owner``."""
    for path in fixture_files():
        document_import(owner=owner, source=path.read_bytes(), file_name=path.name, kind=fixture_kind(path))
    return Document.objects.get(slug="transport-drink")


def editor_url(slug="transport-drink"):
    return reverse("pages:recipe-edit", args=[slug])


def test_the_document_page_links_to_the_editor(client, paper, owner):
    client.force_login(owner)
    page = client.get(reverse("pages:document-detail", args=["transport-drink"])).content.decode()
    assert 'id="recipe-editor-link"' in page and editor_url() in page


def test_saving_from_the_form_makes_a_new_revision(client, paper, owner):
    client.force_login(owner)
    page = client.get(editor_url())
    assert page.status_code == 200
    data = form_values(page.content.decode())
    # the form shows the steps in order, with prefixed names
    assert data["step-0-key"] == TD + "PickUpTheDrink"
    assert data["step-2-to"] == "core:SymbolicPose"
    data.update({"recipe-label": "transport a drink carefully", "message": "a clearer name", "action": "save"})
    data["step-2-capabilities"] += " srdl2-cap:move_base"
    answer = client.post(editor_url(), data)
    assert answer.status_code == 302, answer.content.decode()[:2000]
    paper.refresh_from_db()
    assert paper.current_revision.number == 2 and paper.current_revision.message == "a clearer name"
    s = recipe_editor.recipe_structure(paper.current_revision.source, TRANSPORT, format=paper.current_revision.format)
    assert s.label == "transport a drink carefully"
    assert str(SRDL_CAP.move_base) in s.step(TD + "PutDownTheDrink").capabilities
    # the rest of the document is kept: the other steps exactly as they were
    first = Revision.objects.get(document=paper, number=1)
    old = recipe_editor.recipe_structure(first.source, TRANSPORT, format=first.format)
    assert s.step(TD + "PickUpTheDrink") == old.step(TD + "PickUpTheDrink")


def test_a_new_step_without_javascript(client, paper, owner):
    client.force_login(owner)
    data = form_values(client.get(editor_url()).content.decode())
    page = client.post(editor_url(), {**data, "action": "add-step"})
    assert page.status_code == 200
    data = form_values(page.content.decode())
    assert data["step-count"] == "4" and data["step-3-key"].startswith("new-")
    data.update(
        {
            "step-3-label": "look around",
            "step-3-action": "knowrob:Reaching",
            "step-3-position": "0",  # first: no constraint names it
            "message": "look first",
            "action": "save",
        }
    )
    assert client.post(editor_url(), data).status_code == 302
    paper.refresh_from_db()
    s = recipe_editor.recipe_structure(paper.current_revision.source, TRANSPORT, format="xml")
    assert s.steps[0].label == "look around" and s.steps[0].iri == TD + "LookAround"
    assert s.steps[0].action_classes == (str(KNOWROB.Reaching),)


def test_a_cycle_from_the_form_is_refused_and_what_was_typed_is_kept(client, paper, owner):
    client.force_login(owner)
    data = form_values(client.get(editor_url()).content.decode())
    data.update(
        {
            "order-count": "4",
            "order-3-before": TD + "PutDownTheDrink",
            "order-3-after": TD + "PickUpTheDrink",
            "recipe-label": "a label I typed",
            "step-1-object": "knowrob:Cup",
            "message": "loop",
            "action": "save",
        }
    )
    page = client.post(editor_url(), data)
    assert page.status_code == 400
    html = page.content.decode()
    assert "form a cycle" in html and "PutDownTheDrink before PickUpTheDrink" in html
    kept = form_values(html)
    assert kept["recipe-label"] == "a label I typed" and kept["step-1-object"] == "knowrob:Cup"
    assert kept["order-3-before"] == TD + "PutDownTheDrink"
    paper.refresh_from_db()
    assert paper.current_revision.number == 1


def test_bad_names_are_refused_and_kept(client, paper, owner):
    client.force_login(owner)
    data = form_values(client.get(editor_url()).content.decode())
    data.update({"step-0-action": "knowrbo:PickingUpAnObject", "message": "typo", "action": "save"})
    page = client.post(editor_url(), data)
    assert page.status_code == 400
    html = page.content.decode()
    assert "is neither an IRI nor a prefixed name" in html and "step 1" in html
    assert form_values(html)["step-0-action"] == "knowrbo:PickingUpAnObject"
    # nothing changed at all: refused too, with the message of the normal path
    data = form_values(client.get(editor_url()).content.decode())
    page = client.post(editor_url(), {**data, "message": "nothing", "action": "save"})
    assert page.status_code == 400 and "nothing to save" in page.content.decode()
    assert Revision.objects.filter(document=paper).count() == 1


def test_a_stale_base_is_a_conflict(client, paper, owner):
    client.force_login(owner)
    data = form_values(client.get(editor_url()).content.decode())
    source = paper.current_revision.source.replace("transport a drink</rdfs:label>", "transport a drink!</rdfs:label>")
    revision_create(document=paper, author=owner, source=source, message="meanwhile", base_revision_number=1)
    data.update({"recipe-label": "mine", "message": "mine", "action": "save"})
    page = client.post(editor_url(), data)
    assert page.status_code == 409
    html = page.content.decode()
    assert 'id="conflict"' in html and form_values(html)["recipe-label"] == "mine"
    assert form_values(html)["base_revision"] == "2"
    paper.refresh_from_db()
    assert paper.current_revision.number == 2


def test_permissions_are_those_of_every_edit(client, paper, stranger):
    assert client.get(editor_url()).status_code == 302  # anonymous: to the login page
    client.force_login(stranger)
    assert client.get(editor_url()).status_code == 403
    assert client.post(reverse("pages:recipe-verdict", args=["transport-drink"]), {}).status_code == 403
    page = client.get(reverse("pages:document-detail", args=["transport-drink"])).content.decode()
    assert 'id="recipe-editor-link"' not in page


def test_the_draft_verdict_changes_with_the_draft_and_saves_nothing(client, paper, owner):
    client.force_login(owner)
    data = form_values(client.get(editor_url()).content.decode())
    url = reverse("pages:recipe-verdict", args=["transport-drink"]) + "?recipe=" + quote(TRANSPORT, safe="")
    answer = client.post(url, data).json()
    assert answer["ok"]
    verdicts = {v["robot"].split("#")[1]: v for v in answer["verdicts"]}
    assert {"amigo-robot1", "cob3-4-robot1"} <= set(verdicts)
    assert all(v["executable"] for v in verdicts.values())
    assert answer["order"] == [TD + "PickUpTheDrink", TD + "CarryTheDrink", TD + "PutDownTheDrink"]
    # a capability no robot has: every robot misses it, in the table too
    data["step-1-capabilities"] += " srdl2-cap:FlyingCapability"
    answer = client.post(url, data).json()
    for v in answer["verdicts"]:
        assert not v["executable"] and str(SRDL_CAP.FlyingCapability) in v["missing_capabilities"]
    assert "✗" in answer["html"]
    # without JavaScript: the same table in the page, what was typed kept
    page = client.post(editor_url(), {**data, "action": "verdict"})
    assert page.status_code == 200
    html = page.content.decode()
    assert 'id="verdict-table"' in html and html.count('class="cannot"') >= 2
    assert "srdl2-cap:FlyingCapability" in form_values(html)["step-1-capabilities"]
    # bad input: a message, not a table
    bad = client.post(url, {**data, "step-0-action": "nope:X"})
    assert bad.status_code == 400 and "nope:X" in bad.json()["error"]
    assert Revision.objects.filter(document=paper).count() == 1


def test_the_action_classes_offered_come_from_the_knowledge_base(client, paper, owner):
    client.force_login(owner)
    classes = recipe_editor.action_classes(user=owner, document=paper)
    by_iri = {c.iri: c for c in classes}
    # decomposed by an HTN method (plannable), and below knowrob:Action in the core ontology
    assert by_iri[str(KNOWROB.PickingUpAnObject)].plannable
    assert "http://roboearth-deliberation.org/kb/core.owl#FreeArmForGrasping" in by_iri
    url = reverse("pages:recipe-action-classes", args=["transport-drink"])
    hits = client.get(url, {"q": "picking"}).json()["classes"]
    assert hits and hits[0]["name"] == "knowrob:PickingUpAnObject"
    page = client.get(editor_url()).content.decode()
    assert '<option value="knowrob:PickingUpAnObject">' in page
