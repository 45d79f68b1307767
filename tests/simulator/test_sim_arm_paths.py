"""Arm paths searched in joint space (simulator/process_modules/arm_paths.py, OMPL's RRT-Connect) when
the straight way is blocked: Amigo's right arm at the paper world's cabinet, to configurations drawn at
random within its joint limits whose straight way runs into the cabinet or into the robot's own left
arm. Every path found is free leg by leg by the same check that found the straight way blocked, ends
at the target, is the same when searched again, and a target that is itself blocked gets no path."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from simulator.platforms import PLATFORMS
from simulator.process_modules import arm_paths
from simulator.process_modules.arm_motion import ArmClearance, path_obstacle
from simulator.process_modules.arm_paths import plan_arm_path
from simulator.process_modules.context import ExecutionContext
from simulator.robot import Robot
from simulator.semantic_map import read_semantic_map
from simulator.world import World
from tests.simulator.conftest import REPO


def _at_cabinet() -> ExecutionContext:
    world_map = read_semantic_map(REPO / "fixtures" / "environment" / "paper-world.owl")
    world = World(world_map)
    robot = Robot(world.bullet, PLATFORMS["amigo"])
    world.attach_robot(robot, world_map.regions["cabinet1-reachable-space"].pose)
    world.step(10)
    return ExecutionContext(world, robot, region="cabinet1-reachable-space")


@pytest.fixture(scope="module")
def at_cabinet():
    ctx = _at_cabinet()
    yield ctx
    ctx.world.close()


def _targets(ctx, arm, blocked_goal: bool):
    """Random configurations (fixed seed) whose straight way is blocked, the goal free or not."""
    robot, rng, out = ctx.robot, np.random.default_rng(3), []
    for _ in range(40):
        q = {j: float(rng.uniform(*robot.limits[robot.joint(j)])) for j in arm.joints}
        check = ArmClearance(ctx, arm, list(q))
        goal = check.blocked([q[n] for n in check.names])
        check.restore()
        if (goal is not None) == blocked_goal and path_obstacle(ctx, arm, q) is not None:
            out.append(q)
    return out


def test_blocked_ways_get_free_paths_that_repeat(at_cabinet):
    ctx = at_cabinet
    arm = ctx.arm("amigo-arm-right")
    start = ctx.robot.positions(arm.joints)
    targets = _targets(ctx, arm, blocked_goal=False)
    blockers = {path_obstacle(ctx, arm, q) for q in targets}
    assert len(targets) >= 5 and "cabinet1" in blockers and any(b.startswith("amigo's own") for b in blockers)
    for q in targets:
        path = plan_arm_path(ctx, arm, q)
        assert path is not None and path[-1] == pytest.approx(q)
        assert ctx.robot.positions(arm.joints) == start  # the arm is back where it was
        assert plan_arm_path(ctx, arm, q) == path  # seeded: the same path again
        check = ArmClearance(ctx, arm, list(q))
        try:
            legs = [list(check.saved)] + [[p[n] for n in check.names] for p in path]
            assert all(check.segment(a, z) is None for a, z in zip(legs, legs[1:]))
        finally:
            check.restore()


def test_a_blocked_target_or_no_checks_left_gets_no_path(at_cabinet, monkeypatch):
    ctx = at_cabinet
    arm = ctx.arm("amigo-arm-right")
    (blocked, *_) = _targets(ctx, arm, blocked_goal=True)
    assert plan_arm_path(ctx, arm, blocked) is None
    (free, *_) = _targets(ctx, arm, blocked_goal=False)
    monkeypatch.setattr(arm_paths, "CHECKS", 0)
    assert plan_arm_path(ctx, arm, free) is None


def test_searches_in_threads_find_the_paths_a_lone_search_finds(at_cabinet):
    """Simulations of in-process jobs run in threads of one process, and OMPL's random numbers come from
    one process-wide generator: concurrent searches still give each the path it gets alone."""
    from concurrent.futures import ThreadPoolExecutor

    arm = at_cabinet.arm("amigo-arm-right")
    targets = _targets(at_cabinet, arm, blocked_goal=False)[:4]
    alone = [plan_arm_path(at_cabinet, arm, q) for q in targets]
    others = [_at_cabinet() for _ in range(2)]
    try:

        def search(ctx):
            return [plan_arm_path(ctx, ctx.arm("amigo-arm-right"), q) for q in targets]

        interval = sys.getswitchinterval()
        sys.setswitchinterval(1e-6)  # threads take turns as often as they can
        try:
            with ThreadPoolExecutor(2) as pool:
                results = list(pool.map(search, others))
        finally:
            sys.setswitchinterval(interval)
    finally:
        for ctx in others:
            ctx.world.close()
    assert results == [alone, alone]
