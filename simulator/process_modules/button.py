"""Button process module: touch a door button with a free end effector (closed fingers first) and
withdraw. The world, not this module, opens the door: it does so when it sees the touch."""

from __future__ import annotations

import math

import numpy as np

from ..world import PRESS_FORCE
from .arm_motion import go, joints_of, plan_reach
from .context import ExecutionContext, StepFailure


def press_button(ctx: ExecutionContext, arm_symbol: str, button: str) -> str:
    arm = ctx.arm(arm_symbol)
    held = ctx.holding.get(arm.symbol)
    if held is not None:
        others = [a.symbol for a in ctx.platform.arms if a.symbol not in ctx.holding]
        hint = f"press it with {others[0]}" if others else f"put {held.object} down (or on the tray) first"
        raise StepFailure(f"{arm.symbol} holds {held.object}: a button is pressed with a free end effector; {hint}")
    doors = [d for d in ctx.world.doors.values() if d.button == button]
    body = ctx.body_of(button)
    ctx.set_fingers(arm, arm.finger_closed, wait=0.2)
    centre, _ = ctx.bullet.getBasePositionAndOrientation(body)
    centre = np.array(centre)
    size = ctx.placed(button)[1]
    # The face the robot sees: from the button's centre towards the robot's base, half its depth out.
    x, y, _ = ctx.robot.base_pose()
    toward = np.array([x, y, centre[2]]) - centre
    toward[2] = 0
    toward /= max(np.linalg.norm(toward), 1e-9)
    face = centre + toward * (min(size[0], size[1]) / 2)
    fingertip = arm.fingertip  # the fingertips are this far beyond the grasp point
    target = face - toward * (0.006 - fingertip)
    pressed_before = {d.name: d.pressed_at for d in doors}
    ctx.world.press_force[body] = 0.0
    # Straight at the face; a little off square if the arm cannot (the fingertip still lands on it).
    _, ik, pre = plan_reach(
        ctx,
        arm,
        target,
        what=f"{button}",
        ignore=(button,) + tuple(d.name for d in doors),
        approach_yaw=math.atan2(-toward[1], -toward[0]),
    )
    go(ctx, arm, pre, what=button, ignore=(button,) + tuple(d.name for d in doors))
    # Into the button: the arm is meant to stop against it, so not getting all the way is success.
    ctx.move_joints(joints_of(arm, ik), speed=0.3)
    ctx.wait(0.2)
    go(ctx, arm, pre, what=f"the retreat from {button}")
    if doors and all(d.pressed_at == pressed_before[d.name] for d in doors):
        tip, _ = ctx.tool_frame(arm)
        force = ctx.world.press_force.get(body, 0.0)
        if force > 0.0:
            raise StepFailure(
                f"{arm.symbol} touched {button} but pushed with {force:.1f} N, below the "
                f"{PRESS_FORCE:.0f} N that presses it"
            )
        raise StepFailure(
            f"{arm.symbol} did not touch {button} (the grasp point stopped "
            f"{np.linalg.norm(tip - face) * 100:.0f} cm from its face)"
        )
    force = ctx.world.press_force.get(body, 0.0)
    return f"{arm.symbol} pressed {button} with {force:.0f} N (at least {PRESS_FORCE:.0f} N opens)"
