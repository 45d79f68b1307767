"""What an executor observed of the world at a moment of a run: where the robot is, what it holds, where
the objects stand and what the doors do, with their clocks. The simulator fills it in when a step fails
(``simulator.execution``), a robot's execution report may carry one too; the deliberation layer turns it
into the initial state of a new plan (:mod:`planner.deliberation.replanning`).

Plain data with ``to_dict``/``from_dict`` (JSON), so it crosses process and storage boundaries; every
name is a plan symbol (the lower-cased local names the planner uses)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .errors import DeliberationError

Pose = tuple[float, float, float, float, float, float, float]  # x, y, z, qx, qy, qz, qw


class ObservedStateError(DeliberationError):
    """An observed state that cannot be read (a wrong shape, a time that is not a finite number)."""


@dataclass(frozen=True)
class ObservedObject:
    pose: Pose
    on: str | None = None  # the map object it rests on, if any (None: held, on the floor, fallen)


@dataclass(frozen=True)
class ObservedDoor:
    state: str  # "open" | "closed" | "moving"
    stays_open_for: float
    pressed_at: float | None = None  # simulated time of the last press of its button
    open_until: float | None = None  # when it starts closing (pressed_at + stays_open_for), if pressed

    def open_at(self, t: float) -> bool:
        """Whether the door is (or is still being) held open at time ``t``: open now and not yet closing."""
        if self.open_until is not None:
            return self.state != "closed" and t < self.open_until
        return self.state == "open"


@dataclass(frozen=True)
class ObservedState:
    robot: str
    region: str | None  # None: between regions
    time: float  # simulated seconds since the run began
    last_region: str | None = None  # the region it was last in (where a drive that stopped began)
    holding: dict[str, str] = field(default_factory=dict)  # arm -> object
    grippers: dict[str, str] = field(default_factory=dict)  # arm -> object-state-open | object-state-closed
    parked: tuple[str, ...] = ()  # arms in their parking configuration
    on_tray: tuple[str, ...] = ()
    tray: str | None = None
    tray_configuration: str | None = None
    objects: dict[str, ObservedObject] = field(default_factory=dict)
    doors: dict[str, ObservedDoor] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "robot": self.robot,
            "region": self.region,
            "last_region": self.last_region,
            "time": round(self.time, 3),
            "holding": dict(self.holding),
            "grippers": dict(self.grippers),
            "parked": list(self.parked),
            "on_tray": list(self.on_tray),
            "tray": self.tray,
            "tray_configuration": self.tray_configuration,
            "objects": {
                name: {"pose": [round(c, 4) for c in o.pose], "on": o.on} for name, o in sorted(self.objects.items())
            },
            "doors": {
                name: {
                    "state": d.state,
                    "stays_open_for": d.stays_open_for,
                    "pressed_at": None if d.pressed_at is None else round(d.pressed_at, 3),
                    "open_until": None if d.open_until is None else round(d.open_until, 3),
                }
                for name, d in sorted(self.doors.items())
            },
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ObservedState:
        """The inverse of :meth:`to_dict`; a wrong shape is an :class:`ObservedStateError` naming the field."""
        try:
            objects = {
                str(k): ObservedObject(_pose(v["pose"], f"objects.{k}.pose"), _opt_str(v.get("on")))
                for k, v in dict(data.get("objects") or {}).items()
            }
            doors = {
                str(k): ObservedDoor(
                    str(v["state"]),
                    _number(v["stays_open_for"], f"doors.{k}.stays_open_for"),
                    _opt_number(v.get("pressed_at"), f"doors.{k}.pressed_at"),
                    _opt_number(v.get("open_until"), f"doors.{k}.open_until"),
                )
                for k, v in dict(data.get("doors") or {}).items()
            }
            return cls(
                robot=str(data["robot"]),
                region=_opt_str(data.get("region")),
                time=_number(data.get("time", 0.0), "time"),
                last_region=_opt_str(data.get("last_region")),
                holding={str(a): str(o) for a, o in dict(data.get("holding") or {}).items()},
                grippers={str(a): str(s) for a, s in dict(data.get("grippers") or {}).items()},
                parked=tuple(str(a) for a in data.get("parked") or ()),
                on_tray=tuple(str(o) for o in data.get("on_tray") or ()),
                tray=_opt_str(data.get("tray")),
                tray_configuration=_opt_str(data.get("tray_configuration")),
                objects=objects,
                doors=doors,
            )
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ObservedStateError(f"observed state: cannot read it ({type(exc).__name__}: {exc})") from None


def _opt_str(v: Any) -> str | None:
    return None if v is None else str(v)


def _number(v: Any, where: str) -> float:
    number = float(v)
    if not math.isfinite(number):
        raise ObservedStateError(f"observed state: {where} = {v!r}, not a finite number")
    return number


def _opt_number(v: Any, where: str) -> float | None:
    return None if v is None else _number(v, where)


def _pose(v: Any, where: str) -> Pose:
    values = [_number(c, where) for c in v]
    if len(values) != 7:
        raise ObservedStateError(f"observed state: {where} has {len(values)} numbers, not 7 (x y z qx qy qz qw)")
    x, y, z, qx, qy, qz, qw = values
    return x, y, z, qx, qy, qz, qw
