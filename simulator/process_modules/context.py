"""What every process module works on: the world, the robot, who holds what, and the motion primitives
(joint-space moves at the joint's speed, waiting on simulated time) that the modules are made of."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ..bullet import BulletClient
from ..errors import SemanticMapError
from ..geometry import FloatArray, Pose
from ..navigation import OccupancyGrid
from ..platforms import ArmSpec, Platform
from ..robot import Robot
from ..semantic_map import Size
from ..world import World


class StepFailure(Exception):
    """A process module could not do what the step asks; the message is the reason a person reads."""


@dataclass
class Holding:
    object: str
    constraint: int
    tool_to_object: tuple[tuple[float, ...], tuple[float, ...]]  # the object's pose in the grasp point's frame
    drop: float = 0.0  # how far the object's centre hangs below the grasp point (world z), at grasp time

    def tool_for(self, centre: npt.ArrayLike) -> FloatArray:
        """Where the grasp point goes so that the held object's centre ends up at ``centre``."""
        tool: FloatArray = np.asarray(centre, dtype=float) + np.array([0.0, 0.0, self.drop])
        return tool


@dataclass
class ExecutionContext:
    world: World
    robot: Robot
    holding: dict[str, Holding] = field(default_factory=dict)  # arm symbol -> what it holds
    on_tray: set[str] = field(default_factory=set)
    region: str | None = None
    deadline_wall: float | None = None  # time.monotonic() after which a run gives up
    nav_grids: tuple[OccupancyGrid, OccupancyGrid] | None = None  # (grown by the base's radius, bare)

    @property
    def platform(self) -> Platform:
        return self.robot.platform

    @property
    def bullet(self) -> BulletClient:
        return self.world.bullet

    # --- symbols ------------------------------------------------------------------------------------

    def arm(self, symbol: str) -> ArmSpec:
        try:
            return self.platform.arm(symbol)
        except KeyError:
            arms = ", ".join(a.symbol for a in self.platform.arms)
            raise StepFailure(f"{self.platform.name} has no arm {symbol!r} (its arms: {arms})") from None

    def body_of(self, name: str) -> int:
        body = self.world.bodies.get(name)
        if body is None:
            raise StepFailure(f"there is no object {name!r} in the world built from {self.world.map.source}")
        return body

    def placed(self, name: str) -> tuple[Pose, Size]:
        """Pose and size the map gives an object of the world."""
        try:
            return self.world.map.object(name).placed()
        except SemanticMapError as exc:
            raise StepFailure(str(exc)) from None

    def holder_of(self, obj: str) -> str | None:
        for arm, held in self.holding.items():
            if held.object == obj:
                return arm
        return None

    # --- time -----------------------------------------------------------------------------------------

    def wait(self, seconds: float) -> None:
        self.world.step(max(1, int(round(seconds / self.world.dt))))

    def check_wall_deadline(self) -> None:
        if self.deadline_wall is not None and time.monotonic() > self.deadline_wall:
            raise StepFailure("the run exceeded its wall-clock time limit")

    # --- joint motion -------------------------------------------------------------------------------

    def move_joints(
        self, targets: dict[str, float], *, speed: float = 1.0, tolerance: float | None = None, settle: float = 1.0
    ) -> bool:
        """Interpolate the joint targets at ``speed`` rad/s (m/s for prismatic), then give the joints up
        to ``settle`` simulated seconds to arrive; returns False if they did not get there (blocked)."""
        if tolerance is None:
            tolerance = self.platform.joint_tolerance
        names = list(targets)
        start = np.array(self.robot.positions(names))
        goal = np.array([targets[n] for n in names])
        distance = float(np.max(np.abs(goal - start))) if names else 0.0
        duration = max(distance / speed, self.world.dt)
        steps = int(math.ceil(duration / self.world.dt))
        for k in range(1, steps + 1):
            s = k / steps
            s = s * s * (3 - 2 * s)  # smooth start and stop
            self.robot.set_joints(dict(zip(names, start + (goal - start) * s)))
            self.world.step()
        self.check_wall_deadline()
        # Then the joints get ``settle`` seconds to arrive, and longer (up to three times that) while they
        # are still closing in: a heavy arm whose motors are at their effort limit lags behind the
        # interpolation without being blocked. Blocked is not getting closer.
        check_every = 6  # physics steps between looks at the joints
        looks = int(round(settle / (check_every * self.world.dt)))
        window = max(1, int(round(0.25 / (check_every * self.world.dt))))
        error = self._error(names, goal)
        before = error
        for look in range(3 * looks):
            if error <= tolerance:
                return True
            if look >= looks and look % window == 0:
                if before - error < 0.1 * tolerance:
                    return False
                before = error
            self.world.step(check_every)
            error = self._error(names, goal)
        return error <= tolerance

    def _error(self, names: list[str], goal: FloatArray) -> float:
        return float(np.max(np.abs(np.array(self.robot.positions(names)) - goal))) if names else 0.0

    def set_fingers(self, arm: ArmSpec, opening: float, *, wait: float = 0.4) -> None:
        self.robot.set_joints({f: opening for f in arm.finger_joints}, max_velocity=self.platform.finger_speed)
        self.wait(wait)

    def tool_frame(self, arm: ArmSpec) -> tuple[FloatArray, FloatArray]:
        """Position and rotation matrix of the arm's grasp point."""
        return self.robot.tool_pose(arm)
