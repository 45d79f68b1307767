"""Gripper process module: open and close, grasp (attaches the object only when it is between the
fingers at the grasp point) and release (the object must then rest where the step says)."""

from __future__ import annotations

from dataclasses import dataclass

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


OPEN_ENOUGH = 0.7  # of the way from closed to open: what counts as an open gripper before a grasp
MIN_GRIP_FORCE = 0.5  # N, summed over the contacts: the fingers press on the object
MAX_GRIP_FORCE = 250.0  # N: above this the fingers would crush a can (their motors' effort bounds it)
REST_SPEED = 0.03  # m/s: an object let go of is at rest below this
REST_WAIT = 2.5  # s: how long a released object may take to come to rest


def opening(ctx: ExecutionContext, arm: ArmSpec) -> float:
    """How far the gripper is open: 0 closed, 1 open (the mean of its finger joints)."""
    if not arm.finger_joints or arm.finger_open == arm.finger_closed:
        return 1.0
    q = ctx.robot.positions(arm.finger_joints)
    return float((sum(q) / len(q) - arm.finger_closed) / (arm.finger_open - arm.finger_closed))


def object_in_hand(ctx: ExecutionContext, arm: ArmSpec, obj: str) -> tuple[FloatArray, bool]:
    """The object's centre in the grasp frame, and whether it is between the fingers' open span there
    (along the approach within 4 cm, across within its radius plus 3 cm, in height within its half)."""
    body = ctx.body_of(obj)
    pos, _ = ctx.bullet.getBasePositionAndOrientation(body)
    tool_p, tool_r = ctx.tool_frame(arm)
    local = tool_r.T @ (np.array(pos) - tool_p)
    _, (w, _, h) = ctx.placed(obj)
    between = bool(abs(local[0]) <= 0.04 and abs(local[1]) <= w / 2 + 0.03 and abs(local[2]) <= h / 2)
    return local, between


def grasp(ctx: ExecutionContext, arm_symbol: str, obj: str) -> str:
    arm = ctx.arm(arm_symbol)
    if arm.symbol in ctx.holding:
        raise StepFailure(f"{arm.symbol} already holds {ctx.holding[arm.symbol].object}")
    holder = ctx.holder_of(obj)
    if holder:
        raise StepFailure(f"{obj} is already held by {holder}")
    return attach(ctx, arm, obj)


@dataclass(frozen=True)
class Grip:
    """What the closed fingers do to an object: contacts on each side of the grasp frame, total force."""

    sides: tuple[int, int]  # contacts at -y and at +y of the object's centre (grasp frame)
    force: float  # N, summed normal force of the hand's contacts
    links: tuple[str, ...]


def grip_on(ctx: ExecutionContext, arm: ArmSpec, obj: str) -> Grip:
    b = ctx.bullet
    body = ctx.body_of(obj)
    hand = ctx.robot.links_of(arm.gripper_links)
    tool_p, tool_r = ctx.tool_frame(arm)
    centre = tool_r.T @ (np.array(b.getBasePositionAndOrientation(body)[0]) - tool_p)
    minus = plus = 0
    force = 0.0
    links = set()
    names = {v: k for k, v in ctx.robot.link_index.items()}
    for c in b.getContactPoints(ctx.robot.body, body):
        if c[3] not in hand:
            continue
        side = float((tool_r.T @ (np.array(c[5]) - tool_p))[1] - centre[1])
        minus += side < -0.003
        plus += side > 0.003
        force += float(c[9])
        links.add(names.get(c[3], str(c[3])))
    return Grip((minus, plus), force, tuple(sorted(links)))


def attach(ctx: ExecutionContext, arm: ArmSpec, obj: str) -> str:
    """Close the fingers onto ``obj`` (their motors' bounded effort against the object, collisions on);
    the grasp holds only if physics says so: contact with the hand on both sides of the object and a
    force within bounds. Only then a fixed constraint stabilises it (the hand carries the object
    through the arm's motions without slipping)."""
    b = ctx.bullet
    body = ctx.body_of(obj)
    local, between = object_in_hand(ctx, arm, obj)
    if not between:
        raise StepFailure(
            f"the fingers of {arm.symbol} are not at {obj} (its centre is "
            f"{np.linalg.norm(local) * 100:.0f} cm from the grasp point): move the arm to "
            f"{obj}'s pose first"
        )
    before = opening(ctx, arm)
    if before < OPEN_ENOUGH:
        raise StepFailure(
            f"the gripper of {arm.symbol} is closed ({max(before, 0.0) * 100:.0f}% open): a grasp needs it "
            f"open before the fingers close on {obj}"
        )
    ctx.set_fingers(arm, arm.finger_closed, wait=0.4)
    grip = grip_on(ctx, arm, obj)
    if min(grip.sides) == 0 or grip.force < MIN_GRIP_FORCE:
        touched = "nowhere" if not grip.links else f"only on one side ({', '.join(grip.links)})"
        ctx.set_fingers(arm, arm.finger_open, wait=0.3)
        raise StepFailure(
            f"the fingers of {arm.symbol} closed but touch {obj} {touched}: no grasp "
            f"(contacts at -y/+y: {grip.sides[0]}/{grip.sides[1]}, {grip.force:.1f} N)"
        )
    if grip.force > MAX_GRIP_FORCE:
        ctx.set_fingers(arm, arm.finger_open, wait=0.3)
        raise StepFailure(
            f"the fingers of {arm.symbol} squeeze {obj} with {grip.force:.0f} N (at most {MAX_GRIP_FORCE:.0f})"
        )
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
    return (
        f"{obj} held between the fingers of {arm.symbol}: contacts on both sides "
        f"({grip.sides[0]}/{grip.sides[1]}, {', '.join(grip.links)}), {grip.force:.1f} N"
    )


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
    retreat(ctx, arm, ignore=(held.object,))  # the hand slides out from around what it let go of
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


def at_rest(ctx: ExecutionContext, obj: str, within: float = REST_WAIT) -> bool:
    """Wait (up to ``within`` simulated seconds) until ``obj`` is at rest; whether it got there."""
    body = ctx.body_of(obj)
    for _ in range(int(within / 0.1)):
        v, w = ctx.bullet.getBaseVelocity(body)
        if float(np.linalg.norm(v)) < REST_SPEED and float(np.linalg.norm(w)) < 0.3:
            return True
        ctx.wait(0.1)
    return False


def supports_of(ctx: ExecutionContext, obj: str) -> list[str]:
    """What ``obj`` rests on, from its contacts: the bodies touching it from below (contact normal
    pointing up into it), by name (a robot's link as "ROBOT's LINK"), most force first."""
    b = ctx.bullet
    body = ctx.body_of(obj)
    force: dict[str, float] = {}
    links = {v: k for k, v in ctx.robot.link_index.items()}
    for c in b.getContactPoints(bodyA=body):
        if c[7][2] < 0.7 or c[9] <= 0.0:  # normal from B to A: B must be below
            continue
        other = int(c[2])
        if other == ctx.robot.body:
            name = f"{ctx.platform.name}'s {links.get(c[4], 'base')}"
        else:
            info = ctx.world.info.get(other)
            name = info.name if info is not None else f"body {other}"
        force[name] = force.get(name, 0.0) + float(c[9])
    return sorted(force, key=lambda n: -force[n])


def release(ctx: ExecutionContext, arm_symbol: str, obj: str, location: str) -> str:
    """Let go of ``obj``: done only when it comes to rest supported by something, and (when the
    location names a piece of furniture or its top) upright on that; the reason names the support."""
    arm = ctx.arm(arm_symbol)
    held = ctx.holding.get(arm.symbol)
    if held is None or held.object != obj:
        raise StepFailure(f"{arm.symbol} does not hold {obj}" + (f" (it holds {held.object})" if held else ""))
    detach(ctx, arm)
    sp = ctx.world.map.symbolic_poses.get(location)
    support = sp.of if sp is not None and sp.relation == "on-top-of" else None
    if support is None and location in ctx.world.map.objects:
        support = location
    pos, _ = ctx.bullet.getBasePositionAndOrientation(ctx.body_of(obj))
    where = f"({pos[0]:.2f}, {pos[1]:.2f}, {pos[2]:.2f})"
    if not at_rest(ctx, obj):
        raise StepFailure(f"{obj} did not come to rest after {arm.symbol} let go (still moving at {where})")
    pos, _ = ctx.bullet.getBasePositionAndOrientation(ctx.body_of(obj))
    where = f"({pos[0]:.2f}, {pos[1]:.2f}, {pos[2]:.2f})"
    under = supports_of(ctx, obj)
    if not under:
        raise StepFailure(f"{obj} rests on nothing after {arm.symbol} let go (at {where})")
    if support is not None:
        ok, _ = resting_on(ctx, obj, support)
        if not ok or support not in under:
            raise StepFailure(
                f"{obj} did not stay on {support} after {arm.symbol} let go: it came to rest on "
                f"{' and '.join(under)} at {where}"
            )
    return f"{obj} came to rest on {' and '.join(under)} at {where}"
