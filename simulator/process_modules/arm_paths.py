"""Collision-free arm paths in joint space when neither the straight way nor a clear posture will do:
OMPL's RRT-Connect (the Open Motion Planning Library's bidirectional rapidly-exploring random trees)
over the arm's joints (and its lift) within their limits, every configuration judged by
:class:`arm_motion.ArmClearance` (the world near the arm's links, what the hand holds, the robot's own
other arm and tray), every edge checked ``PATH_RESOLUTION`` apart, then shortened greedily.

Runs repeat: OMPL's random numbers are seeded the same for every search, and a search ends after a
fixed number of configuration checks (``CHECKS``), never after a wall-clock time, so the same world
gives the same path on any machine, busy or not."""

from __future__ import annotations

import math
import threading
from collections.abc import Iterable, Sequence

from ..platforms import ArmSpec
from .arm_motion import PATH_RESOLUTION, ArmClearance
from .context import ExecutionContext

CHECKS = 6000  # configuration checks one search may make (each ~0.1-0.5 ms): bounded cost
SEED = 7
# OMPL's random numbers come from one process-wide generator: searches of simulations running in
# threads of one process (the in-process jobs) take turns, so that each starts from the same seed.
_SEARCH = threading.Lock()


def plan_arm_path(
    ctx: ExecutionContext, arm: ArmSpec, targets: dict[str, float], *, ignore: Iterable[str] = ()
) -> list[dict[str, float]] | None:
    """Waypoints (the last is ``targets``) of a collision-free joint-space path from where the arm is,
    or None when none was found within ``CHECKS`` configuration checks (or the target itself is not free).
    The arm is back where it was afterwards."""
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    check = ArmClearance(ctx, arm, list(targets), ignore)
    names = check.names
    goal_q = [float(targets[n]) for n in names]
    try:
        if check.blocked(goal_q) is not None:
            return None
        start_q = [float(v) for v in check.saved]
        space = ob.RealVectorStateSpace(len(names))
        bounds = ob.RealVectorBounds(len(names))
        for k, (q0, q1) in enumerate(zip(start_q, goal_q)):
            lo, hi = ctx.robot.limits.get(check.dofs[k], (-math.pi, math.pi))
            # a joint at or beyond its limit (motors overshoot a little) keeps its room to move
            bounds.setLow(k, min(lo, q0, q1))
            bounds.setHigh(k, max(hi, q0, q1))
        space.setBounds(bounds)
        setup = og.SimpleSetup(space)
        checks = [0]

        def free(state: object) -> bool:
            checks[0] += 1
            return check.blocked([state[i] for i in range(len(names))]) is None  # type: ignore[index]

        setup.setStateValidityChecker(free)
        info = setup.getSpaceInformation()
        info.setStateValidityCheckingResolution(PATH_RESOLUTION / max(space.getMaximumExtent(), 1e-9))
        start, goal = space.allocState(), space.allocState()
        for k in range(len(names)):
            start[k], goal[k] = start_q[k], goal_q[k]
        setup.setStartAndGoalStates(start, goal)
        with _SEARCH:
            ou.RNG.setSeed(SEED)
            setup.setPlanner(og.RRTConnect(info))
            solved = setup.solve(ob.PlannerTerminationCondition(lambda: checks[0] >= CHECKS))
        if not solved or not setup.haveExactSolutionPath():
            return None
        path = setup.getSolutionPath()
        found = [[float(path.getState(i)[k]) for k in range(len(names))] for i in range(path.getStateCount())]
        return [dict(zip(names, q)) for q in _shortcut(check, found)[1:]]
    finally:
        check.restore()


def _shortcut(check: ArmClearance, points: Sequence[Sequence[float]]) -> list[Sequence[float]]:
    """The path with every run of waypoints that a straight, free segment can replace replaced by it
    (from each kept waypoint, the furthest one reachable straight): fewer stops, same clearance."""
    out = [points[0]]
    i = 0
    while i < len(points) - 1:
        j = len(points) - 1
        while j > i + 1:
            if check.segment(points[i], points[j]) is None:
                break
            j -= 1
        out.append(points[j])
        i = j
    return out
