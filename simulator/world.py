"""The PyBullet world built from a semantic map: floor, walls, furniture as boxes, doors that open when
their button is touched and close again after the time the map gives, manipulable objects as dynamic
bodies. The world owns simulated time: everything that moves advances through ``World.step``."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from pybullet_utils import bullet_client

from .errors import SemanticMapError
from .geometry import Pose
from .native_output import native_stdout_to_stderr
from .semantic_map import FLOOR_TYPES, IGNORED_TYPES, MapObject, SemanticMap

TIME_STEP = 1.0 / 120.0  # s: coarse but stable for boxes, a can and position-controlled arms
DOOR_SPEED = 0.5  # m/s, a sliding door's leaf
COLOURS = {
    "wall": (0.85, 0.85, 0.8, 1),
    "door": (0.55, 0.35, 0.2, 1),
    "doorbutton": (0.9, 0.1, 0.1, 1),
    "drink": (0.8, 0.05, 0.05, 1),
    "bed-pieceoffurniture": (0.4, 0.55, 0.8, 1),
    "area": (0.75, 0.75, 0.7, 1),
}
FURNITURE_COLOUR = (0.7, 0.55, 0.4, 1)


@dataclass
class DoorMechanism:
    """A sliding door: opens on a touch of its button, starts closing ``stays_open_for`` seconds after the
    last touch, and waits while something stands in its way (as real automatic doors do)."""

    name: str
    body: int
    button: str | None
    button_body: int | None
    closed: np.ndarray
    opened: np.ndarray
    orientation: tuple
    stays_open_for: float
    opening: float = 0.0  # 0 closed .. 1 open
    pressed_at: float | None = None
    touching: bool = False
    events: list = field(default_factory=list)

    @property
    def state(self) -> str:
        if self.opening <= 1e-6:
            return "closed"
        if self.opening >= 1 - 1e-6:
            return "open"
        return "moving"

    def press(self, t: float):
        self.pressed_at = t
        self.events.append((t, "pressed"))

    def update(self, bullet, t: float, dt: float, obstacles: list[int]):
        travel = float(np.linalg.norm(self.opened - self.closed))
        rate = DOOR_SPEED * dt / max(travel, 1e-6)
        wants_open = self.pressed_at is not None and t < self.pressed_at + self.stays_open_for
        before = self.opening
        if wants_open:
            self.opening = min(1.0, self.opening + rate)
        elif self.opening > 0:
            blocked = any(bullet.getClosestPoints(self.body, b, 0.02) for b in obstacles)
            if not blocked:
                self.opening = max(0.0, self.opening - rate)
        if self.opening != before:
            pos = self.closed + (self.opened - self.closed) * self.opening
            bullet.resetBasePositionAndOrientation(self.body, pos.tolist(), self.orientation)
            if self.opening >= 1.0 > before:
                self.events.append((t, "open"))
            if self.opening <= 0.0 < before:
                self.events.append((t, "closed"))


@dataclass(frozen=True)
class BodyInfo:
    name: str
    kind: str  # "static" | "door" | "button" | "dynamic" | "robot" | "floor"
    types: tuple[str, ...] = ()


class World:
    def __init__(self, semantic_map: SemanticMap, *, time_step: float = TIME_STEP):
        self.map = semantic_map
        self.dt = time_step
        self.time = 0.0
        self.steps = 0
        with native_stdout_to_stderr():
            self.bullet = bullet_client.BulletClient(connection_mode=bullet_client.pybullet.DIRECT)
        b = self.bullet
        b.setGravity(0, 0, -9.81)
        b.setTimeStep(time_step)
        b.setPhysicsEngineParameter(numSolverIterations=10)
        self.bodies: dict[str, int] = {}
        self.info: dict[int, BodyInfo] = {}
        self.doors: dict[str, DoorMechanism] = {}
        self.robot = None
        self.gripper_links: set[int] = set()  # links whose touch presses a button
        self.observers: list[Callable[[World], None]] = []
        self._build()

    # --- building -------------------------------------------------------------------------------------

    def _add(self, name, body, kind, types=()):
        self.bodies[name] = body
        self.info[body] = BodyInfo(name, kind, tuple(types))
        return body

    def _build(self):
        b = self.bullet
        plane = b.createCollisionShape(b.GEOM_PLANE)
        floor = b.createMultiBody(0, plane)
        b.changeDynamics(floor, -1, lateralFriction=0.8)
        self._add("floor", floor, "floor")
        buttons = {d.button for d in self.map.doors.values() if d.button}
        for obj in self.map.objects.values():
            if obj.pose is None or obj.size is None:
                continue
            if obj.is_a(*FLOOR_TYPES):
                self._floor_patch(obj)
                continue
            if obj.is_a(*IGNORED_TYPES):
                continue
            if any(s <= 0 for s in obj.size):
                continue
            door = self.map.doors.get(obj.name)
            if door is not None and door.button:
                self._door(obj, door)
            elif obj.manipulable:
                self._dynamic(obj)
            else:
                self._static(obj, "button" if obj.name in buttons else "static")
        for door in self.doors.values():
            if door.button and door.button not in self.bodies:
                raise SemanticMapError(
                    f"{self.map.source}: door {door.name} is opened by {door.button}, "
                    "which has no pose or size in the map"
                )
            door.button_body = self.bodies.get(door.button)

    def _colour(self, obj: MapObject):
        for t in obj.types:
            if t.lower() in COLOURS:
                return COLOURS[t.lower()]
            if "wall" in t.lower():
                return COLOURS["wall"]
        return FURNITURE_COLOUR

    def _box_shapes(self, obj, colour, collide=True):
        half = [s / 2 for s in obj.size]
        col = self.bullet.createCollisionShape(self.bullet.GEOM_BOX, halfExtents=half) if collide else -1
        vis = self.bullet.createVisualShape(self.bullet.GEOM_BOX, halfExtents=half, rgbaColor=colour)
        return col, vis

    def _floor_patch(self, obj):
        w, d, _ = obj.size
        vis = self.bullet.createVisualShape(
            self.bullet.GEOM_BOX, halfExtents=[w / 2, d / 2, 0.002], rgbaColor=self._colour(obj)
        )
        x, y, _ = obj.pose.position
        body = self.bullet.createMultiBody(0, -1, vis, [x, y, -0.002], obj.pose.orientation)
        self._add(obj.name, body, "floor", obj.types)

    def _static(self, obj, kind):
        col, vis = self._box_shapes(obj, self._colour(obj))
        body = self.bullet.createMultiBody(0, col, vis, obj.pose.position, obj.pose.orientation)
        self._add(obj.name, body, kind, obj.types)

    def _dynamic(self, obj):
        b = self.bullet
        w, d, h = obj.size
        colour = self._colour(obj)
        if abs(w - d) < 1e-6:  # round things: cans, cups, bottles
            col = b.createCollisionShape(b.GEOM_CYLINDER, radius=w / 2, height=h)
            vis = b.createVisualShape(b.GEOM_CYLINDER, radius=w / 2, length=h, rgbaColor=colour)
        else:
            col, vis = self._box_shapes(obj, colour)
        mass = max(0.05, min(2.0, 1000 * w * d * h * 0.7))
        x, y, z = obj.pose.position
        body = b.createMultiBody(mass, col, vis, [x, y, z + 0.002], obj.pose.orientation)
        b.changeDynamics(body, -1, lateralFriction=0.9, rollingFriction=0.001, spinningFriction=0.001)
        self._add(obj.name, body, "dynamic", obj.types)

    def _door(self, obj, door):
        col, vis = self._box_shapes(obj, self._colour(obj))
        body = self.bullet.createMultiBody(0, col, vis, obj.pose.position, obj.pose.orientation)
        self._add(obj.name, body, "door", obj.types)
        rot = obj.pose.matrix()[:3, :3]
        axis_index = int(np.argmax(obj.size[:2]))
        axis = rot[:, axis_index]
        closed = np.array(obj.pose.position)
        # Slide into the wall that continues the door's long axis (a pocket door); else towards -axis.
        direction = -axis
        best = math.inf
        for other in self.map.objects.values():
            if other.pose is None or other.name == obj.name or not any("wall" in t.lower() for t in other.types):
                continue
            rel = np.array(other.pose.position) - closed
            along = float(rel @ axis)
            off = float(np.linalg.norm(rel[:2] - along * axis[:2]))
            if off < 0.3 and abs(along) < best:
                best, direction = abs(along), (axis if along > 0 else -axis)
        opened = closed + direction * obj.size[axis_index]
        self.doors[obj.name] = DoorMechanism(
            obj.name, body, door.button, None, closed, opened, obj.pose.orientation, door.stays_open_for
        )
        if door.initially_open:
            self.doors[obj.name].opening = 1.0
            self.bullet.resetBasePositionAndOrientation(body, opened.tolist(), obj.pose.orientation)

    # --- running -------------------------------------------------------------------------------------

    def attach_robot(self, robot, start: Pose | None):
        """Make ``robot`` part of the world, its base at ``start`` (a region's pose)."""
        self.robot = robot
        self._add(robot.platform.name, robot.body, "robot")
        if start is not None:
            x, y, _ = start.position
            robot.set_joints({"base_x_joint": x, "base_y_joint": y, "base_yaw_joint": start.yaw}, reset=True)
        self.gripper_links = set()
        for arm in robot.platform.arms:
            self.gripper_links |= robot.links_of(arm.gripper_links)

    def step(self, n: int = 1):
        b = self.bullet
        movers = [i for i, info in self.info.items() if info.kind in ("robot", "dynamic")]
        for _ in range(n):
            for door in self.doors.values():
                door.update(b, self.time, self.dt, movers)
            b.stepSimulation()
            self.time += self.dt
            self.steps += 1
            if self.robot is not None:
                for door in self.doors.values():
                    if door.button_body is None:
                        continue
                    touched = self._touched(door.button_body)
                    if touched and not door.touching:  # a touch begins: one press, however long it lasts
                        door.press(self.time)
                    door.touching = touched
            for observer in self.observers:
                observer(self)

    def _touched(self, button: int) -> bool:
        for c in self.bullet.getClosestPoints(self.robot.body, button, 0.004):
            if c[3] in self.gripper_links:
                return True
        return False

    def object_pose(self, name: str) -> Pose:
        pos, orn = self.bullet.getBasePositionAndOrientation(self.bodies[name])
        return Pose(tuple(pos), tuple(orn))

    def close(self):
        try:
            self.bullet.disconnect()
        except Exception:  # already gone
            pass
