"""The planner's expected step times against the simulator's measured ones (issue 11 items 2 and 3).

- the paper's plans (Amigo, Care-O-bot) and the three-room plans: every step's simulated duration is
  within 25% of the duration the planner expected (the defaults in fixtures/annotations are calibrated
  on these runs; the drives are computed from the map and the base's speed);
- the three-room, two-door case (fixtures/environment/three-rooms.owl, fixtures/recipes/fetch-cup.owl):
  with time the planner's plan succeeds in the simulator, or the planner answers "no plan" naming the door
  window; never a plan that fails at a door. Without time its plan fails at door2 on the way back.
"""

from __future__ import annotations

import pytest
from rdflib import Graph, Literal, URIRef
from rdflib.namespace import XSD

from planner.deliberation import Deliberation, Source, sources_from_paths
from planner.deliberation.namespaces import CORE
from simulator.execution import run_plan
from tests.paper import AMIGO, COB, PARAMS, TASK
from tests.paper import WORLD as WORLD_MAP

KB = "http://roboearth-deliberation.org/kb/"
ROOMS = KB + "three-rooms.owl#"
FETCH = KB + "fetch-cup.owl#FetchACupAndComeBack"
ROOMS_MAP = ROOMS + "three-rooms-map"
ROOMS_PARAMS = {"knowrob:toLocation": ROOMS + "table2-top"}
PLATFORM = {AMIGO: "amigo", COB: "cob3-4"}
TOLERANCE = 0.25


@pytest.fixture(scope="module")
def sources(repo):
    fx = repo / "fixtures"
    return sources_from_paths([fx / "ontology", fx / "environment", fx / "recipes", fx / "annotations", fx / "robots"])


@pytest.fixture(scope="module")
def deliberation():
    return Deliberation()


def steps_of(plan):
    return [tuple(map(str, s)) for s in plan.steps]


def assert_times_match(plan, report):
    """Each executed step took what the planner expected, within TOLERANCE."""
    assert len(report.steps) == len(plan.steps)
    off = []
    for step, expected in zip(report.steps, plan.schedule.times):
        if step.step[0].startswith("!!"):
            continue
        want = expected.end - expected.start
        if abs(step.sim_time - want) > TOLERANCE * want:
            off.append(f"{' '.join(step.step)}: simulated {step.sim_time:.2f} s, expected {want:.2f} s")
        # and the step starts when the plan said, give or take the error summed so far
        assert step.started_at == pytest.approx(expected.start, rel=TOLERANCE, abs=1.0)
    assert not off, "\n".join(off)


@pytest.mark.parametrize("robot", [AMIGO, COB], ids=["amigo", "cob"])
def test_the_paper_plans_take_the_times_the_planner_expects(repo, sources, deliberation, robot):
    result = deliberation.instantiate(TASK, robot, WORLD_MAP, sources, params=PARAMS)
    plan = result.chosen_plan
    report = run_plan(
        repo / "fixtures" / "environment" / "paper-world.owl", PLATFORM[robot], steps_of(plan), record=False
    )
    assert report.success, report.failed_step
    assert_times_match(plan, report)
    assert report.sim_time == pytest.approx(plan.duration, rel=0.1)


@pytest.mark.parametrize("robot", [AMIGO, COB], ids=["amigo", "cob"])
def test_the_three_room_plan_presses_again_and_succeeds_in_the_simulator(repo, sources, deliberation, robot):
    result = deliberation.instantiate(FETCH, robot, ROOMS_MAP, sources, params=ROOMS_PARAMS)
    plan = result.chosen_plan
    report = run_plan(
        repo / "fixtures" / "environment" / "three-rooms.owl", PLATFORM[robot], steps_of(plan), record=False
    )
    assert report.success, report.failed_step
    assert_times_match(plan, report)
    pressed = [e["door"] for e in report.door_events if e["event"] == "pressed"]
    assert pressed == ["door1", "door2", "door2", "door1"]
    # the door really had closed in between: the second press was needed
    closed = [e for e in report.door_events if e["event"] == "closed" and e["door"] == "door2"]
    second_press = [e for e in report.door_events if e["event"] == "pressed" and e["door"] == "door2"][1]
    assert closed and closed[0]["time"] < second_press["time"]


def test_without_time_the_plan_fails_at_the_door_on_the_way_back(repo, sources, deliberation):
    """The issue's report, reproduced: the plan of the paper's planner (no time) is blocked by door2."""
    result = deliberation.instantiate(FETCH, AMIGO, ROOMS_MAP, sources, params=ROOMS_PARAMS, timed=False)
    report = run_plan(
        repo / "fixtures" / "environment" / "three-rooms.owl", "amigo", steps_of(result.chosen_plan), record=False
    )
    assert not report.success
    failed = report.failed_step
    assert failed is not None and failed.step[:2] == ("!move-to", "amigo-robot1")
    assert "door door2 (closed)" in failed.reason


def _world(repo, tmp_path, **windows: float) -> tuple[Source, str]:
    g = Graph().parse(repo / "fixtures" / "environment" / "three-rooms.owl")
    for door, seconds in windows.items():
        g.set((URIRef(ROOMS + door), CORE.staysOpenFor, Literal(seconds, datatype=XSD.double)))
    path = tmp_path / "three-rooms-variant.ttl"
    g.serialize(path, format="turtle")
    return Source(path.name, path.read_bytes(), "turtle"), str(path)


@pytest.mark.parametrize("window", [5.0, 45.0, 600.0])
def test_with_time_a_plan_succeeds_or_no_plan_names_the_door_never_a_plan_that_fails_at_a_door(
    repo, sources, tmp_path, window
):
    world, path = _world(repo, tmp_path, door1=window, door2=window)
    kb = [s for s in sources if not s.name.endswith("three-rooms.owl")] + [world]
    result = Deliberation().instantiate(FETCH, AMIGO, ROOMS_MAP, kb, params=ROOMS_PARAMS)
    if result.chosen is None:
        assert window == 5.0  # too short to drive through after the press
        assert f"stays open {window:g} s after its button" in result.explanation_text
        assert result.explanation["late_doors"][0]["door"] in ("door1", "door2")
        return
    report = run_plan(path, "amigo", steps_of(result.chosen_plan), record=False)
    assert report.success, report.failed_step
    presses = sum(1 for s in result.chosen_plan.steps if s[0] == "!press-button")
    assert presses == (4 if window == 45.0 else 2)
