"""The plan page's timeline (issue 11): the chosen plan's expected start and end per action and the door
windows, as server-rendered SVG (no script), with the same numbers as a table."""

from __future__ import annotations

import re

import pytest
from django.urls import reverse

from roboearth_web.planning.models import PlanRun
from roboearth_web.planning.services import plan_run_create
from roboearth_web.planning.templatetags.plan_timeline import timeline
from tests.paper import AMIGO, KB, TASK, WORLD

pytestmark = pytest.mark.django_db
DROP_OFF = {"toLocation": KB + "paper-world.owl#bed1-top"}


def test_the_plan_page_draws_the_chosen_plans_timeline_with_the_door_window(paper_documents, owner, client):
    run = plan_run_create(task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner)
    chosen = run.plans[run.chosen]
    assert chosen["times"] and chosen["doors"]
    client.force_login(owner)
    page = client.get(reverse("planning:run-detail", args=[run.pk])).content.decode()
    section = page[page.index('<section class="timeline"') : page.index("</section>", page.index('class="timeline"'))]
    assert "Timeline of the chosen plan" in section and "<script" not in section
    assert f"{chosen['duration']:.1f} s in all" in section
    bars = re.findall(r'<g class="step (drive|arm)" data-step="(\d+)">', section)
    assert [int(n) for _, n in bars] == list(range(1, chosen["actions"] + 1))
    assert [k for k, _ in bars].count("drive") == sum(1 for s in chosen["steps"] if s[0] == "!move-to")
    # each bar's title gives the step and its times; the bars start left to right in plan order
    actions = [(s, t) for s, t in zip(chosen["steps"], chosen["times"]) if not s[0].startswith("!!")]
    titles = re.findall(r"<title>\((.*?)\): ([\d.]+) s to ([\d.]+) s</title>", section)
    assert [t[0] for t in titles] == [" ".join(s) for s, _ in actions]
    assert [(float(a), float(b)) for _, a, b in titles] == [(round(t[0], 1), round(t[1], 1)) for _, t in actions]
    xs = [
        float(x)
        for x in re.findall(
            r'<g class="step \w+" data-step="\d+">\s*<text[^>]*>[^<]*</text>\s*<rect x="([\d.]+)"', section
        )
    ]
    assert xs == sorted(xs) and xs[0] < xs[-1]
    # the door's window: pressed when the press step starts, open for the map's 45 s
    door = chosen["doors"][0]
    assert '<g class="door-window" data-door="door1">' in section
    assert f"pressed (button1) at {door['pressed_at']:.1f} s, open until {door['open_until']:.1f} s (45.0 s)" in section
    assert "<table>" in section and section.count("<tr>") >= chosen["actions"] + 1


def test_a_plan_without_times_shows_no_timeline(paper_documents, owner, client):
    run = plan_run_create(task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner)
    result = dict(run.result)
    result["plans"] = [{k: v for k, v in p.items() if k not in ("times", "doors", "duration")} for p in run.plans]
    PlanRun.objects.filter(pk=run.pk).update(result=result)
    client.force_login(owner)
    page = client.get(reverse("planning:run-detail", args=[run.pk])).content.decode()
    assert 'class="timeline"' not in page and 'id="plans"' in page


def test_the_layout_scales_to_the_longest_of_plan_and_door_windows():
    plan = {
        "steps": [["!move-to", "r", "a", "b"], ["!!visit", "b"], ["!press-button", "arm", "button1"]],
        "times": [[0.0, 10.0], [10.0, 10.0], [10.0, 20.0]],
        "duration": 20.0,
        "doors": [{"door": "door1", "button": "button1", "pressed_at": 10.0, "open_until": 40.0, "window": 30.0}],
    }
    chart = timeline(plan)
    assert [r["number"] for r in chart["rows"]] == [1, 2]  # bookkeeping gets no bar
    first, second = chart["rows"]
    (window,) = chart["windows"]
    assert first["x"] == chart["label_width"] and window["x"] + window["w"] == pytest.approx(chart["chart_end"])
    assert second["w"] == pytest.approx(first["w"]) and window["w"] == pytest.approx(3 * first["w"])
    assert timeline({"steps": [["!grasp"]], "times": []}) is None and timeline(None) is None
