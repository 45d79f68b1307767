"""The PyBullet world built from a semantic map: floor, walls, furniture as boxes, doors as jointed
bodies (a leaf on a prismatic joint, driven by its motor with a force limit) that open when their button
is pressed and close again after the map's ``staysOpenFor``, manipulable objects as dynamic bodies.
The world owns simulated time: everything that moves advances through ``World.step``."""

from __future__ import annotations

import contextlib
import functools
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

import numpy as np

from .bullet import BulletClient, BulletError, direct_client
from .errors import SemanticMapError
from .geometry import FloatArray, Pose, Quaternion
from .robot import Robot
from .semantic_map import FLOOR_TYPES, IGNORED_TYPES, Door, MapObject, SemanticMap, Size

TIME_STEP = 1.0 / 120.0  # s: coarse but stable for boxes, a can and position-controlled arms
DOOR_SPEED = 0.5  # m/s, a sliding door's leaf
DOOR_MASS = 10.0  # kg, the leaf
DOOR_FORCE = 200.0  # N: the most the door's motor pushes its leaf with (a person can hold it back)
DOOR_END_TOLERANCE = 1e-3  # m: the leaf counts as at an end stop this close to it
Colour = tuple[float, float, float, float]
COLOURS: dict[str, Colour] = {
    "wall": (0.85, 0.85, 0.8, 1.0),
    "door": (0.55, 0.35, 0.2, 1.0),
    "doorbutton": (0.9, 0.1, 0.1, 1.0),
    "drink": (0.8, 0.05, 0.05, 1.0),
    "bed-pieceoffurniture": (0.4, 0.55, 0.8, 1.0),
    "area": (0.75, 0.75, 0.7, 1.0),
}
FURNITURE_COLOUR: Colour = (0.7, 0.55, 0.4, 1.0)
PART_COLOUR: Colour = (0.35, 0.35, 0.38, 1.0)
FLOOR_COLOUR: Colour = (0.62, 0.62, 0.6, 1.0)
FLOOR_MARGIN = 1.0  # m of floor beyond the outermost object of the map
MIN_THICKNESS = 0.02  # m: what a zero-thickness board (a door front, a handle) is built with
PRESS_FORCE = 5.0  # N: a button counts as pressed when the hand pushes on it at least this hard
MIN_WALL_THICKNESS = 0.1  # m: the same for a wall (KnowRob maps draw walls as planes)


def solid_size(obj: MapObject) -> Size:
    """The size a body is built with: the map's, each dimension at least ``MIN_THICKNESS`` (a wall's,
    ``MIN_WALL_THICKNESS``), so that thin walls and door fronts stay in the world. Floors keep theirs."""
    _, size = obj.placed()
    least = MIN_WALL_THICKNESS if any("wall" in t.lower() for t in obj.types) else MIN_THICKNESS
    w, d, h = (max(abs(s), least) for s in size)
    return w, d, h


@dataclass
class DoorMechanism:
    """A sliding door: a fixed frame (the body's base, at the closed pose) and the leaf on a prismatic
    joint (link 0). Its motor drives the leaf at ``DOOR_SPEED`` with at most ``DOOR_FORCE``: open on a
    press of its button, closing ``stays_open_for`` seconds (the map's ``core:staysOpenFor``) after the
    last press, and holding still while something stands in its way (as real automatic doors do)."""

    name: str
    body: int
    button: str | None
    button_body: int | None
    closed: FloatArray
    opened: FloatArray
    orientation: Quaternion
    stays_open_for: float
    opening: float = 0.0  # 0 closed .. 1 open, read from the joint
    pressed_at: float | None = None
    touching: bool = False
    events: list[tuple[float, str]] = field(default_factory=list)  # (simulated time, what happened)
    joint: int = 0  # the leaf's prismatic joint

    command: float | None = None  # the leaf's motor's target velocity as last commanded

    @functools.cached_property
    def travel(self) -> float:  # the frame's two poses never change: computed once, read at every step
        return float(np.linalg.norm(self.opened - self.closed))

    @property
    def state(self) -> str:
        if self.opening <= 1e-6:
            return "closed"
        if self.opening >= 1 - 1e-6:
            return "open"
        return "moving"

    def press(self, t: float) -> None:
        self.pressed_at = t
        self.events.append((t, "pressed"))

    def drive(self, bullet: BulletClient, t: float, dt: float, obstacles: list[int]) -> None:
        """Command the motor for the coming step: towards open while the window lasts, else towards
        closed unless something is in the way; never past an end stop."""
        travel = self.travel
        position = self.opening * travel
        wants_open = self.pressed_at is not None and t < self.pressed_at + self.stays_open_for
        target = travel if wants_open else 0.0
        if not wants_open and self.opening > 0 and any(bullet.getClosestPoints(self.body, b, 0.02) for b in obstacles):
            target = position  # blocked: hold
        velocity = max(-DOOR_SPEED, min(DOOR_SPEED, (target - position) / dt))
        if velocity != self.command:  # the motor keeps its command: only a change is sent
            bullet.setJointMotorControl2(
                self.body, self.joint, bullet.VELOCITY_CONTROL, targetVelocity=velocity, force=DOOR_FORCE
            )
            self.command = velocity

    def sense(self, bullet: BulletClient, t: float) -> None:
        """Read the leaf's joint after a step: its opening, and the events of reaching an end stop."""
        travel = self.travel
        position = float(bullet.getJointState(self.body, self.joint)[0])
        before = self.opening
        if position >= travel - DOOR_END_TOLERANCE:
            self.opening = 1.0
        elif position <= DOOR_END_TOLERANCE:
            self.opening = 0.0
        else:
            self.opening = position / max(travel, 1e-6)
        if self.opening >= 1.0 > before:
            self.events.append((t, "open"))
        if self.opening <= 0.0 < before:
            self.events.append((t, "closed"))

    def leaf_position(self, bullet: BulletClient) -> FloatArray:
        """Where the leaf's centre is now (the body's base stays at the closed pose)."""
        return np.array(bullet.getLinkState(self.body, self.joint)[4], dtype=float)


@dataclass(frozen=True)
class BodyInfo:
    name: str
    kind: str  # "static" | "door" | "button" | "dynamic" | "robot" | "floor"
    types: tuple[str, ...] = ()


class World:
    def __init__(self, semantic_map: SemanticMap, *, time_step: float = TIME_STEP) -> None:
        self.map = semantic_map
        self.dt = time_step
        self.time = 0.0
        self.steps = 0
        self.bullet: BulletClient = direct_client()
        b = self.bullet
        b.setGravity(0, 0, -9.81)
        b.setTimeStep(time_step)
        # 20 solver iterations: with 10, a seven-joint arm carrying an object on a fixed constraint does not
        # converge and drifts off its targets with its motors at their limits (the real Care-O-bot's arm).
        b.setPhysicsEngineParameter(numSolverIterations=20)
        self.bodies: dict[str, int] = {}
        self.info: dict[int, BodyInfo] = {}
        self.doors: dict[str, DoorMechanism] = {}
        self.robot: Robot | None = None
        self.gripper_links: set[int] = set()  # links whose touch presses a button
        self.observers: list[Callable[[World], None]] = []
        self.of_kind: dict[str, list[int]] = {}
        self._solid: dict[int, list[int]] = {}
        self._button_boxes: dict[int, tuple[list[float], list[float]]] = {}  # buttons don't move
        self.press_force: dict[int, float] = {}  # button body -> the hardest push on it so far (N)
        self._shapes: dict[tuple[float | bool, ...], tuple[int, int]] = {}
        self._build()

    # --- building -------------------------------------------------------------------------------------

    def _add(self, name: str, body: int, kind: str, types: tuple[str, ...] = ()) -> int:
        self.bodies[name] = body
        self.info[body] = BodyInfo(name, kind, tuple(types))
        self.of_kind.setdefault(kind, []).append(body)
        return body

    def register(self, name: str, body: int, kind: str, types: tuple[str, ...] = ()) -> int:
        """Make a body created outside the builder part of the world (``kind`` as in :class:`BodyInfo`)."""
        return self._add(name, body, kind, types)

    def forget(self, body: int) -> None:
        """Undo :meth:`register` (before the body is removed from PyBullet)."""
        info = self.info.pop(body)
        self.bodies.pop(info.name, None)
        self.of_kind[info.kind].remove(body)

    def kinds(self, *kinds: str) -> list[int]:
        """The bodies of the given kinds, in the order they were built (ascending body id)."""
        return sorted(b for k in kinds for b in self.of_kind.get(k, ()))

    def aabb(self, body: int, links: Iterable[int] | None = None) -> tuple[FloatArray, FloatArray]:
        """The axis-aligned box around ``body``'s links that have a collision shape (or around the given
        links of it: -1 is the base)."""
        b = self.bullet
        chosen = list(links) if links is not None else self.solid_links(body)
        boxes = np.array([b.getAABB(body, link) for link in chosen], dtype=float)
        return boxes[:, 0].min(axis=0), boxes[:, 1].max(axis=0)

    def solid_links(self, body: int) -> list[int]:
        """The links of ``body`` (-1: its base) that have a collision shape; a planar base's x and y
        slides have none, and their frames stay at the world origin and on the x axis."""
        if body not in self._solid:
            b = self.bullet
            links = [link for link in range(-1, b.getNumJoints(body)) if b.getCollisionShapeData(body, link)]
            self._solid[body] = links or [-1]
        return self._solid[body]

    def near(self, body: int, margin: float, kinds: Iterable[str], links: Iterable[int] | None = None) -> list[int]:
        """The bodies of ``kinds`` whose broad-phase boxes come within ``margin`` of ``body`` (or of its
        ``links``), ascending: a superset of those within ``margin``, found by PyBullet's own broad phase,
        so the cost follows what is nearby, not how many bodies the world has."""
        lo, hi = self.aabb(body, links)
        return self.in_box(lo - margin, hi + margin, kinds, exclude=body)

    def in_box(self, lo: FloatArray, hi: FloatArray, kinds: Iterable[str], *, exclude: int = -1) -> list[int]:
        """The bodies of ``kinds`` whose broad-phase boxes overlap the box ``lo`` .. ``hi``, ascending."""
        found = self.bullet.getOverlappingObjects(lo.tolist(), hi.tolist()) or ()
        wanted = set(kinds)
        info = self.info
        return sorted({o for o, _ in found if o != exclude and o in info and info[o].kind in wanted})

    def _build(self) -> None:
        b = self.bullet
        plane = b.createCollisionShape(b.GEOM_PLANE)
        (x0, y0), (x1, y1) = self._footprint()
        # The floor: an endless plane to stand on, shown as a slab under everything the map places.
        floor_look = b.createVisualShape(
            b.GEOM_BOX,
            halfExtents=[(x1 - x0) / 2, (y1 - y0) / 2, 0.002],
            rgbaColor=FLOOR_COLOUR,
            visualFramePosition=[0, 0, -0.004],
        )
        floor = b.createMultiBody(0, plane, floor_look, [(x0 + x1) / 2, (y0 + y1) / 2, 0.0])
        b.changeDynamics(floor, -1, lateralFriction=0.8)
        self._add("floor", floor, "floor")
        buttons = {d.button for d in self.map.doors.values() if d.button}
        for obj in self.map.objects.values():
            if obj.pose is None or obj.size is None:
                continue  # nothing to build a body from
            if obj.is_a(*FLOOR_TYPES):
                self._floor_patch(obj)
                continue
            if obj.is_a(*IGNORED_TYPES):
                self._part(obj)
                continue
            door_spec = self.map.doors.get(obj.name)
            if door_spec is not None and door_spec.button:
                self._door(obj, door_spec)
            elif obj.manipulable:
                self._dynamic(obj)
            else:
                self._static(obj, "button" if obj.name in buttons else "static")
        for door in self.doors.values():
            if door.button is None:
                continue
            if door.button not in self.bodies:
                raise SemanticMapError(
                    f"{self.map.source}: door {door.name} is opened by {door.button}, "
                    "which has no pose or size in the map"
                )
            door.button_body = self.bodies[door.button]
        self._free_door_slides()

    def _colour(self, obj: MapObject) -> Colour:
        for t in obj.types:
            if t.lower() in COLOURS:
                return COLOURS[t.lower()]
            if "wall" in t.lower():
                return COLOURS["wall"]
        return FURNITURE_COLOUR

    def _footprint(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """The x-y box around every object the map places (its corners, as rotated), plus a margin."""
        corners = []
        for obj in self.map.objects.values():
            if obj.pose is None or obj.size is None:
                continue
            m = obj.pose.matrix()
            w, d, _ = solid_size(obj)
            for sx in (-0.5, 0.5):
                for sy in (-0.5, 0.5):
                    corners.append((m[:3, :3] @ np.array([sx * w, sy * d, 0.0]) + m[:3, 3])[:2])
        if not corners:
            return (-5.0, -5.0), (5.0, 5.0)
        points = np.array(corners)
        lo, hi = points.min(axis=0) - FLOOR_MARGIN, points.max(axis=0) + FLOOR_MARGIN
        return (float(lo[0]), float(lo[1])), (float(hi[0]), float(hi[1]))

    def _part(self, obj: MapObject) -> None:
        """A handle, knob or hinge: shown where the map puts it, too small to be worth a collision body."""
        pose, _ = obj.placed()
        _, vis = self._box_shapes(obj, PART_COLOUR, collide=False)
        body = self.bullet.createMultiBody(0, -1, vis, pose.position, pose.orientation)
        self._add(obj.name, body, "part", obj.types)

    def _box_shapes(self, obj: MapObject, colour: Colour, collide: bool = True) -> tuple[int, int]:
        half = [s / 2 for s in solid_size(obj)]
        key = (*half, *colour, collide)
        if key in self._shapes:  # boxes of one size and colour share their shapes: a world builds in O(kinds)
            return self._shapes[key]
        col = self.bullet.createCollisionShape(self.bullet.GEOM_BOX, halfExtents=half) if collide else -1
        vis = self.bullet.createVisualShape(self.bullet.GEOM_BOX, halfExtents=half, rgbaColor=colour)
        self._shapes[key] = (col, vis)
        return col, vis

    def _floor_patch(self, obj: MapObject) -> None:
        pose, (w, d, _) = obj.placed()
        vis = self.bullet.createVisualShape(
            self.bullet.GEOM_BOX, halfExtents=[w / 2, d / 2, 0.002], rgbaColor=self._colour(obj)
        )
        x, y, _ = pose.position
        body = self.bullet.createMultiBody(0, -1, vis, [x, y, -0.002], pose.orientation)
        self._add(obj.name, body, "floor", obj.types)

    def _static(self, obj: MapObject, kind: str) -> None:
        pose, _ = obj.placed()
        col, vis = self._box_shapes(obj, self._colour(obj))
        # A fixed body as a plain rigid body (maximal coordinates), asleep: Bullet steps a world of many
        # static multibodies ~7x slower (800 boxes: 0.72 ms a step against 0.1 ms), and an awake static
        # body still has its box and island recomputed at every step (0.05 ms for 800); asleep it only
        # waits in the broad phase for something that moves, and collides with it as before.
        b = self.bullet
        body = b.createMultiBody(0, col, vis, pose.position, pose.orientation, useMaximalCoordinates=True)
        b.changeDynamics(body, -1, activationState=b.ACTIVATION_STATE_SLEEP)
        self._add(obj.name, body, kind, obj.types)

    def _dynamic(self, obj: MapObject) -> None:
        b = self.bullet
        pose, _ = obj.placed()
        w, d, h = solid_size(obj)
        colour = self._colour(obj)
        if abs(w - d) < 1e-6:  # round things: cans, cups, bottles
            col = b.createCollisionShape(b.GEOM_CYLINDER, radius=w / 2, height=h)
            vis = b.createVisualShape(b.GEOM_CYLINDER, radius=w / 2, length=h, rgbaColor=colour)
        else:
            col, vis = self._box_shapes(obj, colour)
        mass = max(0.05, min(2.0, 1000 * w * d * h * 0.7))
        x, y, z = pose.position
        body = b.createMultiBody(mass, col, vis, [x, y, z + 0.002], pose.orientation)
        b.changeDynamics(body, -1, lateralFriction=0.9, rollingFriction=0.001, spinningFriction=0.001)
        self._add(obj.name, body, "dynamic", obj.types)

    def _door(self, obj: MapObject, door: Door) -> None:
        b = self.bullet
        pose, size = obj.placed()
        col, vis = self._box_shapes(obj, self._colour(obj))
        rot = pose.matrix()[:3, :3]
        axis_index = int(np.argmax(size[:2]))
        axis = rot[:, axis_index]
        closed = np.array(pose.position)
        # Slide into the wall that continues the door's long axis (a pocket door); else towards -axis.
        sign = -1.0
        best = math.inf
        for other in self.map.objects.values():
            if other.pose is None or other.name == obj.name or not any("wall" in t.lower() for t in other.types):
                continue
            rel = np.array(other.pose.position) - closed
            along = float(rel @ axis)
            off = float(np.linalg.norm(rel[:2] - along * axis[:2]))
            if off < 0.3 and abs(along) < best:
                best, sign = abs(along), (1.0 if along > 0 else -1.0)
        opened = closed + sign * axis * size[axis_index]
        local_axis = [0.0, 0.0, 0.0]
        local_axis[axis_index] = sign
        # The frame (base, no shape, fixed) and the leaf (link 0) on a prismatic joint along the slide.
        body = b.createMultiBody(
            0,
            -1,
            -1,
            pose.position,
            pose.orientation,
            linkMasses=[DOOR_MASS],
            linkCollisionShapeIndices=[col],
            linkVisualShapeIndices=[vis],
            linkPositions=[[0.0, 0.0, 0.0]],
            linkOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkInertialFramePositions=[[0.0, 0.0, 0.0]],
            linkInertialFrameOrientations=[[0.0, 0.0, 0.0, 1.0]],
            linkParentIndices=[0],
            linkJointTypes=[b.JOINT_PRISMATIC],
            linkJointAxis=[local_axis],
        )
        b.changeDynamics(body, 0, linearDamping=0.0, angularDamping=0.0, jointDamping=0.0)
        self._add(obj.name, body, "door", obj.types)
        mechanism = DoorMechanism(
            obj.name, body, door.button, None, closed, opened, pose.orientation, door.stays_open_for
        )
        self.doors[obj.name] = mechanism
        if door.initially_open:
            b.resetJointState(body, 0, mechanism.travel)
            mechanism.opening = 1.0
        b.setJointMotorControl2(body, 0, b.VELOCITY_CONTROL, targetVelocity=0.0, force=DOOR_FORCE)
        mechanism.command = 0.0

    def _free_door_slides(self) -> None:
        """The leaf slides into its wall pocket and along the floor: no contacts with the walls and
        furniture its travel sweeps (nor the floor), which would jam it; the robot and objects still
        collide with it."""
        b = self.bullet
        floor = self.bodies["floor"]
        for door in self.doors.values():
            lo, hi = self.aabb(door.body)
            shift = door.opened - door.closed
            lo, hi = np.minimum(lo, lo + shift) - 0.05, np.maximum(hi, hi + shift) + 0.05
            for other in [floor, *self.in_box(lo, hi, ("static", "button", "door", "part"), exclude=door.body)]:
                for link in range(-1, b.getNumJoints(door.body)):
                    b.setCollisionFilterPair(door.body, other, link, -1, 0)

    # --- running -------------------------------------------------------------------------------------

    def attach_robot(self, robot: Robot, start: Pose | None) -> None:
        """Make ``robot`` part of the world, its base at ``start`` (a region's pose)."""
        self.robot = robot
        self._add(robot.platform.name, robot.body, "robot")
        if start is not None:
            x, y, _ = start.position
            robot.set_joints({"base_x_joint": x, "base_y_joint": y, "base_yaw_joint": start.yaw}, reset=True)
        # The base rides on its planar joints, 2 cm above the floor: contacts between the
        # robot and the floor plane are never wanted, and Bullet would work out a base-plane manifold
        # at every step (a quarter of Amigo's physics time).
        floor = self.bodies["floor"]
        for link in range(-1, self.bullet.getNumJoints(robot.body)):
            self.bullet.setCollisionFilterPair(robot.body, floor, link, -1, 0)
        self.gripper_links = set()
        for arm in robot.platform.arms:
            self.gripper_links |= robot.links_of(arm.gripper_links)

    def step(self, n: int = 1) -> None:
        b = self.bullet
        movers = self.kinds("robot", "dynamic")
        for _ in range(n):
            for door in self.doors.values():
                door.drive(b, self.time, self.dt, movers)
            b.stepSimulation()
            self.time += self.dt
            self.steps += 1
            for door in self.doors.values():
                door.sense(b, self.time)
            if self.robot is not None:
                for door in self.doors.values():
                    if door.button_body is None:
                        continue
                    touched = self._touched(self.robot, door.button_body)
                    if touched and not door.touching:  # a touch begins: one press, however long it lasts
                        door.press(self.time)
                    door.touching = touched
            for observer in self.observers:
                observer(self)

    def _touched(self, robot: Robot, button: int) -> bool:
        lo, hi = self._button_boxes.get(button) or self._button_box(button)
        if not any(o == robot.body for o, _ in self.bullet.getOverlappingObjects(lo, hi) or ()):
            return False  # the broad phase: nothing of the robot near the button (5x cheaper than below)
        force = sum(c[9] for c in self.bullet.getContactPoints(robot.body, button) if c[3] in self.gripper_links)
        self.press_force[button] = max(self.press_force.get(button, 0.0), force)
        return bool(force >= PRESS_FORCE)

    def _button_box(self, button: int) -> tuple[list[float], list[float]]:
        lo, hi = self.bullet.getAABB(button)
        box = ([c - 0.01 for c in lo], [c + 0.01 for c in hi])
        self._button_boxes[button] = box
        return box

    def object_pose(self, name: str) -> Pose:
        """Where the body ``name`` is now; for a door, its leaf (the jointed body's base stays put)."""
        if name in self.doors:
            state = self.bullet.getLinkState(self.doors[name].body, self.doors[name].joint)
            (x, y, z), (qx, qy, qz, qw) = state[4], state[5]
            return Pose((x, y, z), (qx, qy, qz, qw))
        (x, y, z), (qx, qy, qz, qw) = self.bullet.getBasePositionAndOrientation(self.bodies[name])
        return Pose((x, y, z), (qx, qy, qz, qw))

    def close(self) -> None:
        with contextlib.suppress(BulletError):  # already disconnected
            self.bullet.disconnect()
