"""Tray process module (Care-O-bot): raise or stow the tray, put a held object on it, take it off.
An unsecured object rides on the raised tray by friction, so the base accelerates gently."""

from __future__ import annotations

import numpy as np

from ..geometry import FloatArray, rotation_from_quaternion
from ..platforms import TraySpec
from .arm_motion import GRIP_ABOVE_CENTRE, go, reach
from .context import ExecutionContext, StepFailure
from .gripper import at_rest, attach, detach, supports_of


def _tray(ctx: ExecutionContext, symbol: str) -> TraySpec:
    tray = ctx.platform.tray
    if tray is None:
        raise StepFailure(f"{ctx.platform.name} has no tray")
    if symbol != tray.symbol:
        raise StepFailure(f"{ctx.platform.name}'s tray is {tray.symbol}, not {symbol!r}")
    return tray


def tray_configuration(ctx: ExecutionContext, tray: TraySpec) -> str:
    """The named configuration the tray is in (within 0.05 rad), or "between"."""
    (q,) = ctx.robot.positions([tray.joint])
    best = min(tray.configurations.items(), key=lambda kv: abs(kv[1] - q))
    return best[0] if abs(best[1] - q) < 0.05 else "between"


def move_tray(ctx: ExecutionContext, tray_symbol: str, config: str) -> None:
    tray = _tray(ctx, tray_symbol)
    if config not in tray.configurations:
        raise StepFailure(f"unknown tray configuration {config!r}: use {' or '.join(tray.configurations)}")
    if ctx.on_tray and config != "tray-up":
        raise StepFailure(
            f"{tray.symbol} carries {', '.join(sorted(ctx.on_tray))}: take it off before stowing the tray"
        )
    goal = tray.configurations[config]
    blocked = tray_sweep_obstacle(ctx, tray, goal)
    if blocked is not None:
        _back_away(ctx, tray, goal, blocked)
    if not ctx.move_joints({tray.joint: goal}, speed=0.8):
        raise StepFailure(f"{tray.symbol} was blocked on its way to {config}")


def tray_sweep_obstacle(ctx: ExecutionContext, tray: TraySpec, goal: float) -> tuple[str, FloatArray] | None:
    """What the tray would hit turning to ``goal`` (the first body, and the point of contact), checking
    its configurations every 0.05 rad against the bodies its broad-phase box meets."""
    robot, b, world = ctx.robot, ctx.bullet, ctx.world
    j = robot.joint(tray.joint)
    (start,) = robot.positions([tray.joint])
    n = max(1, int(np.ceil(abs(goal - start) / 0.05)))
    try:
        for k in range(1, n + 1):
            b.resetJointState(robot.body, j, start + (goal - start) * k / n)
            lo, hi = world.aabb(robot.body, [j])
            for body in world.in_box(lo - 0.01, hi + 0.01, ("static", "door", "dynamic"), exclude=robot.body):
                if body in {world.bodies.get(o) for o in ctx.on_tray}:
                    continue
                for c in b.getClosestPoints(robot.body, body, 0.0, linkIndexA=j):
                    if c[8] < -0.005:
                        return world.info[body].name, np.array(c[6])
    finally:
        b.resetJointState(robot.body, j, start)
    return None


def _back_away(ctx: ExecutionContext, tray: TraySpec, goal: float, blocked: tuple[str, FloatArray]) -> None:
    """Move the base away from what the tray would hit (up to 0.3 m, staying in its region), or fail."""
    from .navigation import ARRIVAL_TOLERANCE, drive

    name, point = blocked
    x, y, yaw = ctx.robot.base_pose()
    away = np.array([x, y]) - point[:2]
    away /= max(float(np.linalg.norm(away)), 1e-9)
    region = ctx.world.map.regions.get(ctx.region or "")
    centre = np.array(region.pose.position[:2]) if region is not None else np.array([x, y])
    for step in (0.1, 0.2, 0.3):
        here = np.array([x, y]) + away * step
        if float(np.linalg.norm(here - centre)) >= ARRIVAL_TOLERANCE:
            break
        try:
            drive(ctx, [here], yaw, target=ctx.region or "its place")
        except StepFailure:
            break
        if tray_sweep_obstacle(ctx, tray, goal) is None:
            return
    raise StepFailure(f"the way of {tray.symbol} is blocked by {name} (the base could not back away from it)")


def slot_position(ctx: ExecutionContext, tray: TraySpec, obj: str) -> FloatArray:
    """Where ``obj``'s centre goes when it stands on the tray."""
    p, r = ctx.robot.link_pose(tray.link)
    h = ctx.placed(obj)[1][2]
    slot: FloatArray = p + r @ np.array(tray.slot) + np.array([0, 0, h / 2 + 0.012])
    return slot


def put_on_tray(ctx: ExecutionContext, arm_symbol: str, obj: str, tray_symbol: str) -> None:
    tray = _tray(ctx, tray_symbol)
    arm = ctx.arm(arm_symbol)
    held = ctx.holding.get(arm.symbol)
    if held is None or held.object != obj:
        raise StepFailure(f"{arm.symbol} does not hold {obj}")
    if tray_configuration(ctx, tray) != "tray-up":
        raise StepFailure(f"{tray.symbol} is not raised: move it to tray-up before putting {obj} on it")
    reach(ctx, arm, held.tool_for(slot_position(ctx, tray, obj)), what=f"the top of {tray.symbol}")
    detach(ctx, arm)
    # Physics decides: the object stands at rest, upright, carried by the tray's own link.
    tray_link = ctx.bullet.getJointInfo(ctx.robot.body, ctx.robot.joint(tray.joint))[12].decode()
    upright = rotation_from_quaternion(ctx.bullet.getBasePositionAndOrientation(ctx.body_of(obj))[1])[2, 2] > 0.9
    under = supports_of(ctx, obj) if at_rest(ctx, obj) else []
    if f"{ctx.platform.name}'s {tray_link}" not in under or not upright:
        pos, _ = ctx.bullet.getBasePositionAndOrientation(ctx.body_of(obj))
        raise StepFailure(
            f"{obj} did not stay on {tray.symbol} after {arm.symbol} let go (at ({pos[0]:.2f}, {pos[1]:.2f}, "
            f"{pos[2]:.2f}), {'upright' if upright else 'fallen over'}, resting on {' and '.join(under) or 'nothing'})"
        )
    ctx.on_tray.add(obj)


def take_from_tray(ctx: ExecutionContext, arm_symbol: str, obj: str, tray_symbol: str) -> None:
    tray = _tray(ctx, tray_symbol)
    arm = ctx.arm(arm_symbol)
    if obj not in ctx.on_tray:
        raise StepFailure(f"{obj} is not on {tray.symbol}")
    if arm.symbol in ctx.holding:
        raise StepFailure(f"{arm.symbol} already holds {ctx.holding[arm.symbol].object}")
    ctx.set_fingers(arm, arm.finger_open, wait=0.3)
    pos, _ = ctx.bullet.getBasePositionAndOrientation(ctx.body_of(obj))
    grip = np.array(pos) + np.array([0, 0, ctx.placed(obj)[1][2] * GRIP_ABOVE_CENTRE])
    reach(ctx, arm, grip, what=f"{obj} on {tray.symbol}", ignore=(obj,))
    attach(ctx, arm, obj)
    p, r = ctx.tool_frame(arm)
    ik = ctx.robot.solve_ik(arm, p + np.array([0, 0, 0.05]), r)
    if ik.ok(0.02, 0.15):
        go(ctx, arm, ik, what="a lift off the tray")
