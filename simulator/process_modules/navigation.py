"""Navigation process module: the base drives from region to adjacent region along the topological
map at the platform's speed, through a door passage by way of a point on each side of the door.

The base is holonomic and driven by its motors (PD on a trapezoidal profile), so a drink on the tray
rides along by friction. A safety field stops it, with a failure, when anything static comes within
``SAFETY_DISTANCE`` while closing in: a closed door, a wall, furniture."""

from __future__ import annotations

import math

import numpy as np

from ..geometry import FloatArray, wrap_angle
from ..real_robots import BASE_JOINTS
from .context import ExecutionContext, StepFailure

SAFETY_DISTANCE = 0.05  # m
ARRIVAL_TOLERANCE = 0.35  # m: the robot counts as being in a region within this of its pose
DOOR_APPROACH = 0.9  # m from the door's plane, on each side


def current_region(ctx: ExecutionContext) -> str | None:
    x, y, _ = ctx.robot.base_pose()
    best, name = math.inf, None
    for region in ctx.world.map.regions.values():
        d = math.dist((x, y), region.pose.position[:2])
        if d < best:
            best, name = d, region.name
    return name if best <= ARRIVAL_TOLERANCE else None


def waypoints(ctx: ExecutionContext, source: str, target: str) -> list[FloatArray]:
    """The points the base drives through to ``target``: one on each side of a door on the way, then the
    target region's pose."""
    m = ctx.world.map
    goal = m.regions[target].pose
    passage = m.passage_between(source, target)
    points: list[FloatArray] = []
    if passage is not None:
        door_pose, door_size = ctx.placed(passage.door)
        centre = np.array(door_pose.position[:2])
        rot = door_pose.matrix()[:2, :2]
        normal = rot[:, int(np.argmin(door_size[:2]))]
        start = np.array(m.regions[source].pose.position[:2])
        side = 1.0 if (start - centre) @ normal > 0 else -1.0
        points += [centre + side * normal * DOOR_APPROACH, centre - side * normal * DOOR_APPROACH]
    points.append(np.array(goal.position[:2]))
    return points


def move_to(ctx: ExecutionContext, robot: str, source: str, target: str) -> str | None:
    m = ctx.world.map
    if robot != ctx.platform.robot_symbol:
        raise StepFailure(f"this run simulates {ctx.platform.robot_symbol}, not {robot!r}")
    for name in (source, target):
        if name not in m.regions:
            raise StepFailure(f"{name!r} is not a region of the topological map in {m.source}")
    here = current_region(ctx)
    if here != source:
        raise StepFailure(f"{robot} is not at {source} (it is at {here or 'no known region'})")
    if not m.connected(source, target):
        raise StepFailure(
            f"{target} is not adjacent to {source} in the topological map, nor reached through a door passage"
        )
    through_door = m.passage_between(source, target) is not None
    points = waypoints(ctx, source, target)
    yaw_goal = m.regions[target].pose.yaw
    back, near = stand_off(ctx, points[-1], yaw_goal)
    points[-1] = points[-1] - back * np.array([math.cos(yaw_goal), math.sin(yaw_goal)])
    points = route(ctx, points, source, target, fixed=(1,) if through_door else ())
    drive(ctx, points, yaw_goal, target=target)
    ctx.region = target
    if back > 0.0:
        return f"{robot} stood {back:.2f} m back from {target}'s pose: there it would touch {near}"
    return None


OBSTACLE_KINDS = ("static", "door", "button")
STAND_OFF_STEP = 0.025  # m
STAND_OFF_MAX = 0.3  # m: how far back from a region's pose the base may stand when the pose is too close


def stand_off(ctx: ExecutionContext, goal: FloatArray, yaw: float) -> tuple[float, str | None]:
    """How far behind the region's pose ``goal`` (facing ``yaw``) the robot, as it stands now (its arms
    parked or holding), keeps the safety distance from the furniture in front; and what it would touch
    at the pose itself. A region derived from a map stands a fixed distance in front of the furniture
    (``planner.deliberation.map_geometry``), which a robot with arms parked far out does not fit: it
    stands back, as a navigation stack picks the nearest free pose to a goal in an obstacle's inflation.
    (0.0, None) when the pose is free or nothing within ``STAND_OFF_MAX`` is."""
    world, robot, b = ctx.world, ctx.robot, ctx.bullet
    saved = robot.positions(BASE_JOINTS)
    joints = [robot.joint(n) for n in BASE_JOINTS]
    facing = np.array([math.cos(yaw), math.sin(yaw)])
    first: str | None = None
    try:
        back = 0.0
        while back <= STAND_OFF_MAX + 1e-9:
            x, y = np.asarray(goal, dtype=float) - back * facing
            robot.reset_joints(joints, [float(x), float(y), yaw])
            hit = None
            for body in world.near(robot.body, SAFETY_DISTANCE + 0.02, ("static",)):
                if b.getClosestPoints(robot.body, body, SAFETY_DISTANCE + 0.02):
                    hit = world.info[body].name
                    break
            if hit is None:
                return (back, first) if first is not None else (0.0, None)
            first = first or hit
            back += STAND_OFF_STEP
        return 0.0, None
    finally:
        robot.reset_joints(joints, saved)


def base_radius(ctx: ExecutionContext) -> float:
    """The robot's radius for path planning: how far it extends horizontally from its base's centre,
    parked arms included (``_reach``), plus the safety field's distance."""
    return _reach(ctx)[0] + SAFETY_DISTANCE


def route(
    ctx: ExecutionContext, points: list[FloatArray], source: str, target: str, *, fixed: tuple[int, ...] = ()
) -> list[FloatArray]:
    """The waypoints with each leg that the occupancy grid (``simulator.navigation``) has blocked
    replaced by an A* path around what is in the way; a leg nothing gets through is a failure naming
    the obstacle. A leg the grid has free stays straight (as do the leg through a door, between the
    points on either side of it, and tight squeezes the grid cannot resolve but the bodies themselves
    leave open: the safety field decides those)."""
    from ..navigation import build_grid, plan_path

    if ctx.nav_grids is None:
        radius = base_radius(ctx)
        ctx.nav_grids = (build_grid(ctx.world, radius), build_grid(ctx.world, 0.02))
    grid, bare = ctx.nav_grids
    x, y, _ = ctx.robot.base_pose()
    here = np.array([x, y])
    out: list[FloatArray] = []
    for k, point in enumerate(points):
        blocked = None if k in fixed else grid.blocked_along(here, point, clear=grid.radius)
        if blocked is None or not (grid.inside(here) and grid.inside(point)):
            out.append(point)
        else:
            path = plan_path(grid, here, point)
            if path is not None:
                out.extend(path)
            else:
                raw = bare.blocked_along(here, point)
                if raw is not None:
                    raise StepFailure(
                        f"no way for {ctx.platform.robot_symbol} from {source} to {target}: the passage is "
                        f"blocked by {raw} (no path round it on the map's occupancy grid, obstacles grown by "
                        f"the base's {grid.radius:.2f} m radius)"
                    )
                out.append(point)
        here = np.asarray(point, dtype=float)
    return out


def obstacles(ctx: ExecutionContext) -> list[int]:
    return ctx.world.kinds(*OBSTACLE_KINDS)


def drive(ctx: ExecutionContext, points: list[FloatArray], yaw_goal: float, *, target: str) -> None:
    """Drive the base along ``points`` on one trapezoidal speed profile, turning to ``yaw_goal`` on the
    way, with the safety field on."""
    p = ctx.platform
    robot = ctx.robot
    x0, y0, yaw0 = robot.base_pose()
    path = [np.array([x0, y0])] + [np.asarray(q) for q in points]
    seg = [float(np.linalg.norm(b - a)) for a, b in zip(path, path[1:])]
    length = sum(seg)
    dyaw = wrap_angle(yaw_goal - yaw0)
    # One trapezoid in path length; yaw follows so that it ends with the translation.
    v, a = p.max_speed, p.acceleration
    t_lin = _trapezoid_time(length, v, a)
    t_yaw = _trapezoid_time(abs(dyaw), p.max_yaw_rate, p.max_yaw_rate)
    duration = max(t_lin, t_yaw, ctx.world.dt)
    last: dict[int, float] = {}
    reach = _reach(ctx)
    t = 0.0
    dt = ctx.world.dt
    check_every = 3
    k = 0
    while t < duration + dt:
        t += dt
        s = _profile(min(t, duration), duration, length, a)
        q = _along(path, seg, s)
        yaw = yaw0 + dyaw * (
            _profile(min(t, duration), duration, abs(dyaw), p.max_yaw_rate) / abs(dyaw) if abs(dyaw) > 1e-9 else 0.0
        )
        robot.set_joints({"base_x_joint": float(q[0]), "base_y_joint": float(q[1]), "base_yaw_joint": yaw})
        ctx.world.step()
        k += 1
        if k % check_every == 0:
            _safety(ctx, reach, last, target, s, length)
            ctx.check_wall_deadline()
    ctx.wait(0.3)
    x, y, _ = robot.base_pose()
    goal = path[-1]
    if math.dist((x, y), goal) > 0.1:
        raise StepFailure(f"{p.robot_symbol} stopped {math.dist((x, y), goal):.2f} m short of {target}")


def _reach(ctx: ExecutionContext) -> tuple[float, float, float]:
    """How far the robot, as it stands, extends from the centre of its base link's box: horizontally
    (in any direction, so that turning stays inside), down and up; with a margin for arms that sway."""
    world, robot = ctx.world, ctx.robot
    lo, hi = world.aabb(robot.body)
    blo, bhi = world.aabb(robot.body, [robot.base_link])
    centre = (blo + bhi) / 2
    corners = [(x, y) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])]
    radius = max(math.dist(c, centre[:2]) for c in corners) + 0.05
    return radius, float(centre[2] - lo[2]) + 0.05, float(hi[2] - centre[2]) + 0.05


def _safety(
    ctx: ExecutionContext,
    reach: tuple[float, float, float],
    last: dict[int, float],
    target: str,
    s: float,
    length: float,
) -> None:
    """Stop with a failure when the robot closes in on a static body (``last``: the distances of the
    previous look, per body within the safety distance). Only the bodies the broad phase finds within
    ``reach`` (``_reach``) of the base are measured, so a look costs the same in a world of ten bodies or
    of a thousand."""
    world, robot = ctx.world, ctx.robot
    blo, bhi = world.aabb(robot.body, [robot.base_link])
    centre = (blo + bhi) / 2
    radius, below, above = reach
    lo = centre - np.array([radius, radius, below]) - SAFETY_DISTANCE
    hi = centre + np.array([radius, radius, above]) + SAFETY_DISTANCE
    nearby = world.in_box(lo, hi, OBSTACLE_KINDS, exclude=robot.body)
    for body in set(last) - set(nearby):
        del last[body]
    for body in nearby:
        pts = ctx.bullet.getClosestPoints(ctx.robot.body, body, SAFETY_DISTANCE)
        if not pts:
            last.pop(body, None)
            continue
        d = min(c[8] for c in pts)
        previous = last.get(body)
        last[body] = d
        if previous is not None and d < previous - 1e-4:
            name = ctx.world.info[body].name
            x, y, _ = ctx.robot.base_pose()
            what = name
            if name in ctx.world.doors:
                state = ctx.world.doors[name].state
                what = f"door {name} ({'closed' if state == 'closed' else 'not open: ' + state})"
            raise StepFailure(
                f"{ctx.platform.robot_symbol} was blocked by {what} at ({x:.2f}, {y:.2f}), "
                f"{s:.1f} of {length:.1f} m on its way to {target}"
            )


def _trapezoid_time(distance: float, v: float, a: float) -> float:
    if distance <= 0:
        return 0.0
    if distance < v * v / a:
        return 2 * math.sqrt(distance / a)
    return distance / v + v / a


def _profile(t: float, duration: float, distance: float, a: float) -> float:
    """Distance covered at time t on a trapezoid of the given duration (symmetric ramps at accel a)."""
    if distance <= 0 or duration <= 0:
        return distance
    # Solve cruise speed v for: distance = v * (duration - v / a)
    disc = duration * duration - 4 * distance / a
    v = (duration - math.sqrt(max(disc, 0.0))) * a / 2
    ramp = v / a
    if t < ramp:
        return 0.5 * a * t * t
    if t > duration - ramp:
        r = duration - t
        return distance - 0.5 * a * r * r
    return 0.5 * a * ramp * ramp + v * (t - ramp)


def _along(path: list[FloatArray], seg: list[float], s: float) -> FloatArray:
    """The point ``s`` metres along the polyline ``path`` (``seg``: its segments' lengths)."""
    for a, b, length in zip(path, path[1:], seg):
        if s <= length or b is path[-1]:
            point: FloatArray = a + (b - a) * (min(s, length) / length if length > 0 else 0.0)
            return point
        s -= length
    return path[-1]
