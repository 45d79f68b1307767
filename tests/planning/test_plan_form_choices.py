"""The plan form offers what the knowledge base holds (issue 10 items 5 and 6, the site's part): the robots
whose capabilities match the recipe, the maps, and each typed parameter's candidates in each map, as
select lists with their labels; a refused request keeps what was chosen and says why in the page's words
(the verdict first, no command-line syntax); a run without a plan says the capabilities matched and shows
the planner's explanation."""

import re
from pathlib import Path

import pytest
from django.urls import reverse

from roboearth_web.knowledge.services import document_import
from roboearth_web.planning.models import PlanRun
from tests.paper import AMIGO, COB, KB, TASK, WORLD

REPO = Path(__file__).resolve().parents[2]
PIONEER = KB + "pioneer.owl#pioneer-robot1"
BED_TOP = KB + "paper-world.owl#bed1-top"
COKE_POSE = KB + "paper-world.owl#coke1-pose"

pytestmark = pytest.mark.django_db


@pytest.fixture
def kb(paper_documents, owner):
    pioneer = REPO / "tests" / "deliberation" / "data" / "pioneer.owl"
    document_import(owner=owner, source=pioneer.read_bytes(), file_name="pioneer.owl", kind="robot")
    return paper_documents


def _select(html: str, name: str) -> str:
    match = re.search(rf'<select name="{name}"[^>]*>(.*?)</select>', html, re.S)
    assert match, f"no select list {name!r}"
    return match.group(1)


def _options(select_html: str) -> list[str]:
    return re.findall(r'<option value="([^"]*)"', select_html)


def test_the_form_offers_the_robots_that_can_the_maps_and_the_parameters_candidates(kb, owner, client):
    client.force_login(owner)
    html = client.get(reverse("planning:run-new"), {"task": TASK}).content.decode()
    robots = _options(_select(html, "robot"))
    assert AMIGO in robots and COB in robots and PIONEER not in robots  # the Pioneer has no arm
    assert WORLD in _options(_select(html, "environment"))
    drop_off = _select(html, "param_toLocation")
    assert re.search(r'<optgroup label="[^"]+">', drop_off)  # grouped by map
    assert BED_TOP in _options(drop_off) and COKE_POSE in _options(drop_off)  # the map's SymbolicPoses
    assert KB + "paper-world.owl#cabinet1" not in _options(drop_off)  # a Cupboard is no SymbolicPose


def test_the_recipe_page_form_offers_the_same_choices_to_signed_in_users(kb, owner, client):
    client.force_login(owner)
    html = client.get(reverse("planning:recipe", args=["transport-drink"])).content.decode()
    assert COB in _options(_select(html, "robot")) and BED_TOP in _options(_select(html, "param_toLocation"))
    assert "capabilities match" in html


def test_choosing_from_the_lists_plans(kb, owner, client):
    client.force_login(owner)
    response = client.post(
        reverse("planning:run-create"),
        {"task": TASK, "robot": COB, "environment": WORLD, "param_toLocation": BED_TOP},
    )
    assert response.status_code == 302, response.content.decode()[:2000]
    run = PlanRun.objects.get()
    assert run.params == {"http://ias.cs.tum.edu/kb/knowrob.owl#toLocation": BED_TOP} and run.plans


def test_a_missing_parameter_is_explained_in_the_pages_words_and_the_choices_are_kept(kb, owner, client):
    client.force_login(owner)
    response = client.post(reverse("planning:run-create"), {"task": TASK, "robot": AMIGO, "environment": WORLD})
    assert response.status_code == 400
    html = response.content.decode()
    assert "The robot can execute this recipe (its capabilities match), but it cannot be planned as asked" in html
    assert "choose a value for toLocation in the form" in html and "--param" not in html
    assert re.search(rf'<option value="{re.escape(AMIGO)}" selected>', _select(html, "robot"))
    assert re.search(rf'<option value="{re.escape(WORLD)}" selected>', _select(html, "environment"))
    assert PlanRun.objects.count() == 0


def test_a_value_that_is_not_a_candidate_of_the_chosen_map_is_refused_by_the_form(kb, owner, client):
    client.force_login(owner)
    response = client.post(
        reverse("planning:run-create"),
        {"task": TASK, "robot": AMIGO, "environment": WORLD, "param_toLocation": KB + "paper-world.owl#cabinet1"},
    )
    assert response.status_code == 400
    html = response.content.decode()
    assert "That value is not in the map you chose" in html
    assert re.search(rf'<option value="{re.escape(AMIGO)}" selected>', _select(html, "robot"))
    assert PlanRun.objects.count() == 0


def test_a_robot_that_can_but_gets_no_plan_shows_the_planners_explanation(kb, owner, client):
    # the drink's own pose is unreachable once it is picked up: the capabilities match, the planner explains
    client.force_login(owner)
    response = client.post(
        reverse("planning:run-create"),
        {"task": TASK, "robot": AMIGO, "environment": WORLD, "param_toLocation": COKE_POSE},
    )
    assert response.status_code == 302
    run = PlanRun.objects.get()
    assert run.executable is False and not run.plans and not run.missing
    html = client.get(response["Location"]).content.decode()
    assert "No plan in this environment." in html and "its capabilities match" in html
    assert "the task (carry-while-moving amigo-robot1 coke1 coke1-pose) cannot be achieved" in html
