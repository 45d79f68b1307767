"""Records the poses of all bodies (every link of the robot) over simulated time, and streams them to a
frame callback at its own rate. A recording also keeps what each node looks like (its visual shapes), so
that ``simulator.replay`` can rebuild the scene for meshcat without PyBullet."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path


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


@dataclass
class Recording:
    nodes: list[Node]
    times: list[float] = field(default_factory=list)
    frames: list[dict[str, tuple]] = field(default_factory=list)  # node -> (x, y, z, qx, qy, qz, qw)
    rate: float = 10.0

    @property
    def duration(self) -> float:
        return self.times[-1] if self.times else 0.0


_GEOM = {2: "sphere", 3: "box", 4: "cylinder", 5: "mesh", 7: "capsule"}


def _shapes(bullet, body: int) -> dict[int, list[VisualShape]]:
    out: dict[int, list[VisualShape]] = {}
    for v in bullet.getVisualShapeData(body):
        link, geom, dims, mesh, pos, orn, rgba = v[1], v[2], v[3], v[4], v[5], v[6], v[7]
        kind = _GEOM.get(geom)
        if kind is None:
            continue
        mesh_name = mesh.decode(errors="replace") if isinstance(mesh, bytes) else mesh
        if kind == "mesh" and (not mesh_name or not Path(mesh_name).is_file()):
            continue
        if kind == "sphere":
            dims = (dims[0],)
        elif kind in ("cylinder", "capsule"):
            dims = (dims[0], dims[1])
        out.setdefault(link, []).append(
            VisualShape(
                kind,
                tuple(float(d) for d in dims),
                tuple(rgba),
                tuple(pos),
                tuple(orn),
                mesh_name if kind == "mesh" else None,
            )
        )
    return out


def scene_nodes(world) -> tuple[list[Node], list[tuple[str, int, int]]]:
    """The nodes of the scene and, per node, (name, body, link) to read its pose from."""
    nodes, sources = [], []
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
    return nodes, sources


class PoseSampler:
    """A world observer that samples every node's pose at ``rate`` Hz of simulated time: a link's URDF
    frame (which its visual shapes are relative to), a single body's base frame."""

    def __init__(self, world, rate: float, sink: Callable[[float, dict], None]):
        self.rate = rate
        self.sink = sink
        _, self.sources = scene_nodes(world)
        self.next_time = 0.0

    def __call__(self, world):
        if world.time + 1e-9 < self.next_time:
            return
        self.next_time += 1.0 / self.rate
        b = world.bullet
        poses = {}
        for name, body, link in self.sources:
            if link < 0:
                p, q = b.getBasePositionAndOrientation(body)
            else:
                s = b.getLinkState(body, link)
                p, q = s[4], s[5]
            poses[name] = (*p, *q)
        self.sink(world.time, poses)


def snapshot(world) -> Recording:
    """The scene as it is now: its nodes and one frame of their poses (what a live viewer starts from)."""
    recorder = Recorder(world)
    recorder.sampler(world)
    return recorder.recording


class Recorder:
    def __init__(self, world, rate: float = 10.0):
        nodes, _ = scene_nodes(world)
        self.recording = Recording(nodes, rate=rate)
        self.sampler = PoseSampler(world, rate, self._keep)

    def _keep(self, t, poses):
        self.recording.times.append(round(t, 4))
        self.recording.frames.append(poses)

    def __call__(self, world):
        self.sampler(world)


class FrameStreamer:
    """Delivers ``{"time": t, "poses": {node: [x, y, z, qx, qy, qz, qw]}}`` to a callback at ``rate`` Hz."""

    def __init__(self, world, callback: Callable[[dict], None], rate: float):
        self.callback = callback
        self.sampler = PoseSampler(world, rate, self._send)

    def _send(self, t, poses):
        self.callback({"time": round(t, 4), "poses": {k: [round(v, 5) for v in p] for k, p in poses.items()}})

    def __call__(self, world):
        self.sampler(world)
