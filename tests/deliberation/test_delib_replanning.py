"""Replanning from an observed state (issue 11, item 3): the observed state replaces the facts that
execution changes, the rest of the recipe is planned again from there (from the task that failed, or
earlier when its preconditions were lost), bad limits and states get clear errors; and the CPL wraps
each door passage in CRAM failure handling that presses the button again, read and run by SBCL."""

from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

import pytest
from cpl_checks import STANDINS, _sbcl, defined_before_use, sbcl_read_forms, sbcl_run_plan

from planner.deliberation import Deliberation
from planner.deliberation.cpl import door_recoveries, write_cpl
from planner.deliberation.errors import DeliberationError
from planner.deliberation.observed import ObservedDoor, ObservedObject, ObservedState, ObservedStateError
from planner.deliberation.replanning import ReplanError, Replanner, check_replan_limit, observed_facts
from planner.shop.plan import Step
from tests.paper import AMIGO, COB, PARAMS, TASK
from tests.paper import WORLD as WORLD_MAP

COKE_ON_BED = ObservedObject((11.0, 2.38, 0.66, 0.0, 0.0, 0.0, 1.0), "bed1")


@pytest.fixture(scope="module")
def amigo(paper_sources) -> Replanner:
    return Replanner(TASK, AMIGO, WORLD_MAP, paper_sources, params=PARAMS)


def _observed(**changes) -> ObservedState:
    base = dict(
        robot="amigo-robot1",
        region="cabinet1-reachable-space",
        time=7.4,
        grippers={"amigo-arm-left": "object-state-open", "amigo-arm-right": "object-state-closed"},
        parked=("amigo-arm-left", "amigo-arm-right"),
        objects={"coke1": COKE_ON_BED},
        doors={"door1": ObservedDoor("closed", 45.0)},
    )
    base.update(changes)
    return ObservedState(**base)


def test_the_observed_state_replaces_what_execution_changes_and_keeps_the_map(amigo):
    facts = set(observed_facts(amigo.state, _observed()))
    assert ("robot-at", "amigo-robot1", "cabinet1-reachable-space") in facts
    assert ("robot-at", "amigo-robot1", "start-region") not in facts
    assert ("on-physical", "coke1", "bed1") in facts and ("on-physical", "coke1", "cabinet1") not in facts
    assert ("gripper-state", "amigo-arm-left", "object-state-open") in facts
    assert ("gripper-state", "amigo-arm-left", "object-state-closed") not in facts
    assert ("door-state", "door1", "object-state-closed") in facts
    # the map's topology and reachability stay as they were
    assert {f for f in amigo.state.facts if f[0] in ("adjacent-to", "in-reach-of", "passage-from")} <= facts
    # a door pressed at 30 s that stays open 45 s is open at 50 s, closed (for planning) at 80 s
    door = ObservedDoor("open", 45.0, 30.0, 75.0)
    open_at_50 = set(observed_facts(amigo.state, _observed(time=50.0, doors={"door1": door})))
    closed_at_80 = set(observed_facts(amigo.state, _observed(time=80.0, doors={"door1": door})))
    assert ("door-state", "door1", "object-state-open") in open_at_50
    assert ("door-state", "door1", "object-state-closed") in closed_at_80


def test_an_object_moved_while_the_robot_drove_is_fetched_from_where_it_was_seen(amigo):
    original = amigo.original_plans()[0]
    failed = original.steps.index(("!move-arm-to", "amigo-arm-left", "coke1-pose"))
    assert original.owners[failed] == 0  # the step belongs to pick-up-object, the first task
    answer = amigo.replan(original, failed, _observed())
    assert answer.chosen is not None, answer.explanation
    steps = answer.chosen.steps
    assert answer.tasks[0] == "(pick-up-object amigo-robot1 coke1)" and len(answer.tasks) == 3
    # it drives to the bed, through the door (pressing its button), and only then grasps
    moves = [s for s in steps if s[0] == "!move-to"]
    assert moves[0][2] == "cabinet1-reachable-space" and moves[-1][3] == "bed1-reachable-space"
    grasp = next(s for s in steps if s[0] == "!grasp" and s[2] == "coke1")
    assert steps.index(grasp) > steps.index(moves[-1])
    assert any(s[0] == "!press-button" for s in steps)
    # the step that failed is not done again the same way: the other arm fetches the drink
    assert ("!move-arm-to", "amigo-arm-left", "coke1-pose") not in steps and grasp[1] == "amigo-arm-right"
    # the left gripper was observed open (it stays so); the right one is opened before it grasps
    assert ("!change-gripper-state", "amigo-arm-right", "object-state-open") in steps
    removed, added = answer.facts_changed[0]
    assert "(on-physical coke1 cabinet1)" in removed and "(on-physical coke1 bed1)" in added
    assert answer.to_dict()["found"] is True


def test_when_the_failed_tasks_preconditions_are_lost_the_earlier_tasks_are_planned_again(amigo):
    original = amigo.original_plans()[0]
    # the drink fell out of the hand on the way: "carry" (task 2) needs it in hand, so pick-up comes back
    failed = next(k for k, owner in enumerate(original.owners) if owner == 1 and original.steps[k][0] == "!move-to")
    coke_on_cabinet = ObservedObject((1.0, 1.0, 0.96, 0, 0, 0, 1), "cabinet1")
    answer = amigo.replan(original, failed, _observed(region="start-region", objects={"coke1": coke_on_cabinet}))
    assert answer.chosen is not None, answer.explanation
    assert answer.tasks[0] == "(pick-up-object amigo-robot1 coke1)"
    assert answer.chosen.offset == 0 and ("!grasp", "amigo-arm-left", "coke1") in answer.chosen.steps
    # while the drink still in hand only continues the carry
    held = _observed(region="start-region", holding={"amigo-arm-left": "coke1"}, objects={})
    again = amigo.replan(original, failed, held)
    assert again.chosen is not None and again.chosen.offset == 1
    assert again.tasks[0] == "(carry-while-moving amigo-robot1 coke1 bed1-top)"
    assert not any(s[0] == "!grasp" for s in again.chosen.steps)


def test_no_plan_from_the_observed_state_is_an_answer_with_the_reason(amigo):
    original = amigo.original_plans()[0]
    gone = ObservedObject((0.0, 0.0, 0.05, 0, 0, 0, 1), None)  # on the floor: reachable from nowhere
    answer = amigo.replan(original, 4, _observed(objects={"coke1": gone}))
    assert answer.chosen is None and answer.plans == ()
    assert "no plan from the observed state" in answer.explanation
    assert "pick-up-object" in answer.explanation


@pytest.mark.parametrize("limit, expected", [(0, 0), (3, 3), ("2", 2), (1.0, 1)])
def test_replan_limits(limit, expected):
    assert check_replan_limit(limit) == expected


@pytest.mark.parametrize("limit", [-1, "-3", 1.5, "many", None, True])
def test_a_bad_replan_limit_is_a_clear_error(limit):
    with pytest.raises(ReplanError, match="replan limit"):
        check_replan_limit(limit)


def test_an_observed_state_of_another_world_or_robot_is_refused(amigo):
    original = amigo.original_plans()[0]
    with pytest.raises(ReplanError, match="cob3-4-robot1"):
        amigo.replan(original, 0, _observed(robot="cob3-4-robot1"))
    with pytest.raises(ReplanError, match="kitchen"):
        amigo.replan(original, 0, _observed(region="kitchen"))
    with pytest.raises(ReplanError, match="mug9"):
        amigo.replan(original, 0, _observed(objects={"mug9": COKE_ON_BED}))
    with pytest.raises(ReplanError, match="not a step"):
        amigo.replan(original, len(original.steps), _observed())


def test_observed_states_round_trip_and_bad_ones_name_the_field():
    state = _observed(doors={"door1": ObservedDoor("open", 45.0, 30.0, 75.0)}, holding={"amigo-arm-left": "coke1"})
    assert ObservedState.from_dict(state.to_dict()).to_dict() == state.to_dict()
    bad = state.to_dict()
    bad["objects"]["coke1"]["pose"] = [1, 2, 3]
    with pytest.raises(ObservedStateError, match="objects.coke1.pose has 3 numbers"):
        ObservedState.from_dict(bad)
    bad = state.to_dict() | {"time": "nan"}
    with pytest.raises(ObservedStateError, match="time"):
        ObservedState.from_dict(bad)
    with pytest.raises(ObservedStateError):
        ObservedState.from_dict({"region": "x"})  # no robot


def test_a_robot_that_cannot_do_the_task_gets_a_clear_error(paper_sources):
    pioneer = "http://roboearth-deliberation.org/kb/pioneer.owl#pioneer-robot1"
    with pytest.raises(ReplanError, match="cannot execute"):
        Replanner(TASK, pioneer, WORLD_MAP, paper_sources, params=PARAMS)


# --- CRAM failure handling around door passages ---------------------------------------------------


@pytest.fixture(scope="module")
def paper_plans(paper_sources):
    deliberation = Deliberation()
    return {
        robot: deliberation.instantiate(TASK, robot, WORLD_MAP, paper_sources, params=PARAMS) for robot in (AMIGO, COB)
    }


@pytest.mark.parametrize("robot", [AMIGO, COB])
def test_the_door_passage_is_wrapped_in_cram_failure_handling(paper_plans, robot):
    cpl = paper_plans[robot].cpl
    assert cpl.count("(with-failure-handling") == 1 and cpl.count("(with-retry-counters ((door1-retries 2))") == 1
    block = cpl.split("(with-retry-counters", 1)[1]
    assert "((plan-failure (f)" in block and "(do-retry door1-retries" in block and "(retry))))" in block
    assert "(achieve-operator `(!press-button ," in block.split("(retry)")[0]
    passage = block.split("(retry))))", 1)[1].split("\n")[1]
    assert "(!move-to ," in passage and ",button1-reachable-space ,door1-east-space))" in passage
    assert defined_before_use(cpl) == []
    assert sbcl_read_forms(cpl).returncode == 0
    run = sbcl_run_plan(cpl)
    assert run.returncode == 0, run.stdout + run.stderr
    # without failures the plan runs as before: the press only once, the passage once
    steps = [line for line in run.stdout.splitlines() if line.startswith("STEP ")]
    assert sum("!PRESS-BUTTON" in s for s in steps) == 1
    assert len(steps) == paper_plans[robot].chosen_plan.actions


def _run_with_failing_passage(cpl: str, failures: int) -> subprocess.CompletedProcess:
    """Run the plan with CRAM stand-ins whose passage through the door fails ``failures`` times."""
    failing = f"""
(defvar *failures-left* {failures})
(defun achieve-operator (form)
  (push form *steps*)
  (when (and (eq (first form) '!move-to) (search "DOOR1-EAST-SPACE" (format nil "~S" (fourth form)))
             (search "BUTTON1-REACHABLE-SPACE" (format nil "~S" (third form))) (> *failures-left* 0))
    (decf *failures-left*)
    (error 'plan-failure)))
"""
    with tempfile.TemporaryDirectory() as d:
        standins, plan = Path(d) / "standins.lisp", Path(d) / "plan.lisp"
        standins.write_text(STANDINS + failing)
        plan.write_text(cpl)
        return _sbcl(
            f'(load "{standins}")',
            f'(load "{plan}")',
            '(handler-case (generated-plan) (plan-failure () (format t "PLAN-FAILED~%")))',
            '(let ((*print-pretty* nil)) (dolist (s (reverse *steps*)) (format t "STEP ~S~%" (first s))))',
            "(sb-ext:exit :code 0)",
        )


def test_a_failed_door_passage_presses_the_button_again_and_retries_under_a_counter(paper_plans):
    cpl = paper_plans[AMIGO].cpl
    once = _run_with_failing_passage(cpl, 1)
    assert once.returncode == 0, once.stdout + once.stderr
    ops = [line.split(" ", 1)[1] for line in once.stdout.splitlines() if line.startswith("STEP ")]
    assert "PLAN-FAILED" not in once.stdout
    # press, park, pass (fails), press again, park, pass again, then on to the bed
    press = ops.index("!PRESS-BUTTON")
    assert ops[press : press + 6] == [
        "!PRESS-BUTTON",
        "!PARK-ARM",
        "!MOVE-TO",
        "!PRESS-BUTTON",
        "!PARK-ARM",
        "!MOVE-TO",
    ]
    assert ops[-1] == "!PARK-ARM" and "!RELEASE" in ops
    # more failures than retries: the failure reaches the caller after two retries
    many = _run_with_failing_passage(cpl, 5)
    assert many.returncode == 0, many.stdout + many.stderr
    assert "PLAN-FAILED" in many.stdout
    ops = [line.split(" ", 1)[1] for line in many.stdout.splitlines() if line.startswith("STEP ")]
    assert ops.count("!PRESS-BUTTON") == 3 and "!RELEASE" not in ops


def test_door_retries_zero_writes_no_failure_handling_and_negative_is_an_error(paper_kb, paper_plans):
    result = paper_plans[AMIGO]
    steps = [Step(s[0], tuple(s[1:])) for s in result.chosen_plan.steps]
    from rdflib import URIRef

    from planner.deliberation.world_state import build_initial_state

    state = build_initial_state(paper_kb, URIRef(AMIGO), URIRef(WORLD_MAP))
    plain = write_cpl(steps, state.facts, state.symbols, door_retries=0)
    assert "with-failure-handling" not in plain and sbcl_run_plan(plain).returncode == 0
    three = write_cpl(steps, state.facts, state.symbols, door_retries=3)
    assert "(with-retry-counters ((door1-retries 3))" in three
    with pytest.raises(DeliberationError, match="door_retries"):
        write_cpl(steps, state.facts, state.symbols, door_retries=-1)
    # the arm that presses again is the one that pressed (the other one carries the drink)
    (recovery,) = door_recoveries([s for s in steps if not s.name.startswith("!!")], state.facts)
    pressed = next(s.args[0] for s in steps if s.name == "!press-button")
    carrying = next(s.args[0] for s in steps if s.name == "!grasp")
    assert recovery.arm == pressed != carrying and recovery.button == "button1" and recovery.door == "door1"


def test_a_replan_prefers_plans_that_do_not_repeat_an_action_that_failed(amigo):
    original = amigo.original_plans()[0]
    failed = original.steps.index(("!move-arm-to", "amigo-arm-left", "coke1-pose"))
    first = amigo.replan(original, failed, _observed())
    assert first.chosen is not None
    press = next(s for s in first.chosen.steps if s[0] == "!press-button")
    # that press failed in the run (the arm could not reach the button): the next plan uses the other arm
    k = first.chosen.steps.index(press)
    at_button = _observed(region=next(s for s in first.chosen.steps[:k] if s[0] == "!move-to")[3])
    again = amigo.replan(first.chosen, k, at_button, avoid=[original.steps[failed]])
    assert again.chosen is not None and press not in again.chosen.steps
    other = next(s for s in again.chosen.steps if s[0] == "!press-button")
    assert other[1] != press[1] and other[2] == press[2]
    # ranked, not removed: the plans with the failed press are still there, after the others
    assert any(press in p.steps for p in again.plans[1:])
    assert all(press not in p.steps for p in again.plans[: again.plans.index(again.chosen) + 1])
