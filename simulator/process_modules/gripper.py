"""Gripper process module: open and close, grasp (attaches the object only when it is between the
fingers at the grasp point) and release (the object must then rest where the step says)."""

from __future__ import annotations

import numpy as np

from ..geometry import FloatArray, rotation_from_quaternion
from ..platforms import ArmSpec
from .arm_motion import retreat
from .context import ExecutionContext, Holding, StepFailure

STATES = {"object-state-open", "object-state-closed"}


def change_gripper_state(ctx: ExecutionContext, arm_symbol: str, state: str) -> None:
    arm = ctx.arm(arm_symbol)
    if state not in STATES:
        raise StepFailure(f"unknown gripper state {state!r}: use object-state-open or object-state-closed")
    if arm.symbol in ctx.holding:
        raise StepFailure(
            f"{arm.symbol} holds {ctx.holding[arm.symbol].object}: change-gripper-state is for an "
            "empty gripper; use release to put the object down"
        )
    ctx.set_fingers(arm, arm.finger_open if state == "object-state-open" else arm.finger_closed)


def object_in_hand(ctx: ExecutionContext, arm: ArmSpec, obj: str) -> tuple[FloatArray, bool]:
    """The object's centre in the grasp point's frame, and whether the fingers are around it."""
    body = ctx.body_of(obj)
    pos, _ = ctx.bullet.getBasePositionAndOrientation(body)
    tool_p, tool_r = ctx.tool_frame(arm)
    local = tool_r.T @ (np.array(pos) - tool_p)
    _, (_, _, h) = ctx.placed(obj)
    between = bool(abs(local[0]) <= 0.03 and abs(local[1]) <= arm.finger_open and abs(local[2]) <= h / 2)
    return local, between


def grasp(ctx: ExecutionContext, arm_symbol: str, obj: str) -> None:
    arm = ctx.arm(arm_symbol)
    if arm.symbol in ctx.holding:
        raise StepFailure(f"{arm.symbol} already holds {ctx.holding[arm.symbol].object}")
    holder = ctx.holder_of(obj)
    if holder:
        raise StepFailure(f"{obj} is already held by {holder}")
    local, between = object_in_hand(ctx, arm, obj)
    if not between:
        raise StepFailure(
            f"the fingers of {arm.symbol} are not at {obj} (its centre is "
            f"{np.linalg.norm(local) * 100:.0f} cm from the grasp point): move the arm to "
            f"{obj}'s pose first"
        )
    attach(ctx, arm, obj)


def attach(ctx: ExecutionContext, arm: ArmSpec, obj: str) -> None:
    """Close the fingers on ``obj`` and hold it rigidly in the hand (a fixed constraint)."""
    b = ctx.bullet
    body = ctx.body_of(obj)
    w = ctx.placed(obj)[1][0]
    ctx.set_fingers(arm, max(arm.finger_closed, w / 2 - 0.004), wait=0.4)
    tool = ctx.robot.link_index[arm.tool_link]
    state = b.getLinkState(ctx.robot.body, tool, computeForwardKinematics=True)
    obj_pos, obj_orn = b.getBasePositionAndOrientation(body)
    inv_p, inv_o = b.invertTransform(state[4], state[5])
    rel_p, rel_o = b.multiplyTransforms(inv_p, inv_o, obj_pos, obj_orn)
    for link in [-1] + list(range(b.getNumJoints(ctx.robot.body))):
        b.setCollisionFilterPair(ctx.robot.body, body, link, -1, 0)
    # The constraint frames are relative to the link's centre of mass (state[0], state[1]), which a real
    # URDF's grasp link may have away from its frame (the project's models' have it at the frame).
    com_p, com_o = b.invertTransform(state[0], state[1])
    pivot, frame = b.multiplyTransforms(com_p, com_o, obj_pos, obj_orn)
    constraint = b.createConstraint(
        ctx.robot.body, tool, body, -1, b.JOINT_FIXED, [0, 0, 0], pivot, [0, 0, 0], frame, [0, 0, 0, 1]
    )
    b.changeConstraint(constraint, maxForce=500)
    ctx.holding[arm.symbol] = Holding(obj, constraint, (rel_p, rel_o), drop=float(state[4][2] - obj_pos[2]))
    ctx.on_tray.discard(obj)
    ctx.wait(0.2)


def detach(ctx: ExecutionContext, arm: ArmSpec) -> str:
    """Let go: the object collides again with everything but the hand at once (so a tray or table
    catches it), and with the hand once the hand has backed away."""
    b = ctx.bullet
    held = ctx.holding.pop(arm.symbol)
    body = ctx.body_of(held.object)
    hand = ctx.robot.links_of(arm.gripper_links)
    links = [-1] + list(range(b.getNumJoints(ctx.robot.body)))
    for link in links:
        if link not in hand:
            b.setCollisionFilterPair(ctx.robot.body, body, link, -1, 1)
    b.removeConstraint(held.constraint)
    ctx.set_fingers(arm, arm.finger_open, wait=0.4)
    retreat(ctx, arm)
    for link in hand:
        b.setCollisionFilterPair(ctx.robot.body, body, link, -1, 1)
    ctx.wait(0.6)
    return held.object


def resting_on(ctx: ExecutionContext, obj: str, support: str) -> tuple[bool, str]:
    """Whether ``obj`` stands upright on top of the map object ``support``; with a description."""
    pos, orn = ctx.bullet.getBasePositionAndOrientation(ctx.body_of(obj))
    up = rotation_from_quaternion(orn)[:, 2]
    support_pose, support_size = ctx.placed(support)
    rot = support_pose.matrix()[:3, :3]
    local = rot.T @ (np.array(pos) - np.array(support_pose.position))
    h = ctx.placed(obj)[1][2]
    inside = abs(local[0]) <= support_size[0] / 2 and abs(local[1]) <= support_size[1] / 2
    height_ok = abs(local[2] - (support_size[2] / 2 + h / 2)) < 0.03
    upright = up[2] > 0.9
    where = f"({pos[0]:.2f}, {pos[1]:.2f}, {pos[2]:.2f})"
    return bool(inside and height_ok and upright), where


def release(ctx: ExecutionContext, arm_symbol: str, obj: str, location: str) -> None:
    arm = ctx.arm(arm_symbol)
    held = ctx.holding.get(arm.symbol)
    if held is None or held.object != obj:
        raise StepFailure(f"{arm.symbol} does not hold {obj}" + (f" (it holds {held.object})" if held else ""))
    detach(ctx, arm)
    sp = ctx.world.map.symbolic_poses.get(location)
    support = sp.of if sp is not None and sp.relation == "on-top-of" else None
    if support is None and location in ctx.world.map.objects:
        support = location
    if support is not None:
        ok, where = resting_on(ctx, obj, support)
        if not ok:
            raise StepFailure(f"{obj} did not stay on {support} after {arm.symbol} let go: it is at {where}")
