"""Issue 14 item 7 in a real browser (Debian's Chromium through Playwright): a recipe built in the
structured editor (steps added, ordered, a cycle and a forbidden move refused as they are made, the
capability verdicts following the draft), saved as a new revision, and planned for a robot with the
plan form."""

from __future__ import annotations

import pytest

from roboearth_web.knowledge import recipe_editor
from roboearth_web.knowledge.models import Document
from roboearth_web.knowledge.services import document_create
from tests.paper import KB

pytestmark = [pytest.mark.browser, pytest.mark.django_db(transaction=True)]

SC = "http://example.org/serve-coke.owl#"
SKELETON = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix knowrob: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
@prefix sc: <http://example.org/serve-coke.owl#> .

<http://example.org/serve-coke.owl> a owl:Ontology ;
    owl:imports <http://roboearth-deliberation.org/kb/srdl2-fragment.owl> .

sc:BringTheCoke a owl:Class ; rdfs:label "bring the coke" ;
    rdfs:subClassOf knowrob:PuttingSomethingSomewhere ,
        [ a owl:Restriction ; owl:onProperty knowrob:subAction ; owl:someValuesFrom sc:PickUpTheCoke ] .

sc:PickUpTheCoke a owl:Class ; rdfs:label "pick up the coke" ; rdfs:subClassOf knowrob:PickingUpAnObject ,
    [ a owl:Restriction ; owl:onProperty knowrob:objectActedOn ; owl:someValuesFrom knowrob:Drink ] .
"""


def add_step(page, label: str, action: str, *, obj: str = "", to: str = "", capabilities: str = "") -> str:
    page.click("#add-step")
    step = page.locator("#recipe-steps li.recipe-step").last
    step.locator(".step-label").fill(label)
    step.locator(".step-action").fill(action)
    step.locator(".step-object").fill(obj)
    step.locator(".step-to").fill(to)
    step.locator(".step-capabilities").fill(capabilities)
    step.locator(".step-label").dispatch_event("change")
    return step.get_attribute("data-key")


def drag(page, source, target) -> None:
    """Drags with the mouse from the middle of ``source`` to the top of ``target``."""
    target.scroll_into_view_if_needed()
    source.scroll_into_view_if_needed()
    start, end = source.bounding_box(), target.bounding_box()
    page.mouse.move(start["x"] + start["width"] / 2, start["y"] + start["height"] / 2)
    page.mouse.down()
    page.mouse.move(end["x"] + end["width"] / 2, end["y"] - 10, steps=8)
    page.mouse.up()


def amigo_row(page):
    return page.locator("#verdict-table tr", has_text="amigo-robot1")


def test_a_recipe_built_in_the_editor_is_saved_and_planned(signed_in, live_server, paper_documents, ada):
    document_create(owner=ada, kind="recipe", slug="serve-coke", title="Serve coke", source=SKELETON, format="turtle")
    page = signed_in
    page.goto(f"{live_server.url}/documents/serve-coke/")
    page.click("#recipe-editor-link")
    page.wait_for_selector("#verdict-table")  # the draft's verdicts, fetched as the page opens
    assert page.locator("#recipe-steps li.recipe-step").count() == 1
    first = page.locator("#recipe-steps li.recipe-step").first.get_attribute("data-key")
    assert first == SC + "PickUpTheCoke"

    # the capability-free draft: Amigo can; a capability no robot has: it cannot, as soon as it is typed
    assert "yes" in amigo_row(page).locator("td.can").inner_text()
    carry = add_step(
        page,
        "carry the coke",
        "knowrob:CarryingWhileLocomoting",
        obj="knowrob:Drink",
        capabilities="srdl2-cap:FlyingCapability",
    )
    page.wait_for_selector("#verdict-table tr.cannot")
    assert "no" in amigo_row(page).locator("td.can").inner_text()
    page.locator("#recipe-steps li.recipe-step").last.locator(".step-capabilities").fill("srdl2-cap:move_base")
    page.wait_for_selector("#verdict-table tr.cannot", state="detached")
    put = add_step(
        page, "put the coke down", "knowrob:PuttingDownAnObject", obj="knowrob:Drink", to="core:SymbolicPose"
    )

    # no constraint yet: a step moves freely, by dragging and by the keyboard
    steps = page.locator("#recipe-steps li.recipe-step")
    drag(page, steps.nth(2).locator(".drag-handle"), steps.nth(1).locator(".drag-handle"))
    assert [s.get_attribute("data-key") for s in steps.all()] == [first, put, carry]
    assert steps.nth(1).locator(".step-position").input_value() == "2"  # what a form without the script sends
    steps.nth(1).locator(".drag-handle").focus()
    page.keyboard.press("ArrowDown")
    assert [s.get_attribute("data-key") for s in steps.all()] == [first, carry, put]

    # ordered as listed: pick up, carry, put down
    page.click("#order-as-listed")
    assert page.locator("#recipe-orders li.recipe-order").count() == 2
    # a constraint closing a cycle is refused as it is made, naming the cycle
    page.click("#add-order")
    row = page.locator("#recipe-orders li.recipe-order").last
    row.locator(".order-before").select_option(put)
    row.locator(".order-after").select_option(first)
    message = page.inner_text("#order-message")
    assert "cycle" in message and "put the coke down before pick up the coke" in message
    assert row.locator(".order-after").input_value() == ""
    row.locator(".order-remove").element_handle().click()  # the row goes: a fixed handle, not the (moving) .last
    assert page.locator("#recipe-orders li.recipe-order").count() == 2
    # a move the constraints forbid is refused: by dragging, and by the keyboard
    drag(page, steps.last.locator(".drag-handle"), steps.first.locator(".drag-handle"))
    assert "Refused" in page.inner_text("#order-message")
    steps.last.locator(".drag-handle").focus()
    page.keyboard.press("ArrowUp")
    assert "must come before" in page.inner_text("#order-message")
    assert [s.get_attribute("data-key") for s in steps.all()] == [first, carry, put]

    page.fill("#recipe-message", "carry it and put it down")
    page.click("#recipe-save")
    page.wait_for_load_state("load")
    document = Document.objects.get(slug="serve-coke")
    assert document.current_revision.number == 2
    saved = recipe_editor.recipe_structure(document.current_revision.source, SC + "BringTheCoke", format="turtle")
    assert [s.label for s in saved.steps] == ["pick up the coke", "carry the coke", "put the coke down"]
    assert {(o.before.split("#")[1], o.after.split("#")[1]) for o in saved.orderings} == {
        ("PickUpTheCoke", "CarryTheCoke"),
        ("CarryTheCoke", "PutTheCokeDown"),
    }
    # the editor reads the saved recipe back
    assert page.locator("#recipe-steps li.recipe-step").count() == 3

    # planned for Amigo with the plan form
    page.wait_for_selector("#verdict-table")
    amigo_row(page).locator("text=plan for this robot").click()
    assert page.input_value("#id_robot") == KB + "amigo.owl#amigo-robot1"
    page.select_option("#id_environment", KB + "paper-world.owl#paper-world-map")
    page.select_option("#id_param_toLocation", f"{KB}paper-world.owl#bed1-top")
    page.click("#plan-form button.primary")
    page.wait_for_selector("#plans", timeout=120000)
    chosen = page.locator("details.plan.chosen").inner_text()
    assert "coke1" in chosen and "bed1-top" in chosen
