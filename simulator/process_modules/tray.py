"""Tray process module (Care-O-bot): raise or stow the tray, put a held object on it, take it off.
An unsecured object rides on the raised tray by friction, so the base accelerates gently."""

from __future__ import annotations

import numpy as np

from ..geometry import FloatArray
from ..platforms import TraySpec
from .arm_motion import GRIP_ABOVE_CENTRE, go, reach
from .context import ExecutionContext, StepFailure
from .gripper import attach, detach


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
    if not ctx.move_joints({tray.joint: tray.configurations[config]}, speed=0.8):
        raise StepFailure(f"{tray.symbol} was blocked on its way to {config}")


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
    p, r = ctx.robot.link_pose(tray.link)
    pos, _ = ctx.bullet.getBasePositionAndOrientation(ctx.body_of(obj))
    local = r.T @ (np.array(pos) - p)
    if not (0.0 <= local[0] <= 0.28 and abs(local[1]) <= 0.15 and 0.0 < local[2] < 0.12):
        raise StepFailure(f"{obj} did not stay on {tray.symbol} after {arm.symbol} let go")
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
