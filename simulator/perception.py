"""Passive perception: while the robot works, every object inside its camera's view cone with a clear
line of sight (a ray test hits the object itself first) is published as a detection. A door is seen
where its leaf is (the jointed body's base stays at the closed pose while the leaf slides)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .geometry import Pose

if TYPE_CHECKING:
    from .robot import Robot
    from .world import BodyInfo, World


@dataclass(frozen=True)
class Detection:
    object: str
    type: str
    pose: Pose
    time: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "object": self.object,
            "type": self.type,
            "position": list(self.pose.position),
            "orientation": list(self.pose.orientation),
            "time": round(self.time, 3),
        }


class PassivePerception:
    """A world observer: every ``period`` simulated seconds, look through the camera link."""

    def __init__(
        self,
        robot: Robot,
        callback: Callable[[Detection], None] | None = None,
        *,
        period: float = 0.5,
        half_angle: float = math.radians(30),
        max_range: float = 5.0,
    ) -> None:
        self.robot = robot
        self.callback = callback
        self.period = period
        self.cos_half = math.cos(half_angle)
        self.max_range = max_range
        self.next_time = 0.0
        self.detections: list[Detection] = []
        self._candidates: list[tuple[int, BodyInfo]] | None = None
        self._fixed: dict[int, tuple[Sequence[float], Sequence[float]]] = {}

    def __call__(self, world: World) -> None:
        if world.time + 1e-9 < self.next_time:
            return
        self.next_time = world.time + self.period
        b = world.bullet
        eye, rot = self.robot.link_pose(self.robot.platform.camera_link)
        axis = rot[:, 0]
        if self._candidates is None:
            self._candidates = [
                (body, info)
                for body in world.kinds("dynamic", "static", "button", "door")
                for info in (world.info[body],)
                if not any("wall" in t.lower() for t in info.types)
            ]
            self._fixed = {  # furniture and buttons never move: their poses are read once
                body: b.getBasePositionAndOrientation(body)
                for body, info in self._candidates
                if info.kind in ("static", "button")
            }
        if not self._candidates:
            return
        poses = [self._fixed.get(body) or _pose_of(world, body, info) for body, info in self._candidates]
        rays = np.array([p for p, _ in poses], dtype=float) - eye
        dist = np.linalg.norm(rays, axis=1)
        seen = (dist >= 1e-6) & (dist <= self.max_range)
        seen &= rays @ axis >= self.cos_half * np.where(seen, dist, 1.0)
        visible = [(body, info, *poses[k]) for k, (body, info) in enumerate(self._candidates) if seen[k]]
        if not visible:
            return
        hits = b.rayTestBatch([eye.tolist()] * len(visible), [list(v[2]) for v in visible])
        for (body, info, pos, orn), hit in zip(visible, hits):
            if hit[0] != body:
                continue
            (x, y, z), (qx, qy, qz, qw) = pos, orn
            d = Detection(
                info.name, info.types[0] if info.types else "Thing", Pose((x, y, z), (qx, qy, qz, qw)), world.time
            )
            self.detections.append(d)
            if self.callback is not None:
                self.callback(d)


def _pose_of(world: World, body: int, info: BodyInfo) -> tuple[Sequence[float], Sequence[float]]:
    """Where a body is now: a door's leaf (its link on the prismatic joint), else the body's base."""
    door = world.doors.get(info.name) if info.kind == "door" else None
    if door is not None and door.body == body:
        state = world.bullet.getLinkState(body, door.joint)
        return tuple(state[4]), tuple(state[5])
    position, orientation = world.bullet.getBasePositionAndOrientation(body)
    return tuple(position), tuple(orientation)
