"""Self-collision (issue 13 item 2): an arm's motion is checked against the robot's other arms, not only
against the world, and IK prefers a solution that keeps clear of them. Amigo's left arm pressing the
paper world's button from its button region has a first IK solution that crosses in front of the robot
into its parked right hand; the motion there is named as blocked by that hand, and the paper plan's
press goes by another solution."""

from __future__ import annotations

import pytest

from simulator.platforms import PLATFORMS
from simulator.process_modules.arm_motion import path_obstacle, self_clash
from simulator.process_modules.context import ExecutionContext
from simulator.robot import IkResult, Robot
from simulator.semantic_map import read_semantic_map
from simulator.world import World
from tests.simulator.conftest import REPO

# the left arm reaching across the robot's front (the configuration the press found first)
ACROSS = {
    "shoulder_yaw_joint_left": -0.42,
    "shoulder_pitch_joint_left": 0.51,
    "shoulder_roll_joint_left": 0.73,
    "elbow_pitch_joint_left": -1.49,
    "elbow_roll_joint_left": -0.82,
    "wrist_pitch_joint_left": 0.65,
    "wrist_yaw_joint_left": 0.91,
}


@pytest.fixture
def amigo():
    world_map = read_semantic_map(REPO / "fixtures" / "environment" / "paper-world.owl")
    world = World(world_map)
    robot = Robot(world.bullet, PLATFORMS["amigo"])
    world.attach_robot(robot, world_map.regions["start-region"].pose)
    world.step(10)
    ctx = ExecutionContext(world, robot, region="start-region")
    yield ctx
    world.close()


def test_an_arm_reaching_into_the_other_arm_is_blocked_by_it(amigo):
    left = amigo.arm("amigo-arm-left")
    blocked = path_obstacle(amigo, left, ACROSS)
    assert blocked is not None and blocked.startswith("amigo's own ") and blocked.endswith("_right"), blocked
    before = amigo.robot.positions(list(ACROSS))
    ik = IkResult(tuple(ACROSS[j] for j in left.joints), None, 0.0, 0.0, None)
    clash = self_clash(amigo, left, ik)  # at the IK solution itself
    assert clash is not None and clash.startswith("amigo's own ") and clash.endswith("_right"), clash
    assert amigo.robot.positions(list(ACROSS)) == before  # the check puts the arm back


def test_a_motion_clear_of_the_other_arm_is_not_blocked(amigo):
    left = amigo.arm("amigo-arm-left")
    outwards = dict(ACROSS, shoulder_yaw_joint_left=0.42, shoulder_roll_joint_left=-0.2, elbow_roll_joint_left=0.0)
    assert path_obstacle(amigo, left, outwards) is None
    ik = IkResult(tuple(outwards[j] for j in left.joints), None, 0.0, 0.0, None)
    assert self_clash(amigo, left, ik) is None


def test_the_paper_press_goes_by_a_solution_clear_of_the_right_hand(plan_runs):
    report = plan_runs.run("amigo", "amigo-paper-plan.json")
    press = next(s for s in report.steps if s.step[0] == "!press-button")
    assert press.outcome == "done" and "pressed button1" in press.reason
    assert report.success
