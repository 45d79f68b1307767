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
from ..robot import IkResult, Robot
from ..semantic_map import MapObject
from ..world import World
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
            itself = self_clash(ctx, arm, ik)
            if itself is not None:
                clash = itself
                continue
            pre = ctx.robot.solve_ik(arm, pre_pose(goal, rot), rot, seed=ik.joints, collision_bodies=bodies)
            if not (pre.ok(0.02, 0.15) and pre.collides_with is None):
                pre = ctx.robot.solve_ik(arm, pre_pose(goal, rot), rot, seed=seed, collision_bodies=bodies)
            if pre.ok(0.02, 0.15) and pre.collides_with is None and self_clash(ctx, arm, pre) is None:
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


PATH_RESOLUTION = 0.05  # rad (m for a lift): joint-space spacing of the configurations checked on a motion
PATH_PENETRATION = 0.005  # m: deeper than this into something counts as a collision on the way


class ArmClearance:
    """What an arm may touch, measured where it is now: configurations of ``names`` (the arm's joints,
    its lift) are then set one by one and :meth:`blocked` says what the arm (or what it holds) would run
    into there. The arm's links are measured against the bodies near them (PyBullet's broad phase) and
    against the robot's own other arm and tray (self-collision); what the arm already touches where it
    is may be touched on the way out, not pushed into further. :meth:`restore` puts the arm back."""

    def __init__(self, ctx: ExecutionContext, arm: ArmSpec, names: Sequence[str], ignore: Iterable[str] = ()) -> None:
        robot = ctx.robot
        self.ctx, self.robot, self.names = ctx, robot, list(names)
        self.dofs = [robot.joint(n) for n in self.names]
        self.saved = robot.positions(self.names)
        bodies = ctx.world.bodies
        self.links = sorted(robot.links_of(arm.gripper_links) | {robot.joint(n) for n in arm.joints})
        skip = {bodies[n] for n in ignore if n in bodies}
        self.held = [bodies[h.object] for a, h in ctx.holding.items() if a == arm.symbol]
        skip |= {bodies[h.object] for h in ctx.holding.values()}
        if not ctx.platform.planar_base:  # the stand-ins' box arms overlap the tray's slot (see _own_links)
            skip |= {bodies[o] for o in ctx.on_tray if o in bodies}
        self.skip = skip
        self.own = sorted(_own_links(ctx, arm))
        self.depth_now = self._touching()
        self.self_now = _self_depths(robot, self.links, self.own)

    def _touching(self) -> dict[int, float]:
        """The deepest penetration of the arm's links into each body near them (pair by pair)."""
        info, robot = self.ctx.world.info, self.robot
        depth: dict[int, float] = {}
        for body, pairs in robot.near_links(self.links, 0.01).items():
            if body in info and info[body].kind in _PATH_KINDS and body not in self.skip:
                d = min((float(c[8]) for c in robot.link_points(pairs, body, 0.0)), default=0.0)
                if d < 0.0:
                    depth[body] = d
        return depth

    def blocked(self, q: Sequence[float]) -> str | None:
        """What the arm runs into with ``names`` at ``q``; None when nothing (the arm stays there)."""
        ctx, robot, b = self.ctx, self.robot, self.ctx.bullet
        info = ctx.world.info
        robot.reset_joints(self.dofs, q)  # one call, not one per joint
        for body, d in sorted(self._touching().items()):
            if d < self.depth_now.get(body, 0.0) - PATH_PENETRATION:
                return info[body].name
        for obj in self.held:  # what the hand carries, against the world
            lo, hi = ctx.world.aabb(obj)
            for body in ctx.world.in_box(lo - 0.01, hi + 0.01, _PATH_KINDS, exclude=obj):
                if body not in self.skip and any(c[8] < -PATH_PENETRATION for c in b.getClosestPoints(obj, body, 0.0)):
                    return info[body].name
        for other, d in sorted(_self_depths(robot, self.links, self.own).items()):
            if d < self.self_now.get(other, 0.0) - PATH_PENETRATION:
                return f"{ctx.platform.name}'s own {robot.link_name(other)}"
        return None

    def segment(self, a: Sequence[float], z: Sequence[float]) -> str | None:
        """What the arm runs into on the straight joint-space way from ``a`` to ``z`` (``a`` not checked),
        configurations ``PATH_RESOLUTION`` apart; None when the way is free."""
        start, goal = np.asarray(a, dtype=float), np.asarray(z, dtype=float)
        samples = max(1, int(math.ceil(float(np.max(np.abs(goal - start), initial=0.0)) / PATH_RESOLUTION)))
        for k in range(1, samples + 1):
            hit = self.blocked(start + (goal - start) * (k / samples))
            if hit is not None:
                return hit
        return None

    def restore(self) -> None:
        self.robot.reset_joints(self.dofs, self.saved)


_PATH_KINDS = ("static", "door", "dynamic")


def path_obstacle(
    ctx: ExecutionContext, arm: ArmSpec, targets: dict[str, float], *, ignore: Iterable[str] = ()
) -> str | None:
    """What the arm (or what it holds) would run into on the straight joint-space way to ``targets``
    (:class:`ArmClearance`); None when the way is free."""
    check = ArmClearance(ctx, arm, list(targets), ignore)
    try:
        return check.segment(check.saved, [targets[n] for n in check.names])
    finally:
        check.restore()


def _self_depths(robot: Robot, links: list[int], own: list[int]) -> dict[int, float]:
    """How deep ``links`` reach into each of the robot's ``own`` links (negative: penetration)."""
    depth: dict[int, float] = {}
    for c in robot.self_points(links, own, 0.0) if own else ():
        depth[c[4]] = min(depth.get(c[4], 0.0), float(c[8]))
    return depth


def self_clash(ctx: ExecutionContext, arm: ArmSpec, ik: IkResult) -> str | None:
    """The robot's own link (another arm, the tray) that the arm would reach into at the IK solution
    further than it does where it is now; None when there is none."""
    own = sorted(_own_links(ctx, arm))
    if not own:
        return None
    robot = ctx.robot
    targets = joints_of(arm, ik)
    names = list(targets)
    saved = robot.positions(names)
    links = sorted(robot.links_of(arm.gripper_links) | {robot.joint(n) for n in arm.joints})
    now = _self_depths(robot, links, own)
    dofs = [robot.joint(n) for n in names]
    try:
        robot.reset_joints(dofs, [targets[n] for n in names])
        for other, d in sorted(_self_depths(robot, links, own).items()):
            if d < now.get(other, 0.0) - PATH_PENETRATION:
                return f"{ctx.platform.name}'s own {robot.link_name(other)}"
    finally:
        robot.reset_joints(dofs, saved)
    return None


def _own_links(ctx: ExecutionContext, arm: ArmSpec) -> set[int]:
    """The robot's links an arm must not run into: the other arms (their links and grippers, wherever
    they are parked or holding something) and the tray. Links next to the arm's shoulder, the torso,
    always touch it in a URDF's collision shapes, so they are left out."""
    robot = ctx.robot
    own: set[int] = set()
    for other in ctx.platform.arms:
        if other.symbol != arm.symbol:
            own |= robot.links_of(other.gripper_links) | {robot.joint(n) for n in other.joints}
    tray = ctx.platform.tray
    # The project's stand-in models' boxes overlap where a real robot's meshes do not: theirs unchecked.
    if tray is not None and ctx.platform.planar_base:
        own.add(robot.joint(tray.joint))
    return own


def go(
    ctx: ExecutionContext, arm: ArmSpec, ik: IkResult, *, what: str, speed: float = 1.0, ignore: Iterable[str] = ()
) -> None:
    """The arm to the IK solution in joint space; when the straight way would run into something, by way
    of a clear posture (lifted, then the arm's parking or reaching posture), else along a collision-free
    path searched in joint space (``arm_paths``, OMPL's RRT-Connect), else a failure naming it."""
    targets = joints_of(arm, ik)
    blocked = path_obstacle(ctx, arm, targets, ignore=ignore)
    if blocked is not None:
        route = _detour(ctx, arm, targets, ignore)
        if route is None:
            from .arm_paths import plan_arm_path

            planned = plan_arm_path(ctx, arm, targets, ignore=ignore)
            route = planned[:-1] if planned is not None else None
        body = ctx.world.bodies.get(blocked)
        movable = body is not None and ctx.world.info[body].kind == "dynamic"
        if route is None and (movable or body is None):
            # Something it would knock over or run into itself: a failure, not a push.
            raise StepFailure(f"the way of {arm.symbol} to {what} is blocked by {blocked}")
        # Furniture with no way round: the arm goes on and its motors stop it if the furniture does.
        for via in route or ():
            if not ctx.move_joints(via, speed=speed):
                raise StepFailure(f"{arm.symbol} was stopped on its way round {blocked} to {what}{_against(ctx, arm)}")
    if not ctx.move_joints(targets, speed=speed):
        against = _against(ctx, arm) or " (something blocks the arm)"
        raise StepFailure(f"{arm.symbol} was stopped on its way to {what}{against}")


def _against(ctx: ExecutionContext, arm: ArmSpec) -> str:
    """What the arm is pressed against now, strongest first: " by door11 (hand_left, 1200 N)", or ""."""
    robot, info = ctx.robot, ctx.world.info
    links = robot.links_of(arm.gripper_links) | {robot.joint(n) for n in arm.joints}
    force: dict[tuple[str, str], float] = {}
    for c in ctx.bullet.getContactPoints(robot.body):
        if c[3] in links and c[2] in info and c[2] != robot.body:
            key = (info[c[2]].name, robot.link_name(c[3]))
            force[key] = force.get(key, 0.0) + float(c[9])
    if not force:
        return ""
    (body, link), newtons = max(force.items(), key=lambda kv: kv[1])
    return f" by {body} ({link}, {newtons:.0f} N)"


def _detour(
    ctx: ExecutionContext, arm: ArmSpec, targets: dict[str, float], ignore: Iterable[str]
) -> list[dict[str, float]] | None:
    """One or two clear postures (the hand lifted, the parking or reaching posture) to go by when the
    straight way to ``targets`` is blocked, each leg checked with :func:`path_obstacle`; None if none."""
    vias = _via_postures(ctx, arm)
    robot, b = ctx.robot, ctx.bullet
    saved = {n: robot.positions([n])[0] for v in vias for n in v}

    def at(config: dict[str, float] | None) -> None:
        for n, v in (config or saved).items():
            b.resetJointState(robot.body, robot.joint(n), v)

    try:
        first = [v for v in vias if path_obstacle(ctx, arm, v, ignore=ignore) is None]
        for v in first:
            at(v)
            if path_obstacle(ctx, arm, targets, ignore=ignore) is None:
                return [v]
        for v in first:
            for w in vias:
                if w is v:
                    continue
                at(saved)
                at(v)
                if path_obstacle(ctx, arm, w, ignore=ignore) is None:
                    at(w)
                    if path_obstacle(ctx, arm, targets, ignore=ignore) is None:
                        return [v, w]
        return None
    finally:
        at(None)


def _via_postures(ctx: ExecutionContext, arm: ArmSpec) -> list[dict[str, float]]:
    out = []
    p, r = ctx.tool_frame(arm)
    now = ctx.robot.positions(arm.joints)
    back = shoulder_position(ctx, arm) - p
    back[2] = 0.0
    back *= 0.3 / max(float(np.linalg.norm(back)), 1e-9)
    lifts: tuple[tuple[tuple[float, float, float], FloatArray | None], ...] = (
        ((0.0, 0.0, 0.15), r),
        ((0.0, 0.0, 0.15), None),
        ((back[0], back[1], 0.15), None),
    )
    # lower ones too, for a hand with little room above it (under a raised tray)
    lifts += (((0.0, 0.0, 0.06), r), ((back[0] / 2, back[1] / 2, 0.06), r))
    for offset, rot in lifts:
        up = ctx.robot.solve_ik(arm, p + np.array(offset), rot, use_lift=False, seed=now)
        if up.ok(0.03, 0.2 if rot is not None else math.inf):
            out.append(joints_of(arm, up))
    for posture in (arm.park, arm.ready):
        if posture:
            out.append(dict(zip(arm.joints, posture)))
    return out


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
    ignore: Iterable[str] = (),
) -> None:
    """The grasp point along a straight line (IK at each waypoint, seeded with the last), so that open
    fingers slide around an object instead of sweeping into it."""
    seed: tuple[float, ...] | None = None
    for k in range(1, pieces):
        point = start + (end - start) * (k / pieces)
        ik = ctx.robot.solve_ik(arm, point, rot, seed=seed)
        if not ik.ok(0.01, 0.1):
            break
        go(ctx, arm, ik, what=what, speed=0.5, ignore=ignore)
        seed = ik.joints
    go(ctx, arm, final, what=what, speed=0.5, ignore=ignore)


def reach(ctx: ExecutionContext, arm: ArmSpec, target: npt.ArrayLike, *, what: str, ignore: Iterable[str] = ()) -> None:
    """Move the grasp point to ``target``: to the pre-pose in joint space, then in a straight line."""
    rot, ik, pre = plan_reach(ctx, arm, target, what=what, ignore=ignore)
    go(ctx, arm, pre, what=what)  # the object to grasp counts as an obstacle until the straight approach
    go_straight(ctx, arm, pre_pose(target, rot), np.asarray(target), rot, final=ik, what=what, ignore=ignore)
    reached, _ = ctx.tool_frame(arm)
    miss = float(np.linalg.norm(reached - np.asarray(target)))
    if miss > 0.03:
        raise StepFailure(f"{arm.symbol} stopped {miss * 100:.0f} cm short of {what}")


def retreat(
    ctx: ExecutionContext,
    arm: ArmSpec,
    distance: float = RETREAT_DISTANCE,
    up: float = 0.03,
    *,
    ignore: Iterable[str] = (),
) -> None:
    """Back the hand out along its axis (and a little up), leaving what it let go of standing."""
    p, r = ctx.tool_frame(arm)
    rot = approach_rotation(r[:, 0]) if abs(r[2, 0]) < 0.5 else r
    target = p - rot[:, 0] * distance + np.array([0, 0, up])
    final = ctx.robot.solve_ik(arm, target, rot, use_lift=False, seed=ctx.robot.positions(arm.joints))
    if final.ok(0.03, 0.2):
        go_straight(ctx, arm, p, target, rot, final=final, what="its retreat pose", pieces=3, ignore=ignore)


BRUSH_FORCE = 0.5  # N: an arm link pushing on something at least this hard has touched it


class ArmContacts:
    """A world observer while an arm moves: what the arm's links (not what they hold) touch, with the
    hardest push on each and the link that pushed. What the world holds still (furniture, doors,
    buttons) and what can be knocked over (objects) count; the robot's own links do not."""

    def __init__(self, ctx: ExecutionContext, arm: ArmSpec, *, ignore: Iterable[str] = ()) -> None:
        robot = ctx.robot
        self.body = robot.body
        self.links = robot.links_of(arm.gripper_links) | {robot.joint(n) for n in arm.joints}
        self.link_name = robot.link_name
        skip = {ctx.world.bodies[n] for n in ignore if n in ctx.world.bodies}
        self.skip = skip | {ctx.world.bodies[h.object] for h in ctx.holding.values()}
        self.touched: dict[str, tuple[float, str]] = {}  # body name -> (hardest push in N, link)

    def __call__(self, world: World) -> None:
        info = world.info
        for c in world.bullet.getContactPoints(self.body):
            other, link, force = c[2], c[3], float(c[9])
            if other == self.body or other in self.skip or link not in self.links or force < BRUSH_FORCE:
                continue
            kind = info[other].kind if other in info else None
            if kind not in ("static", "door", "button", "dynamic"):
                continue
            name = info[other].name
            if force > self.touched.get(name, (0.0, ""))[0]:
                self.touched[name] = (force, self.link_name(link))

    def summary(self) -> str:
        return ", ".join(f"{n} ({link}, {f:.0f} N)" for n, (f, link) in sorted(self.touched.items()))


def park_arm(ctx: ExecutionContext, arm_symbol: str) -> str | None:
    """The arm to its parking configuration. The straight way is checked first (:func:`path_obstacle`)
    and what the arm touches on the way is watched (:class:`ArmContacts`): a brush is not a failure
    (furniture stops the motors or gives way; an object knocked over fails the run's final checks),
    but the step's report names what was touched, by which link and how hard, and the path check's
    forecast."""
    arm = ctx.arm(arm_symbol)
    targets = dict(zip(arm.joints, arm.park))
    if arm.lift_joint:
        targets[arm.lift_joint] = arm.lift_range[1]
    forecast = path_obstacle(ctx, arm, targets)
    # An object the straight way would knock over (the can just put down, say) is gone round, by way of
    # a clear posture (:func:`_detour`); furniture is brushed and reported, as the motors meet it.
    route, backed = None, 0.0
    if forecast is not None:
        fixed = [ctx.world.info[b].name for b in ctx.world.kinds("static", "door", "button", "part")]
        movable = path_obstacle(ctx, arm, targets, ignore=fixed)
        if movable is not None:
            forecast = movable
            route = _detour(ctx, arm, targets, ())
            for back in (0.08, 0.16) if route is None else ():
                # No clear posture from here (a raised tray above the hand, say): back the hand out
                # further along its axis, then look again.
                try:
                    retreat(ctx, arm, back, up=0.0)
                except StepFailure:
                    break
                backed = back
                if path_obstacle(ctx, arm, targets, ignore=fixed) is None:
                    break
                route = _detour(ctx, arm, targets, ())
                if route is not None:
                    break
    watch = ArmContacts(ctx, arm)
    ctx.world.observers.append(watch)
    try:
        for via in route or ():
            if not ctx.move_joints(via, speed=1.2):
                break  # the retry from wherever it stopped decides (below)
        _park(ctx, arm, targets)
    finally:
        ctx.world.observers.remove(watch)
    if not watch.touched:
        return None
    note = f"{arm.symbol} brushed {watch.summary()} on its way to its parking configuration"
    if route or backed:
        note += f" (round {forecast}: {f'backed out {backed * 100:.0f} cm, ' if backed else ''}"
        note += f"{len(route or ())} clear posture(s) on the way)"
    elif forecast is not None:
        note += f" (the path check found the straight way blocked by {forecast})"
    return note


def _park(ctx: ExecutionContext, arm: ArmSpec, targets: dict[str, float]) -> None:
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
