"""The paper's experiment in PyBullet: both robots' plans succeed; the plans that must fail, fail at the
right step for the right reason; plans the executor cannot run are refused before anything moves."""

from __future__ import annotations

import pytest

from simulator.errors import PlanFormatError, UnknownOperatorError, UnknownSymbolError
from simulator.execution import run_plan


def test_amigo_paper_plan_carries_with_one_arm_and_presses_with_the_other(plan_runs):
    report = plan_runs.run("amigo", "amigo-paper-plan.json")
    assert report.success, [s.to_dict() for s in report.steps if s.outcome != "done"]
    assert [s.outcome for s in report.steps] == ["done"] * 13
    assert report.checks["drink_at_drop_off"]["ok"] and report.checks["arms_free"]["ok"]
    events = [(e["event"]) for e in report.door_events]
    assert events[:2] == ["pressed", "open"]
    press = next(s for s in report.steps if s.step[0] == "!press-button")
    assert press.step[1] == "amigo-arm-left"
    pressed_at = report.door_events[0]["time"]
    assert press.started_at <= pressed_at <= press.started_at + press.sim_time
    # Realistic durations: driving a few metres takes seconds of simulated time, not none.
    drive = report.steps[0]
    assert 4.0 < drive.sim_time < 15.0
    assert report.sim_time == pytest.approx(sum(s.sim_time for s in report.steps), abs=0.5)


def test_care_o_bot_paper_plan_uses_the_tray_while_its_only_arm_presses(plan_runs):
    report = plan_runs.run("cob3-4", "cob-paper-plan.shop")
    assert report.success, [s.to_dict() for s in report.steps if s.outcome != "done"]
    ops = [s.step[0] for s in report.steps]
    assert ops.index("!put-on-tray") < ops.index("!press-button") < ops.index("!take-from-tray")
    assert report.checks["drink_at_drop_off"]["detail"].startswith("coke1 is at (11.0")


def test_care_o_bot_cannot_press_the_button_while_its_only_arm_holds_the_drink(plan_runs):
    report = plan_runs.run("cob3-4", "cob-press-while-holding.json")
    failed = report.failed_step
    assert not report.success
    assert failed.step == ("!press-button", "cobarm", "button1")
    assert "holds coke1" in failed.reason and "free end effector" in failed.reason
    assert report.steps[-1] is failed  # it stops at the first failure
    assert not report.checks["arms_free"]["ok"]
    assert report.door_events == []


def test_driving_into_the_closed_door_is_blocked_by_the_door(plan_runs):
    report = plan_runs.run("amigo", "amigo-into-closed-door.json")
    failed = report.failed_step
    assert failed.step == ("!move-to", "amigo-robot1", "button1-reachable-space", "door1-east-space")
    assert "blocked by door door1 (closed)" in failed.reason
    assert len(report.steps) == 7


def test_waiting_too_long_after_the_button_finds_the_door_closed_again(plan_runs):
    report = plan_runs.run("cob3-4", "cob-waits-too-long.json")
    failed = report.failed_step
    assert failed.step[0] == "!move-to" and failed.step[3] == "door1-east-space"
    assert "blocked by door door1" in failed.reason
    pressed = next(e["time"] for e in report.door_events if e["event"] == "pressed")
    closed = next(e["time"] for e in report.door_events if e["event"] == "closed")
    # It opened, stayed open 45 s after the touch, and closed before the robot got there.
    assert closed - pressed == pytest.approx(45.0 + 3.0, abs=0.5)
    assert failed.started_at > closed


def test_report_dict_has_the_cli_json_shape(plan_runs):
    d = plan_runs.run("cob3-4", "cob-press-while-holding.json").to_dict()
    assert set(d) >= {"success", "steps", "sim_time", "wall_time", "checks"}
    step = d["steps"][-1]
    assert set(step) >= {"step", "outcome", "reason", "sim_time"}
    assert step["step"] == ["!press-button", "cobarm", "button1"] and step["outcome"] == "failed"
    assert d["success"] is False


def test_frames_progress_and_detections_are_delivered_while_running(plan_runs):
    key = ("amigo", "amigo-paper-plan.json")
    report = plan_runs.run(*key)
    frames, progress, detections = plan_runs.frames[key], plan_runs.progress[key], plan_runs.detections[key]
    # 5 frames per simulated second, each with every body and robot link.
    assert len(frames) == pytest.approx(report.sim_time * 5, abs=3)
    assert {"coke1", "door1", "amigo/hand_left"} <= set(frames[0]["poses"])
    assert len(frames[0]["poses"]["coke1"]) == 7
    assert [k for k, n, _ in progress] == list(range(1, 14)) and all(n == 13 for _, n, _ in progress)
    # The camera saw the drink on the cabinet and, later, the bed in the other area.
    seen = {d.object: d for d in detections}
    assert {"coke1", "bed1"} <= set(seen)
    assert seen["coke1"].type == "Drink"
    first_bed = min(d.time for d in detections if d.object == "bed1")
    move_east = next(s for s in report.steps if s.step[-1] == "door1-east-space")
    assert first_bed > move_east.started_at  # behind the closed door it could not be seen


def test_unknown_operator_is_refused_with_its_name(paper_world):
    with pytest.raises(UnknownOperatorError, match="!teleport"):
        run_plan(paper_world, "amigo", [("!teleport", "amigo-robot1", "bed1-reachable-space")], record=False)


def test_tray_operators_are_refused_for_a_robot_without_a_tray(paper_world):
    with pytest.raises(UnknownOperatorError, match="amigo has no tray process module"):
        run_plan(paper_world, "amigo", [("!move-tray", "cobtray", "tray-up")], record=False)


def test_wrong_number_of_arguments_is_refused(paper_world):
    with pytest.raises(UnknownOperatorError, match="takes 3 arguments"):
        run_plan(paper_world, "amigo", [("!move-to", "amigo-robot1", "cabinet1-reachable-space")], record=False)


def test_internal_operators_are_skipped(paper_world):
    report = run_plan(paper_world, "amigo", [("!!assert-holding", "x"), ("!park-arm", "amigo-arm-left")], record=False)
    assert report.steps[0].outcome == "done" and "internal" in report.steps[0].reason
    assert report.success is False and report.steps[1].outcome == "done"  # nothing released: no drop-off


def test_unknown_symbols_are_refused_with_what_is_known(paper_world):
    with pytest.raises(UnknownSymbolError, match=r"step 2 .*'nowhere' is not a pose .*known: bed1-top, coke1-pose"):
        run_plan(
            paper_world,
            "amigo",
            [("!park-arm", "amigo-arm-left"), ("!move-arm-to", "amigo-arm-left", "nowhere")],
            record=False,
        )
    with pytest.raises(UnknownSymbolError, match="'cobarm' is not an arm of amigo"):
        run_plan(paper_world, "amigo", [("!park-arm", "cobarm")], record=False)


def test_a_move_from_where_the_robot_is_not_fails(paper_world):
    report = run_plan(
        paper_world, "amigo", [("!move-to", "amigo-robot1", "cabinet1-reachable-space", "start-region")], record=False
    )
    assert report.failed_step.reason == "amigo-robot1 is not at cabinet1-reachable-space (it is at start-region)"


def test_a_move_between_regions_that_are_not_adjacent_fails(paper_world):
    report = run_plan(
        paper_world, "cob3-4", [("!move-to", "cob3-4-robot1", "start-region", "bed1-reachable-space")], record=False
    )
    assert "not adjacent" in report.failed_step.reason


def test_grasp_without_reaching_the_object_first_fails(paper_world):
    report = run_plan(paper_world, "amigo", [("!grasp", "amigo-arm-right", "coke1")], record=False)
    assert "not at coke1" in report.failed_step.reason


def test_planner_json_with_no_plans_is_a_plan_format_error(paper_world):
    with pytest.raises(PlanFormatError, match="no plan"):
        run_plan(paper_world, "amigo", {"plans": [], "chosen": None}, record=False)


def test_an_srdl_fixture_selects_the_platform(paper_world, repo):
    report = run_plan(
        paper_world, repo / "fixtures" / "robots" / "cob3-4.owl", [("!move-tray", "cobtray", "tray-up")], record=False
    )
    assert report.robot == "cob3-4-robot1" and report.steps[0].outcome == "done"


def test_a_run_can_be_time_limited(paper_world):
    report = run_plan(
        paper_world,
        "amigo",
        [("!move-to", "amigo-robot1", "start-region", "cabinet1-reachable-space")],
        record=False,
        time_limit=0.0,
    )
    assert report.failed_step.reason == "the run exceeded its wall-clock time limit"


def test_an_obstacle_in_the_way_is_driven_around(paper_world, tmp_path):
    """A table between the start region and the cabinet: the base plans a path round it (it used to be
    blocked by it; a passage nothing gets through: test_sim_navigation)."""
    import rdflib
    from rdflib import RDF, Literal, Namespace
    from rdflib.namespace import XSD

    kr = Namespace("http://ias.cs.tum.edu/kb/knowrob.owl#")
    w = Namespace("http://roboearth-deliberation.org/kb/paper-world.owl#")
    g = rdflib.Graph().parse(paper_world, format="xml")
    # A table left between the start region and the cabinet.
    g.add((w["table9"], RDF.type, kr["Table-PieceOfFurniture"]))
    for prop, value in (("widthOfObject", 0.8), ("depthOfObject", 0.8), ("heightOfObject", 0.75)):
        g.add((w["table9"], kr[prop], Literal(value, datatype=XSD.float)))
    g.add((w["perception-table9"], RDF.type, kr.SemanticMapPerception))
    g.add((w["perception-table9"], kr.objectActedOn, w["table9"]))
    g.add((w["perception-table9"], kr.eventOccursAt, w["matrix-table9"]))
    for i in range(4):
        for j in range(4):
            value = {(0, 3): 2.0, (1, 3): 2.4, (2, 3): 0.375}.get((i, j), 1.0 if i == j else 0.0)
            g.add((w["matrix-table9"], kr[f"m{i}{j}"], Literal(value, datatype=XSD.float)))
    cluttered = tmp_path / "cluttered.owl"
    g.serialize(cluttered, format="xml")
    report = run_plan(
        cluttered, "cob3-4", [("!move-to", "cob3-4-robot1", "start-region", "cabinet1-reachable-space")], record=False
    )
    assert report.steps[0].outcome == "done", report.steps[0].reason


def test_plan_symbols_can_be_mapped_to_the_iris_they_stand_for(paper_world):
    world = "http://roboearth-deliberation.org/kb/paper-world.owl#"
    report = run_plan(
        paper_world,
        "cob3-4",
        [("!move-to", "robot", "here", "cupboard-front")],
        record=False,
        symbols={
            "robot": "http://roboearth-deliberation.org/kb/cob3-4.owl#cob3-4-robot1",
            "here": world + "start-region",
            "cupboard-front": world + "cabinet1-reachable-space",
        },
    )
    assert report.steps[0].outcome == "done"
    assert report.steps[0].step == ("!move-to", "cob3-4-robot1", "start-region", "cabinet1-reachable-space")
