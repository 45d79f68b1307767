"""Arm motion process module: the end effector to a symbolic pose by iterated IK with reachability
checked, approach and retreat along the hand's axis, parking. Side grasps keep a held drink upright:
the hand's x axis is horizontal, pointing at the target, its fingers open horizontally."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from ..geometry import FloatArray
from ..platforms import ArmSpec
from ..robot import IkResult
from ..semantic_map import MapObject
from .context import ExecutionContext, StepFailure

APPROACH_DISTANCE = 0.15  # m: pre-grasp offset back along the approach direction
APPROACH_RISE = 0.04  # m: and up, so that the hand comes in over nothing it could knock over
RETREAT_DISTANCE = 0.10
PARK_LIFT = 0.15  # m: how far the hand rises before a second try at parking
GRIP_ABOVE_CENTRE = 0.2  # of the object's height


def approach_rotation(direction: Sequence[float] | FloatArray) -> FloatArray:
    """The grasp point's rotation for a horizontal approach along ``direction``: x along it, z up."""
    d = np.array([direction[0], direction[1], 0.0])
    d /= max(np.linalg.norm(d), 1e-9)
    z = np.array([0.0, 0.0, 1.0])
    return np.column_stack([d, np.cross(z, d), z])


def pre_pose(target: npt.ArrayLike, rot: FloatArray) -> FloatArray:
    pre: FloatArray = np.asarray(target, dtype=float) - rot[:, 0] * APPROACH_DISTANCE + [0.0, 0.0, APPROACH_RISE]
    return pre


def shoulder_position(ctx: ExecutionContext, arm: ArmSpec) -> FloatArray:
    return np.array(ctx.bullet.getLinkState(ctx.robot.body, ctx.robot.joint(arm.joints[0]))[4])


STEP_IN = (0.1, 0.2, 0.3)  # m: how far the base may move towards a target out of reach, within its region


def _may_step_in(failure: StepFailure) -> bool:
    """Whether moving the base within its region might help: the target out of reach, or reachable only
    with the arm touching something."""
    return "out of reach" in str(failure) or "only with the arm in contact" in str(failure)


def plan_reach(
    ctx: ExecutionContext,
    arm: ArmSpec,
    target: npt.ArrayLike,
    *,
    what: str,
    ignore: Iterable[str] = (),
    approach_yaw: float | None = None,
) -> tuple[FloatArray, IkResult, IkResult]:
    """:func:`plan_reach_here`; when the target is out of reach from where the base stands, the base
    first steps towards it (``STEP_IN``, staying within its region's arrival tolerance, safety field on),
    as a robot positions itself inside a "reachable space" rather than on its centre."""
    try:
        return plan_reach_here(ctx, arm, target, what=what, ignore=ignore, approach_yaw=approach_yaw)
    except StepFailure as failure:
        if not _may_step_in(failure) or ctx.region not in ctx.world.map.regions:
            raise
        first = failure
    from .navigation import ARRIVAL_TOLERANCE, drive

    centre = np.array(ctx.world.map.regions[ctx.region].pose.position[:2])
    goal = np.asarray(target, dtype=float)[:2]
    direction = goal - centre
    direction /= max(float(np.linalg.norm(direction)), 1e-9)
    x, y, yaw0 = ctx.robot.base_pose()
    # The turn that puts the arm's shoulder between the base and the target (an arm mounted at the side
    # reaches furthest sideways).
    offset = shoulder_position(ctx, arm)[:2] - np.array([x, y])
    local = math.atan2(offset[1], offset[0]) - yaw0 if float(np.linalg.norm(offset)) > 0.05 else 0.0
    facing = math.atan2(direction[1], direction[0]) - local
    turn = math.atan2(math.sin(facing - yaw0), math.cos(facing - yaw0))
    for step in (0.0, *STEP_IN):
        for fraction in (0.0, 0.5, 1.0) if step else (0.5, 1.0):
            if step >= ARRIVAL_TOLERANCE:
                continue
            try:
                drive(ctx, [centre + direction * step], yaw0 + fraction * turn, target=ctx.region)
            except StepFailure:
                continue  # the safety field stopped the base: not this way
            try:
                return plan_reach_here(ctx, arm, target, what=what, ignore=ignore, approach_yaw=approach_yaw)
            except StepFailure as failure:
                if not _may_step_in(failure):
                    raise
    raise first


def plan_reach_here(
    ctx: ExecutionContext,
    arm: ArmSpec,
    target: npt.ArrayLike,
    *,
    what: str,
    ignore: Iterable[str] = (),
    approach_yaw: float | None = None,
) -> tuple[FloatArray, IkResult, IkResult]:
    """IK for the target with horizontal approach directions tried from the shoulder's outwards, each
    from the arm's reaching posture and from where it is; a solution whose arm would touch the world
    (other than the objects in ``ignore`` and what the arm holds) does not count.
    Returns (rotation, ik, pre-pose ik), or raises StepFailure saying why nothing reaches."""
    goal = np.asarray(target, dtype=float)
    base_dir = goal - shoulder_position(ctx, arm)
    base_yaw = math.atan2(base_dir[1], base_dir[0]) if approach_yaw is None else approach_yaw
    skip = {ctx.world.bodies[n] for n in ignore if n in ctx.world.bodies}
    skip |= {ctx.world.bodies[h.object] for h in ctx.holding.values()}
    bodies = [
        b
        for b, info in ctx.world.info.items()
        if info.kind in ("static", "door", "button", "dynamic") and b not in skip
    ]
    best, clash = math.inf, None
    seeds: list[Sequence[float] | None] = [arm.ready or None, None, arm.park]
    seeds += [tuple(float(x) for x in v) for v in _random_seeds(ctx, arm)]
    offsets = (0, 0.5, -0.5, 1.0, -1.0, 1.6, -1.6, 2.2, -2.2, math.pi) if approach_yaw is None else (0, 0.3, -0.3)
    for offset in offsets:
        yaw = base_yaw + offset
        rot = approach_rotation((math.cos(yaw), math.sin(yaw)))
        for seed in seeds:
            ik = ctx.robot.solve_ik(arm, goal, rot, seed=seed, collision_bodies=bodies)
            best = min(best, ik.position_error)
            if not ik.ok():
                continue
            if ik.collides_with is not None:
                clash = ctx.world.info[ik.collides_with].name
                continue
            pre = ctx.robot.solve_ik(arm, pre_pose(goal, rot), rot, seed=ik.joints, collision_bodies=bodies)
            if not (pre.ok(0.02, 0.15) and pre.collides_with is None):
                pre = ctx.robot.solve_ik(arm, pre_pose(goal, rot), rot, seed=seed, collision_bodies=bodies)
            if pre.ok(0.02, 0.15) and pre.collides_with is None:
                return rot, ik, pre
    x, y, z = (float(c) for c in goal)
    region = ctx.region or "its current place"
    if clash is not None and best <= 0.01:
        raise StepFailure(
            f"{what} at ({x:.2f}, {y:.2f}, {z:.2f}) is reachable by {arm.symbol} from {region} "
            f"only with the arm in contact with {clash}"
        )
    raise StepFailure(
        f"{what} at ({x:.2f}, {y:.2f}, {z:.2f}) is out of reach of {arm.symbol} from {region} "
        f"(closest IK solution misses it by {best * 100:.0f} cm)"
    )


def _random_seeds(ctx: ExecutionContext, arm: ArmSpec, n: int = 3) -> list[FloatArray]:
    """Restarts for IK when the reaching posture leads into a local minimum; fixed seed, so runs repeat."""
    rng = np.random.default_rng(7)
    limits = [ctx.robot.limits[ctx.robot.joint(j)] for j in arm.joints]
    return [np.array([rng.uniform(0.7 * lo, 0.7 * hi) for lo, hi in limits]) for _ in range(n)]


def joints_of(arm: ArmSpec, ik: IkResult) -> dict[str, float]:
    targets = dict(zip(arm.joints, ik.joints))
    if ik.lift is not None and arm.lift_joint:
        targets[arm.lift_joint] = ik.lift
    return targets


def go(ctx: ExecutionContext, arm: ArmSpec, ik: IkResult, *, what: str, speed: float = 1.0) -> None:
    if not ctx.move_joints(joints_of(arm, ik), speed=speed):
        raise StepFailure(f"{arm.symbol} was stopped on its way to {what} (something blocks the arm)")


def go_straight(
    ctx: ExecutionContext,
    arm: ArmSpec,
    start: FloatArray,
    end: FloatArray,
    rot: FloatArray,
    *,
    final: IkResult,
    what: str,
    pieces: int = 5,
) -> None:
    """The grasp point along a straight line (IK at each waypoint, seeded with the last), so that open
    fingers slide around an object instead of sweeping into it."""
    seed: tuple[float, ...] | None = None
    for k in range(1, pieces):
        point = start + (end - start) * (k / pieces)
        ik = ctx.robot.solve_ik(arm, point, rot, seed=seed)
        if not ik.ok(0.01, 0.1):
            break
        go(ctx, arm, ik, what=what, speed=0.5)
        seed = ik.joints
    go(ctx, arm, final, what=what, speed=0.5)


def reach(ctx: ExecutionContext, arm: ArmSpec, target: npt.ArrayLike, *, what: str, ignore: Iterable[str] = ()) -> None:
    """Move the grasp point to ``target``: to the pre-pose in joint space, then in a straight line."""
    rot, ik, pre = plan_reach(ctx, arm, target, what=what, ignore=ignore)
    go(ctx, arm, pre, what=what)
    go_straight(ctx, arm, pre_pose(target, rot), np.asarray(target), rot, final=ik, what=what)
    reached, _ = ctx.tool_frame(arm)
    miss = float(np.linalg.norm(reached - np.asarray(target)))
    if miss > 0.03:
        raise StepFailure(f"{arm.symbol} stopped {miss * 100:.0f} cm short of {what}")


def retreat(ctx: ExecutionContext, arm: ArmSpec, distance: float = RETREAT_DISTANCE, up: float = 0.03) -> None:
    """Back the hand out along its axis (and a little up), leaving what it let go of standing."""
    p, r = ctx.tool_frame(arm)
    rot = approach_rotation(r[:, 0]) if abs(r[2, 0]) < 0.5 else r
    target = p - rot[:, 0] * distance + np.array([0, 0, up])
    final = ctx.robot.solve_ik(arm, target, rot, use_lift=False, seed=ctx.robot.positions(arm.joints))
    if final.ok(0.03, 0.2):
        go_straight(ctx, arm, p, target, rot, final=final, what="its retreat pose", pieces=3)


def park_arm(ctx: ExecutionContext, arm_symbol: str) -> None:
    arm = ctx.arm(arm_symbol)
    targets = dict(zip(arm.joints, arm.park))
    if arm.lift_joint:
        targets[arm.lift_joint] = arm.lift_range[1]
    if ctx.move_joints(targets, speed=1.2):
        return
    # Blocked on the way (the hand, or what it holds, caught on the furniture it reached over): lift the
    # hand straight up, clear of the top, and try again from there.
    p, r = ctx.tool_frame(arm)
    up = ctx.robot.solve_ik(
        arm, p + np.array([0.0, 0.0, PARK_LIFT]), r, use_lift=False, seed=ctx.robot.positions(arm.joints)
    )
    if up.ok(0.03, 0.2):
        ctx.move_joints(joints_of(arm, up), speed=0.5, tolerance=0.05)  # best effort: the retry decides
    if not ctx.move_joints(targets, speed=1.2):
        raise StepFailure(f"{arm.symbol} could not reach its parking configuration (blocked)")


def symbolic_target(ctx: ExecutionContext, arm: ArmSpec, pose_symbol: str) -> tuple[FloatArray, str, str | None]:
    """Where the grasp point goes for a symbolic pose, a phrase for messages, and the object to grasp
    there (None for a place to put something down)."""
    m = ctx.world.map
    sp = m.symbolic_poses.get(pose_symbol)
    if sp is None:
        raise StepFailure(
            f"{pose_symbol!r} is not a symbolic pose of the map {m.source} "
            f"(known: {', '.join(sorted(m.symbolic_poses)) or 'none'})"
        )
    held = ctx.holding.get(arm.symbol)
    if sp.relation == "in-center-of":
        pos, _ = ctx.bullet.getBasePositionAndOrientation(ctx.body_of(sp.of))
        # Fingers around the upper part: the hand stays clear of the surface the object stands on.
        grip = np.array(pos) + np.array([0.0, 0.0, ctx.placed(sp.of)[1][2] * GRIP_ABOVE_CENTRE])
        return grip, f"{pose_symbol} (the centre of {sp.of})", sp.of
    furniture = m.object(sp.of)
    pose, size = ctx.placed(sp.of)
    top = pose.position[2] + size[2] / 2
    lift = 0.10
    if held is not None:
        lift = ctx.placed(held.object)[1][2] / 2 + 0.012
    # Any point of the top will do; the map's pose for it (often the top's centre) may be out of reach
    # from the region in reach of the furniture, so the arm takes the point nearest the robot.
    base = nearest_top_point(ctx, furniture, inset=0.1)
    target = np.array([base[0], base[1], top + lift])
    if held is not None:
        target = held.tool_for(target)
    return target, f"{pose_symbol} (on top of {sp.of})", None


def nearest_top_point(ctx: ExecutionContext, furniture: MapObject, inset: float) -> FloatArray:
    """The point of a piece of furniture's top, ``inset`` from its edge, nearest to the robot."""
    x, y, _ = ctx.robot.base_pose()
    pose, size = ctx.placed(furniture.name)
    rot = pose.matrix()[:3, :3]
    centre = np.array(pose.position)
    local = rot.T @ (np.array([x, y, centre[2]]) - centre)
    half = np.array(size) / 2 - inset
    local = np.clip(local, -np.maximum(half, 0), np.maximum(half, 0))
    point: FloatArray = centre + rot @ np.array([local[0], local[1], 0.0])
    return point


def move_arm_to(ctx: ExecutionContext, arm_symbol: str, pose_symbol: str) -> None:
    arm = ctx.arm(arm_symbol)
    target, what, obj = symbolic_target(ctx, arm, pose_symbol)
    if obj is not None and arm.symbol not in ctx.holding:
        ctx.set_fingers(arm, arm.finger_open, wait=0.3)  # pre-grasp posture: fingers open around it
    reach(ctx, arm, target, what=what, ignore=(obj,) if obj else ())
