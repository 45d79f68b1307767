"""Records the poses of all bodies (every link of the robot) over simulated time, and streams them to a
frame callback at its own rate. A recording also keeps what each node looks like (its visual shapes), so
that ``simulator.replay`` can rebuild the scene for meshcat without PyBullet, and, for a replay people
can read, each door's state over time ("closed", "opening", "open until t=90 s", "closing") and where
the robot's grippers touch something (objects, buttons, furniture) at each frame."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, NotRequired, Protocol, TypedDict

from .bullet import BulletClient

if TYPE_CHECKING:
    from .world import DoorMechanism, World

NodePose = tuple[float, float, float, float, float, float, float]
"""A node's frame in the world: x, y, z, qx, qy, qz, qw."""


class LiveFrame(TypedDict):
    """What a frame callback receives: simulated time and each node's pose, rounded for the wire; each
    door's state, label and colour (``{"door1": ["open", "open until t=75 s", "3fb950"]}``) and where the grippers touch
    something (``[[x, y, z], ...]``), for a live view that shows them as the replay does."""

    time: float
    poses: dict[str, list[float]]
    doors: NotRequired[dict[str, list[str]]]
    contacts: NotRequired[list[list[float]]]


@dataclass(frozen=True)
class VisualShape:
    kind: str  # "box" | "sphere" | "cylinder" | "capsule" | "mesh"
    dimensions: tuple[float, ...]  # box: full extents; sphere: (r,); cylinder/capsule: (length, r); mesh: scale
    colour: tuple[float, float, float, float]
    position: tuple[float, float, float]  # in the node's frame
    orientation: tuple[float, float, float, float]
    mesh: str | None = None


@dataclass(frozen=True)
class Node:
    name: str  # "coke1", "amigo/hand_left"
    shapes: tuple[VisualShape, ...]


@dataclass(frozen=True)
class StepMark:
    """One plan step on the recording's time line: when it ran (simulated seconds) and how it ended."""

    number: int  # 1-based
    total: int  # steps in the plan (run or not)
    step: tuple[str, ...]  # ("!press-button", "amigo-arm-left", "button1")
    started_at: float
    ended_at: float
    outcome: str  # "done" | "failed"


Point = tuple[float, float, float]


@dataclass(frozen=True)
class DoorChange:
    """A door's state from ``time`` on: ``state`` is "closed", "opening", "open" or "closing"; ``label``
    what a person reads ("open until t=90 s")."""

    time: float
    state: str
    label: str


DOOR_COLOURS = {"closed": 0x8C5A33, "opening": 0xF0B429, "open": 0x3FB950, "closing": 0xE8743B}
"""The colour a door's leaf is shown in, by state (replays and the live view)."""
MAX_CONTACTS = 8  # contact points kept per frame (the replay shows as many markers)
CONTACT_GRID = 0.01  # m: contact points closer than this count as one
CONTACT_KINDS = frozenset({"dynamic", "button", "door", "static"})
"""What a gripper's touch is recorded on: objects, buttons, doors and furniture (not the floor, not the
robot itself)."""


def door_state(door: DoorMechanism, t: float) -> DoorChange:
    """The door's state at simulated time ``t`` as the replay shows it."""
    until = door.pressed_at + door.stays_open_for if door.pressed_at is not None else None
    wants_open = until is not None and t < until
    if door.opening >= 1.0:
        state, label = "open", f"open until t={until:.0f} s" if wants_open and until is not None else "open"
    elif door.opening <= 0.0 and not wants_open:
        state, label = "closed", "closed"
    else:
        state = label = "opening" if wants_open else "closing"
    return DoorChange(round(t, 4), state, label)


def gripper_contacts(world: World) -> tuple[Point, ...]:
    """Where the robot's gripper links touch something of ``CONTACT_KINDS`` now (the points on the
    gripper), one point per centimetre cell, at most ``MAX_CONTACTS``."""
    robot = world.robot
    if robot is None or not world.gripper_links:
        return ()
    info, links = world.info, world.gripper_links
    seen: dict[tuple[int, int, int], Point] = {}
    for c in world.bullet.getContactPoints(robot.body):
        other = c[2]
        if c[3] not in links or other == robot.body or other not in info or info[other].kind not in CONTACT_KINDS:
            continue
        x, y, z = (float(v) for v in c[5])
        cell = (round(x / CONTACT_GRID), round(y / CONTACT_GRID), round(z / CONTACT_GRID))
        seen.setdefault(cell, (round(x, 3), round(y, 3), round(z, 3)))
        if len(seen) >= MAX_CONTACTS:
            break
    return tuple(seen[k] for k in sorted(seen))


@dataclass
class Recording:
    nodes: list[Node]
    times: list[float] = field(default_factory=list)
    frames: list[dict[str, NodePose]] = field(default_factory=list)
    rate: float = 10.0
    steps: list[StepMark] = field(default_factory=list)  # the plan's steps, for captions and a time line
    doors: dict[str, list[DoorChange]] = field(default_factory=dict)  # door -> its state's changes, in time
    contacts: list[tuple[Point, ...]] = field(default_factory=list)  # per frame: where the grippers touch

    @property
    def duration(self) -> float:
        return self.times[-1] if self.times else 0.0


FIXED_KINDS = frozenset({"static", "button", "floor", "part"})
"""Kinds of world bodies that never move (``World.info``)."""

_GEOM = {2: "sphere", 3: "box", 4: "cylinder", 5: "mesh", 7: "capsule"}


def _shapes(bullet: BulletClient, body: int) -> dict[int, list[VisualShape]]:
    out: dict[int, list[VisualShape]] = {}
    for v in bullet.getVisualShapeData(body):
        link, geom, dims, mesh, pos, orn, rgba = v[1], v[2], v[3], v[4], v[5], v[6], v[7]
        kind = _GEOM.get(geom)
        if kind is None:
            continue
        mesh_name = mesh.decode(errors="replace") if isinstance(mesh, bytes) else str(mesh)
        if kind == "mesh" and (not mesh_name or not Path(mesh_name).is_file()):
            continue
        if kind == "sphere":
            dims = (dims[0],)
        elif kind in ("cylinder", "capsule"):
            dims = (dims[0], dims[1])
        r, g, b, a = (float(c) for c in rgba)
        x, y, z = (float(c) for c in pos)
        qx, qy, qz, qw = (float(c) for c in orn)
        out.setdefault(link, []).append(
            VisualShape(
                kind,
                tuple(float(d) for d in dims),
                (r, g, b, a),
                (x, y, z),
                (qx, qy, qz, qw),
                mesh_name if kind == "mesh" else None,
            )
        )
    return out


def _joint_index(bullet: BulletClient, body: int, name: str) -> int | None:
    for j in range(bullet.getNumJoints(body)):
        if bullet.getJointInfo(body, j)[1].decode() == name:
            return j
    return None


def scene_nodes(world: World) -> tuple[list[Node], list[tuple[str, int, int]]]:
    """The nodes of the scene and, per node, (name, body, link) to read its pose from."""
    nodes: list[Node] = []
    sources: list[tuple[str, int, int]] = []
    for body, info in world.info.items():
        shapes = _shapes(world.bullet, body)
        if info.kind == "robot":
            if -1 not in shapes:  # a real URDF on planar joints: the frame the base joints move, as "base"
                yaw = _joint_index(world.bullet, body, "base_yaw_joint")
                if yaw is not None:
                    nodes.append(Node(f"{info.name}/base", ()))
                    sources.append((f"{info.name}/base", body, yaw))
            for link, vs in shapes.items():
                link_name = "base" if link < 0 else world.bullet.getJointInfo(body, link)[12].decode()
                name = f"{info.name}/{link_name}"
                nodes.append(Node(name, tuple(vs)))
                sources.append((name, body, link))
        elif -1 in shapes:
            nodes.append(Node(info.name, tuple(shapes[-1])))
            sources.append((info.name, body, -1))
        elif len(shapes) == 1:  # a jointed body shown by its one moving link (a door's leaf)
            ((link, vs),) = shapes.items()
            nodes.append(Node(info.name, tuple(vs)))
            sources.append((info.name, body, link))
    return nodes, sources


class PoseSampler:
    """A world observer that samples every node's pose at ``rate`` Hz of simulated time: a link's URDF
    frame (which its visual shapes are relative to), a single body's base frame."""

    def __init__(self, world: World, rate: float, sink: Callable[[float, dict[str, NodePose]], None]) -> None:
        self.rate = rate
        self.sink = sink
        _, self.sources = scene_nodes(world)
        self.next_time = 0.0
        # Floors, furniture and buttons never move: their poses are read once, not at every frame.
        self._fixed: dict[str, NodePose] = {}
        for name, body, link in self.sources:
            if link < 0 and world.info[body].kind in FIXED_KINDS:
                self._fixed[name] = _node_pose(*world.bullet.getBasePositionAndOrientation(body))
        self._moving = [source for source in self.sources if source[0] not in self._fixed]

    def __call__(self, world: World) -> None:
        if world.time + 1e-9 < self.next_time:
            return
        self.next_time += 1.0 / self.rate
        b = world.bullet
        poses = dict(self._fixed)
        for name, body, link in self._moving:
            if link < 0:
                p, q = b.getBasePositionAndOrientation(body)
            else:
                s = b.getLinkState(body, link)
                p, q = s[4], s[5]
            poses[name] = _node_pose(p, q)
        self.sink(world.time, poses)


def _node_pose(p: Sequence[float], q: Sequence[float]) -> NodePose:
    return (float(p[0]), float(p[1]), float(p[2]), float(q[0]), float(q[1]), float(q[2]), float(q[3]))


def snapshot(world: World) -> Recording:
    """The scene as it is now: its nodes and one frame of their poses (what a live viewer starts from)."""
    recorder = Recorder(world)
    recorder.sampler(world)
    return recorder.recording


class Recorder:
    """A world observer that keeps every sampled frame in a :class:`Recording`."""

    def __init__(self, world: World, rate: float = 10.0) -> None:
        nodes, _ = scene_nodes(world)
        self.recording = Recording(nodes, rate=rate)
        self.sampler = PoseSampler(world, rate, self._keep)

    def _keep(self, t: float, poses: dict[str, NodePose]) -> None:
        self.recording.times.append(round(t, 4))
        self.recording.frames.append(poses)

    def __call__(self, world: World) -> None:
        frames = len(self.recording.frames)
        self.sampler(world)
        if len(self.recording.frames) > frames:  # a frame was taken: the doors and contacts with it
            self._annotate(world)

    def _annotate(self, world: World) -> None:
        rec = self.recording
        t = rec.times[-1]
        for door in world.doors.values():
            changes = rec.doors.setdefault(door.name, [])
            now = door_state(door, world.time)
            if not changes or (changes[-1].state, changes[-1].label) != (now.state, now.label):
                changes.append(DoorChange(t, now.state, now.label))
        rec.contacts.append(gripper_contacts(world))


class FrameStreamer:
    """Delivers ``{"time": t, "poses": {node: [x, y, z, qx, qy, qz, qw]}}`` to a callback at ``rate`` Hz."""

    def __init__(self, world: World, callback: Callable[[LiveFrame], None], rate: float) -> None:
        self.callback = callback
        self.world = world
        self.sampler = PoseSampler(world, rate, self._send)

    def _send(self, t: float, poses: dict[str, NodePose]) -> None:
        frame: LiveFrame = {"time": round(t, 4), "poses": {k: [round(v, 5) for v in p] for k, p in poses.items()}}
        world = self.world
        if world.doors:
            frame["doors"] = {
                d.name: [state.state, state.label, f"{DOOR_COLOURS[state.state]:06x}"]
                for d in world.doors.values()
                for state in (door_state(d, t),)
            }
        frame["contacts"] = [list(p) for p in gripper_contacts(world)]
        self.callback(frame)

    def __call__(self, world: World) -> None:
        self.world = world
        self.sampler(world)


class _StepLike(Protocol):
    @property
    def step(self) -> tuple[str, ...]: ...
    @property
    def outcome(self) -> str: ...
    @property
    def sim_time(self) -> float: ...
    @property
    def started_at(self) -> float: ...


def step_marks(reports: Sequence[_StepLike], total: int) -> list[StepMark]:
    """The time line of a run's step reports (``execution.StepReport``); ``total``: the plan's steps,
    including those not run after a failure."""
    total = max(total, len(reports))
    return [
        StepMark(k, total, tuple(r.step), round(r.started_at, 3), round(r.started_at + r.sim_time, 3), r.outcome)
        for k, r in enumerate(reports, 1)
    ]
