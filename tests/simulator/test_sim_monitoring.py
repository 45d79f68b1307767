"""Monitored execution with recovery and plans verified in simulation (issue 11, items 3 and 4): a step
fails in the simulator, the observed state goes to the deliberation layer, the rest of the task is planned
again and execution goes on; the run records the original plan, the failure with its reason, the new plan
and the outcome; a run that fails halfway keeps its steps, its recording and what it observed."""

from __future__ import annotations

import pytest

from planner.deliberation import Deliberation
from planner.deliberation.replanning import ReplanError, Replanner
from planner.deliberation.sources import sources_from_paths
from simulator import process_modules
from simulator.errors import PlanFormatError, UnknownSymbolError
from simulator.execution import Disturbance, RunOptions, run_plan
from simulator.monitoring import execute_monitored, verify_plans
from tests.paper import AMIGO, PARAMS, TASK
from tests.paper import WORLD as WORLD_MAP

# the drink is taken from the cabinet to the bed while Amigo drives to the cabinet (step 2: its first drive)
TAKEN_AWAY = Disturbance(2, "coke1", "bed1-top")


@pytest.fixture(scope="module")
def request_(repo):
    fixtures = repo / "fixtures"
    paths = [fixtures / d for d in ("ontology", "environment", "recipes", "annotations", "robots")]
    sources = sources_from_paths(paths)
    result = Deliberation().instantiate(TASK, AMIGO, WORLD_MAP, sources, params=PARAMS)
    assert result.executable
    replanner = Replanner(TASK, AMIGO, WORLD_MAP, sources, params=PARAMS)
    return result, replanner


def _chosen(result):
    return [list(s) for s in result.chosen_plan.steps]


def test_an_object_moved_while_the_robot_drove_is_recovered_by_replanning(paper_world, request_):
    result, replanner = request_
    run = execute_monitored(
        paper_world,
        "amigo",
        _chosen(result),
        replanner=replanner,
        max_replans=3,
        options=RunOptions(record=True, record_rate=2.0, disturbances=(TAKEN_AWAY,)),
    )
    assert run.success, run.reason
    kinds = [e["kind"] for e in run.events]
    # every failure is followed by a replan and the new plan; a later failure (an arm that cannot reach
    # the button from where it stands) is recovered the same way, avoiding the action that failed
    assert kinds == ["plan"] + ["failure", "replan", "plan"] * run.replans + ["outcome"]
    assert 1 <= run.replans <= 3
    original, failure, replan, new_plan = run.events[:4]
    outcome = run.events[-1]
    failed_actions = [e["action"] for e in run.events if e["kind"] == "failure"]
    assert len(failed_actions) == len({tuple(a) for a in failed_actions})  # never the same failure twice
    assert original["origin"] == "original" and original["steps"] == _chosen(result)
    assert failure["action"] == ["!move-arm-to", "amigo-arm-left", "coke1-pose"]
    assert "coke1 is not where the plan expects it" in failure["reason"] and "on bed1" in failure["reason"]
    observed = failure["observed"]
    assert observed["region"] == "cabinet1-reachable-space" and observed["objects"]["coke1"]["on"] == "bed1"
    assert observed["doors"]["door1"]["state"] == "closed" and observed["time"] > 5
    assert replan["found"] and "(on-physical coke1 bed1)" in replan["added"]
    assert new_plan["origin"] == "replan" and any(s[0] == "!grasp" and s[2] == "coke1" for s in new_plan["steps"])
    assert outcome["outcome"] == "succeeded" and outcome["sim_time"] == pytest.approx(run.report.sim_time, abs=1e-3)
    # the report is of the whole run: the steps of both plans, the failed one marked as recovered
    report = run.report
    assert report.success and report.failed_step is None
    failed = [k for k, s in enumerate(report.steps) if s.outcome == "failed"]
    assert failed == list(report.recovered) == [e["step"] - 1 for e in run.events if e["kind"] == "failure"]
    last_plan = [e for e in run.events if e["kind"] == "plan"][-1]
    last_failure = [e for e in run.events if e["kind"] == "failure"][-1]
    assert len(report.steps) == last_failure["step"] + len(last_plan["steps"])
    assert report.checks["drink_at_drop_off"]["ok"] and report.checks["arms_free"]["ok"]
    assert report.recording is not None and report.recording.duration == pytest.approx(report.sim_time, abs=1.0)


def test_with_replanning_off_the_run_stops_at_the_failure_and_keeps_everything(paper_world, request_):
    result, replanner = request_
    run = execute_monitored(
        paper_world,
        "amigo",
        _chosen(result),
        replanner=replanner,
        max_replans=0,
        options=RunOptions(record=True, record_rate=2.0, disturbances=(TAKEN_AWAY,)),
    )
    assert not run.success and run.replans == 0
    assert "replanning is off" in run.reason and "coke1 is not where the plan expects it" in run.reason
    assert [e["kind"] for e in run.events] == ["plan", "failure", "outcome"]
    report = run.report
    assert not report.success and report.failed_step is not None
    assert [s.outcome for s in report.steps][-1] == "failed" and len(report.steps) == run.events[1]["step"]
    assert report.total_steps == len(_chosen(result))
    assert report.observed is not None and report.observed.region == "cabinet1-reachable-space"
    assert report.recording is not None and report.recording.frames  # the recording up to the failure
    data = report.to_dict()
    assert data["observed"]["objects"]["coke1"]["on"] == "bed1" and data["success"] is False


def test_a_negative_replan_limit_is_refused_before_anything_moves(paper_world, request_):
    result, replanner = request_
    with pytest.raises(ReplanError, match="0 \\(no replanning\\) or more, not -1"):
        execute_monitored(paper_world, "amigo", _chosen(result), replanner=replanner, max_replans=-1)


def test_plan_and_verify_tries_the_next_plan_when_the_chosen_one_fails(paper_world, request_):
    result, replanner = request_
    plans = [p.steps for p in result.plans]
    assert len(plans) == 2
    # the disturbance only in the first attempt, no replanning: the chosen plan fails, the next succeeds
    verification = verify_plans(
        paper_world,
        "amigo",
        plans,
        chosen=result.chosen,
        replanner=replanner,
        max_replans=0,
        options_for=lambda i: RunOptions(record=False, disturbances=(TAKEN_AWAY,) if i == result.chosen else ()),
    )
    assert [a.plan_index for a in verification.attempts] == [result.chosen, 1 - result.chosen]
    first, second = verification.attempts
    assert not first.run.success and "coke1 is not where the plan expects it" in first.run.reason
    data = verification.to_dict()
    assert data["attempts"][0]["outcome"] == "failed"
    # the verdict is the next plan's own outcome in the simulator (the paper: both of Amigo's plans succeed)
    assert verification.verified == second.run.success, verification.reason
    if second.run.success:
        assert verification.plan_index == 1 - result.chosen and data["mark"] == "verified in simulation"
        assert verification.sim_time == pytest.approx(second.run.report.sim_time)
        assert 40 < data["sim_time"] < 120
    else:
        assert verification.plan_index is None and f"plan {second.plan_index + 1}: " in verification.reason


def test_plan_and_verify_replans_and_says_why_when_nothing_can_be_verified(paper_world, request_):
    result, replanner = request_
    plans = [p.steps for p in result.plans]
    # with a replan allowed, the chosen plan is recovered: verified at once
    recovered = verify_plans(
        paper_world,
        "amigo",
        plans,
        chosen=result.chosen,
        replanner=replanner,
        max_replans=3,
        options_for=lambda _i: RunOptions(record=False, disturbances=(TAKEN_AWAY,)),
    )
    assert recovered.verified and recovered.plan_index == result.chosen
    assert recovered.attempts[0].run.replans >= 1
    # every plan disturbed and no replanning: none verified, and each attempt says why
    none = verify_plans(
        paper_world,
        "amigo",
        plans,
        chosen=result.chosen,
        replanner=replanner,
        max_replans=0,
        options_for=lambda _i: RunOptions(record=False, disturbances=(TAKEN_AWAY,)),
    )
    assert not none.verified and none.plan_index is None and none.sim_time is None
    assert none.reason.startswith("no plan could be verified in simulation: plan ")
    assert none.reason.count("coke1 is not where the plan expects it") == 2
    assert none.to_dict()["mark"] == "not verified"
    empty = verify_plans(paper_world, "amigo", [], chosen=None)
    assert not empty.verified and empty.reason == "there is no plan to verify"


def test_a_fault_inside_a_process_module_keeps_the_run_so_far(paper_world, request_, monkeypatch):
    result, _ = request_

    def broken(ctx, arm):
        raise RuntimeError("joint table corrupted")

    monkeypatch.setitem(process_modules.CONTRACT, "!park-arm", ("arm motion", broken))
    report = run_plan(paper_world, "amigo", _chosen(result), record=True, record_rate=2.0)
    assert not report.success
    last = report.steps[-1]
    assert last.step[0] == "!park-arm" and last.outcome == "failed"
    assert "the simulator failed in this step: RuntimeError: joint table corrupted" in last.reason
    assert report.error == last.reason
    assert [s.outcome for s in report.steps[:-1]] == ["done"] * (len(report.steps) - 1)
    assert report.recording is not None and report.recording.frames
    assert report.observed is not None and report.to_dict()["error"] == last.reason


def test_bad_disturbances_are_refused_with_the_known_places(paper_world, request_):
    result, _ = request_
    with pytest.raises(UnknownSymbolError, match="known: bed1-top"):
        run_plan(paper_world, "amigo", _chosen(result), disturbances=[Disturbance(2, "coke1", "moon")])
    with pytest.raises(UnknownSymbolError, match="not a manipulable object"):
        run_plan(paper_world, "amigo", _chosen(result), disturbances=[Disturbance(2, "bed1", "bed1-top")])
    with pytest.raises(PlanFormatError, match="counted from 1"):
        run_plan(paper_world, "amigo", _chosen(result), disturbances=[Disturbance(0, "coke1", "bed1-top")])
    assert Disturbance.parse("2:coke1=bed1-top") == TAKEN_AWAY
    with pytest.raises(PlanFormatError, match="STEP:OBJECT=PLACE"):
        Disturbance.parse("coke1 to the bed")


def test_the_issues_door_that_closed_on_the_way_back_is_recovered_by_backing_off_and_replanning(repo):
    """The three-room case of issue 11: the plan made without time is blocked by door2 on the way back;
    the base backs off to the region it left, the deliberation layer replans with time from the observed
    clock and door windows (door2's window is over: press again), and the cup reaches the table."""
    kb_ = "http://roboearth-deliberation.org/kb/"
    rooms, fetch = kb_ + "three-rooms.owl#", kb_ + "fetch-cup.owl#FetchACupAndComeBack"
    params = {"knowrob:toLocation": rooms + "table2-top"}
    fixtures = repo / "fixtures"
    sources = sources_from_paths(
        [fixtures / d for d in ("ontology", "environment", "recipes", "annotations", "robots")]
    )
    untimed = Deliberation().instantiate(fetch, AMIGO, rooms + "three-rooms-map", sources, params=params, timed=False)
    replanner = Replanner(fetch, AMIGO, rooms + "three-rooms-map", sources, params=params)  # with time
    assert replanner.planning.timing is not None
    run = execute_monitored(
        fixtures / "environment" / "three-rooms.owl",
        "amigo",
        [tuple(map(str, s)) for s in untimed.chosen_plan.steps],
        replanner=replanner,
        max_replans=1,
        options=RunOptions(record=False),
    )
    assert run.success, run.reason
    kinds = [e["kind"] for e in run.events]
    assert kinds == ["plan", "failure", "recovery", "replan", "plan", "outcome"]
    failure, recovery, replan, new_plan = run.events[1:5]
    assert "blocked by door door2 (closed)" in failure["reason"] and failure["observed"]["region"] is None
    assert recovery["region"] == failure["action"][2]  # back where the drive began
    assert f"(robot-at amigo-robot1 {recovery['region']})" in replan["added"]
    clock = next(f for f in replan["added"] if f.startswith("(clock "))
    assert float(clock[7:-1]) == pytest.approx(recovery["observed"]["time"], abs=1e-3)
    # the new plan goes on with the cup in hand (no second pick-up) and presses door2's button again
    assert replan["tasks"][0].startswith("(carry-while-moving")
    assert any(s[0] == "!press-button" and s[2] == "button2" for s in new_plan["steps"])
    pressed = [e["door"] for e in run.report.door_events if e["event"] == "pressed"]
    assert pressed.count("door2") == 2
