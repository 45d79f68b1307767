"""Records the poses of all bodies (every link of the robot) over simulated time, and streams them to a
frame callback at its own rate. A recording also keeps what each node looks like (its visual shapes), so
that ``simulator.replay`` can rebuild the scene for meshcat without PyBullet."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Protocol, TypedDict

from .bullet import BulletClient

if TYPE_CHECKING:
    from .world import World

NodePose = tuple[float, float, float, float, float, float, float]
"""A node's frame in the world: x, y, z, qx, qy, qz, qw."""


class LiveFrame(TypedDict):
    """What a frame callback receives: simulated time and each node's pose, rounded for the wire."""

    time: float
    poses: dict[str, list[float]]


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


@dataclass
class Recording:
    nodes: list[Node]
    times: list[float] = field(default_factory=list)
    frames: list[dict[str, NodePose]] = field(default_factory=list)
    rate: float = 10.0
    steps: list[StepMark] = field(default_factory=list)  # the plan's steps, for captions and a time line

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


def scene_nodes(world: World) -> tuple[list[Node], list[tuple[str, int, int]]]:
    """The nodes of the scene and, per node, (name, body, link) to read its pose from."""
    nodes: list[Node] = []
    sources: list[tuple[str, int, int]] = []
    for body, info in world.info.items():
        shapes = _shapes(world.bullet, body)
        if info.kind == "robot":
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
        self.sampler(world)


class FrameStreamer:
    """Delivers ``{"time": t, "poses": {node: [x, y, z, qx, qy, qz, qw]}}`` to a callback at ``rate`` Hz."""

    def __init__(self, world: World, callback: Callable[[LiveFrame], None], rate: float) -> None:
        self.callback = callback
        self.sampler = PoseSampler(world, rate, self._send)

    def _send(self, t: float, poses: dict[str, NodePose]) -> None:
        self.callback({"time": round(t, 4), "poses": {k: [round(v, 5) for v in p] for k, p in poses.items()}})

    def __call__(self, world: World) -> None:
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
