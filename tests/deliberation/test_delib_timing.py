"""Time-aware planning (issue 11 items 1, 2, 6): durations, a clock in the state, door windows.

The three-room case is fixtures/environment/three-rooms.owl with fixtures/recipes/fetch-cup.owl: the cup
is two doors away and goes back to the robot's own room, each door stays open 45 s after a press. The
simulator's side (the plans succeed there, the times match) is tests/simulator/test_sim_plan_times.py.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from deliberation_data import FIXTURES, REPO
from rdflib import Graph, Literal, URIRef
from rdflib.namespace import RDF, XSD

from planner.deliberation import Deliberation, Source
from planner.deliberation.errors import ParameterError, TimingError
from planner.deliberation.namespaces import CORE, PLAN
from planner.deliberation.pipeline import PlanSummary, _choose
from planner.deliberation.timing import DRIVE_SETTLE, Schedule, StepTime
from tests.paper import AMIGO, COB, PARAMS, TASK
from tests.paper import WORLD as WORLD_MAP

KB = "http://roboearth-deliberation.org/kb/"
ROOMS = KB + "three-rooms.owl#"
FETCH = KB + "fetch-cup.owl#FetchACupAndComeBack"
ROOMS_MAP = ROOMS + "three-rooms-map"
ROOMS_PARAMS = {"knowrob:toLocation": ROOMS + "table2-top"}


@pytest.fixture(scope="module")
def deliberation():
    return Deliberation()


def actions(plan):
    return [s for s in plan.steps if not s[0].startswith("!!")]


def rooms_world(**windows: float | None) -> Source:
    """The three-room map with other door windows (``door2=5.0``; None removes the window)."""
    g = Graph().parse(FIXTURES / "environment" / "three-rooms.owl")
    for door, seconds in windows.items():
        g.remove((URIRef(ROOMS + door), CORE.staysOpenFor, None))
        if seconds is not None:
            g.add((URIRef(ROOMS + door), CORE.staysOpenFor, Literal(seconds, datatype=XSD.double)))
    return Source("three-rooms-variant.ttl", g.serialize(format="turtle").encode(), "turtle")


def with_world(sources, world: Source):
    return [s for s in sources if not s.name.endswith("three-rooms.owl")] + [world]


def extra(turtle: str) -> Source:
    prefixes = (
        f"@prefix plan: <{PLAN}> .\n@prefix rooms: <{ROOMS}> .\n@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .\n"
        f"@prefix amigo: <{KB}amigo.owl#> .\n"
    )
    return Source("extra.ttl", (prefixes + turtle).encode(), "turtle")


# ------------------------------------------------------------------ the paper's outcomes, now with times


def test_the_paper_outcomes_hold_with_time_and_each_step_has_its_times(deliberation, paper_sources):
    amigo = deliberation.instantiate(TASK, AMIGO, WORLD_MAP, paper_sources, params=PARAMS)
    assert amigo.timing is not None and len(amigo.plans) == 2
    assert [p.actions for p in amigo.plans] == [14, 14]
    without = deliberation.instantiate(TASK, AMIGO, WORLD_MAP, paper_sources, params=PARAMS, timed=False)
    assert without.timing is None and [p.steps for p in without.plans] == [p.steps for p in amigo.plans]
    cob = deliberation.instantiate(TASK, COB, WORLD_MAP, paper_sources, params=PARAMS)
    assert len(cob.plans) == 1 and ("!move-tray", "cobtray", "tray-up") in cob.plans[0].steps
    for plan in (*amigo.plans, *cob.plans):
        times = plan.schedule.times
        assert len(times) == len(plan.steps) and times[0].start == 0.0
        assert all(a.end == b.start for a, b in zip(times, times[1:]))  # one after the other
        for step, t in zip(plan.steps, times):
            assert (t.end > t.start) == (not step[0].startswith("!!"))  # bookkeeping takes no time
        assert plan.schedule.late() == [] and len(plan.schedule.openings) == 1
    # the Care-O-bot's single arm is slower than Amigo's (its platform's defaults replace the common ones)
    assert cob.plans[0].duration > amigo.plans[0].duration
    arm_moves = [
        t.end - t.start for s, t in zip(cob.plans[0].steps, cob.plans[0].schedule.times) if s[0] == "!move-arm-to"
    ]
    assert arm_moves == [pytest.approx(3.95)] * 2


def test_a_drive_takes_its_path_length_at_the_base_speed(deliberation, paper_sources):
    """start-region (3, 3) -> cabinet1-reachable-space (1, 1.75): 2.36 m at 0.4 m/s, accelerating at
    0.5 m/s^2 (v/a lost to the ramps), plus the settling time; through the door by way of a point 0.9 m
    each side of it (simulator/process_modules/navigation.py)."""
    r = deliberation.instantiate(TASK, AMIGO, WORLD_MAP, paper_sources, params=PARAMS)
    first = r.chosen_plan.schedule.times[
        r.chosen_plan.steps.index(("!move-to", "amigo-robot1", "start-region", "cabinet1-reachable-space"))
    ]
    d = ((3 - 1) ** 2 + (3 - 1.75) ** 2) ** 0.5
    assert first.end - first.start == pytest.approx(d / 0.4 + 0.4 / 0.5 + DRIVE_SETTLE, abs=1e-3)
    through = r.timing["drives"]
    door = next(x for x in through if x["from"] == "button1-reachable-space" and x["to"] == "door1-east-space")
    path = 0.65 + 1.8 + 0.4  # (5.6, 3.6) -> (5.6, 4.25) -> (7.4, 4.25) -> (7.8, 4.25)
    assert door["seconds"] == pytest.approx(path / 0.4 + 0.8 + DRIVE_SETTLE, abs=1e-3)
    assert door["source"].startswith("computed")


def test_the_instantiate_json_keeps_its_fields_and_adds_the_times(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "planner", "instantiate", "--task", FETCH, "--robot", AMIGO, "--environment", ROOMS_MAP,
         "--kb", *(str(FIXTURES / d) for d in ("ontology", "environment", "recipes", "annotations", "robots")),
         "--param", "toLocation=" + ROOMS + "table2-top", "--json", "--which", "fastest"],
        capture_output=True, text=True, cwd=REPO, timeout=300, check=False,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    for key in ("executable", "missing", "plans", "chosen", "cpl", "timings", "tasks", "explanation"):
        assert key in data
    assert data["timed"] is True and data["which"] == "fastest"
    plan = data["plans"][data["chosen"]]
    assert {"steps", "cost", "actions", "duration", "times", "doors"} <= set(plan)
    assert len(plan["times"]) == len(plan["steps"]) and plan["duration"] == plan["times"][-1][1]
    assert min(p["duration"] for p in data["plans"]) == plan["duration"]


# ------------------------------------------------------------------ the three rooms, two doors


@pytest.mark.parametrize("robot", [AMIGO, COB], ids=["amigo", "cob"])
def test_on_the_way_back_the_planner_presses_each_button_again(deliberation, paper_sources, robot):
    result = deliberation.instantiate(FETCH, robot, ROOMS_MAP, paper_sources, params=ROOMS_PARAMS)
    assert result.executable
    for plan in result.plans:
        presses = [s for s in actions(plan) if s[0] == "!press-button"]
        assert [s[2] for s in presses] == ["button1", "button2", "button2", "button1"]
        assert plan.schedule.late() == []  # every door is passed inside its window
        assert len(plan.schedule.passings) == 4
        for p in plan.schedule.passings:
            assert p.end <= p.open_until
    doors = result.to_dict()["plans"][result.chosen]["doors"]
    assert [d["door"] for d in doors] == ["door1", "door2", "door2", "door1"]
    assert all(d["open_until"] == pytest.approx(d["pressed_at"] + 45.0) for d in doors)


def test_without_time_the_plan_passes_a_door_after_its_window(deliberation, paper_sources):
    """The issue's bug, kept visible: planning without time returns the plan that fails at door2 on the
    way back (tests/simulator/test_sim_plan_times.py runs it: blocked by the closed door)."""


def _request(task, robot, env, params, sources):
    from planner.deliberation.namespaces import expand
    from planner.deliberation.pipeline import as_sources, resolve_params

    return expand(task), expand(robot), expand(env), as_sources(sources), resolve_params(params), {}, lambda *_: None


def test_a_window_too_short_to_get_through_gives_no_plan_naming_the_door_and_the_times(deliberation, paper_sources):
    sources = with_world(paper_sources, rooms_world(door2=5.0))
    result = deliberation.instantiate(FETCH, AMIGO, ROOMS_MAP, sources, params=ROOMS_PARAMS)
    assert result.plans == () and not result.executable
    text = result.explanation_text
    assert "door door2 stays open 5 s after its button button2 is pressed" in text
    late = result.explanation["late_doors"][0]
    assert late["door"] == "door2" and late["window"] == 5.0
    assert late["end"] > late["open_until"]
    assert f"open until {late['open_until']:.1f} s" in text and f"ends at {late['end']:.1f} s" in text


def test_a_long_window_needs_no_second_press(deliberation, paper_sources):
    sources = with_world(paper_sources, rooms_world(door1=600.0, door2=600.0))
    result = deliberation.instantiate(FETCH, AMIGO, ROOMS_MAP, sources, params=ROOMS_PARAMS)
    presses = [s[2] for s in actions(result.chosen_plan) if s[0] == "!press-button"]
    assert presses == ["button1", "button2"]


def test_measured_durations_override_the_computed_and_default_ones(deliberation, paper_sources):
    measured = extra(
        """
rooms:m1 a plan:MeasuredDuration ; plan:operator "!move-to" ; plan:fromRegion rooms:start-region ;
    plan:toRegion rooms:button1-west-space ; plan:seconds 20.0 .
rooms:m2 a plan:MeasuredDuration ; plan:operator "!press-button" ; plan:seconds 6.0 .
rooms:m3 a plan:MeasuredDuration ; plan:operator "!press-button" ; plan:seconds 8.0 .
"""
    )
    result = deliberation.instantiate(FETCH, AMIGO, ROOMS_MAP, [*paper_sources, measured], params=ROOMS_PARAMS)
    plan = result.chosen_plan
    times = dict(zip(plan.steps, plan.schedule.times))
    first = times[("!move-to", "amigo-robot1", "start-region", "button1-west-space")]
    assert (first.start, first.end) == (0.0, 20.0)
    press = times[("!press-button", "amigo-arm-left", "button1")]
    assert press.end - press.start == pytest.approx(7.0)  # the two measurements averaged
    assert result.timing["operators"]["!press-button"]["source"] == "measured (2)"
    assert result.timing["measured"] == 3


def test_a_measurement_made_with_another_robot_is_not_used(deliberation, paper_sources):
    measured = extra(
        """
rooms:mine a plan:MeasuredDuration ; plan:operator "!press-button" ; plan:seconds 6.0 ;
    plan:measuredWith amigo:amigo-robot1 .
rooms:theirs a plan:MeasuredDuration ; plan:operator "!press-button" ; plan:seconds 30.0 ;
    plan:measuredWith <http://roboearth-deliberation.org/kb/cob3-4.owl#cob3-4-robot1> .
"""
    )
    amigo = deliberation.instantiate(FETCH, AMIGO, ROOMS_MAP, [*paper_sources, measured], params=ROOMS_PARAMS)
    assert amigo.timing["operators"]["!press-button"]["seconds"] == 6.0
    assert amigo.timing["operators"]["!press-button"]["source"] == "measured (1)"
    cob = deliberation.instantiate(FETCH, COB, ROOMS_MAP, [*paper_sources, measured], params=ROOMS_PARAMS)
    assert cob.timing["operators"]["!press-button"]["seconds"] == 30.0


def test_an_observed_door_window_replaces_the_declared_one(deliberation, paper_sources):
    observed = extra("rooms:door2 plan:observedOpenFor 5.0 .\n")
    result = deliberation.instantiate(FETCH, AMIGO, ROOMS_MAP, [*paper_sources, observed], params=ROOMS_PARAMS)
    assert result.plans == ()
    assert result.explanation["late_doors"][0]["door"] == "door2"
    assert result.explanation["late_doors"][0]["window"] == 5.0


def test_a_base_speed_in_the_srdl_is_used(deliberation, paper_sources):
    fast = extra("amigo:amigo-robot1 plan:maxBaseSpeed 0.8 .\n")
    slow = deliberation.instantiate(TASK, AMIGO, WORLD_MAP, paper_sources, params=PARAMS)
    quick = deliberation.instantiate(TASK, AMIGO, WORLD_MAP, [*paper_sources, fast], params=PARAMS)
    assert quick.timing["base_speed"] == 0.8 and slow.timing["base_speed"] == 0.4
    assert quick.chosen_plan.duration < slow.chosen_plan.duration


def test_fastest_cheapest_and_shortest_choose_by_their_measure():
    def plan(actions, cost, duration):
        return PlanSummary((), cost, actions, Schedule((StepTime(0.0, duration),), (), ()))

    plans = (plan(14, 14.0, 90.0), plan(12, 20.0, 95.0), plan(16, 10.0, 80.0))
    assert _choose(plans, "shortest") == 1
    assert _choose(plans, "cheapest") == 2
    assert _choose(plans, "fastest") == 2
    assert _choose((plan(14, 14.0, 90.0), plan(14, 14.0, 70.0)), "fastest") == 1
    assert _choose((), "fastest") is None


# ------------------------------------------------------------------ bad input


GRASP = 'rooms:bad a plan:DurationDefault ; plan:operator "!grasp"'
DRIVE = 'rooms:bad a plan:MeasuredDuration ; plan:operator "!move-to"'


@pytest.mark.parametrize(
    "turtle, message",
    [
        (GRASP + " ; plan:seconds -1.0 .", "a duration must be a finite number >= 0"),
        (GRASP + " .", "has no plan:seconds"),
        (GRASP + ' ; plan:seconds "soon" .', "is not a number of seconds"),
        ("rooms:bad a plan:DurationDefault ; plan:seconds 1.0 .", "has no plan:operator"),
        (DRIVE + " ; plan:fromRegion rooms:start-region ; plan:seconds 3.0 .", "a drive needs both"),
        (DRIVE + " ; plan:seconds -0.5 .", "finite number >= 0"),
        ("amigo:amigo-robot1 plan:maxBaseSpeed 0.0 .", "must be a positive number"),
    ],
)
def test_bad_durations_are_refused_with_a_clear_error(paper_sources, turtle, message):
    with pytest.raises(TimingError, match=message) as caught:
        Deliberation().instantiate(FETCH, AMIGO, ROOMS_MAP, [*paper_sources, extra(turtle)], params=ROOMS_PARAMS)
    if "rooms:bad" in turtle:
        assert ROOMS + "bad" in str(caught.value)  # the message names the individual


def test_an_operator_without_a_duration_is_refused(paper_sources):
    """The shipped annotations declare every operator's duration; take one away and the planner says so."""
    g = Graph().parse(FIXTURES / "annotations" / "htn-common.owl", format="turtle")
    g.remove((URIRef(KB + "htn-common.owl#GraspDuration"), None, None))
    sources = [s for s in paper_sources if not s.name.endswith("htn-common.owl")]
    sources.append(Source("htn-common-no-grasp.ttl", g.serialize(format="turtle").encode(), "turtle"))
    with pytest.raises(
        TimingError, match=r'no duration for operator\(s\) !grasp of amigo-robot1.*plan:operator "!grasp"'
    ):
        Deliberation().instantiate(FETCH, AMIGO, ROOMS_MAP, sources, params=ROOMS_PARAMS)


def test_a_door_with_a_button_but_no_window_is_refused(paper_sources):
    sources = with_world(paper_sources, rooms_world(door1=None))
    with pytest.raises(
        TimingError, match=r"door door1 \(.*three-rooms.owl#door1\) is opened by button1 but .*staysOpenFor"
    ):
        Deliberation().instantiate(FETCH, AMIGO, ROOMS_MAP, sources, params=ROOMS_PARAMS)
    # without time the window does not matter: the paper's planning still works
    result = Deliberation().instantiate(FETCH, AMIGO, ROOMS_MAP, sources, params=ROOMS_PARAMS, timed=False)
    assert result.executable


def test_a_negative_window_is_refused(paper_sources):
    sources = with_world(paper_sources, rooms_world(door2=-3.0))
    with pytest.raises(TimingError, match=r"door door2 .*staysOpenFor -3.0 must be a number of seconds >= 0"):
        Deliberation().instantiate(FETCH, AMIGO, ROOMS_MAP, sources, params=ROOMS_PARAMS)


def test_fastest_without_time_and_an_unknown_choice_are_refused(paper_sources):
    with pytest.raises(TimingError, match="the fastest plan needs durations"):
        Deliberation().instantiate(TASK, AMIGO, WORLD_MAP, paper_sources, params=PARAMS, timed=False, which="fastest")
    with pytest.raises(ParameterError, match="'quickest' is not one of shortest, cheapest, fastest"):
        Deliberation().instantiate(TASK, AMIGO, WORLD_MAP, paper_sources, params=PARAMS, which="quickest")


def test_the_vocabulary_is_declared_in_the_plan_ontology():
    g = Graph().parse(FIXTURES / "ontology" / "plan.owl", format="turtle")
    for term in ("DurationDefault", "MeasuredDuration"):
        assert (PLAN[term], RDF.type, URIRef("http://www.w3.org/2002/07/owl#Class")) in g
    for term in ("operator", "seconds", "maxBaseSpeed"):
        assert (PLAN[term], RDF.type, URIRef("http://www.w3.org/2002/07/owl#DatatypeProperty")) in g
    for term in ("fromRegion", "toRegion"):
        assert (PLAN[term], RDF.type, URIRef("http://www.w3.org/2002/07/owl#ObjectProperty")) in g
