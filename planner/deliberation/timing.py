"""Time-aware planning: durations for the operators, a clock in the planning state, door windows.

SHOP2's way of planning with time (Nau et al. 2003, the multi-timeline preprocessing of PDDL durative
actions): the state holds a number, here ``(clock t)``, and every operator reads it and writes it back
advanced by its duration with ``assign``.  :func:`timed_domain` rewrites each operator of a domain so:

- precondition + ``(clock ?t-start)``, its duration, ``(assign ?t-end (+ ?t-start ?duration))``;
- delete ``(clock ?t-start)``, add ``(clock ?t-end)``;
- an operator that drives the base (``plan:implementsAction core:MovingTheBase``, head
  ``(!op ?robot ?from ?to)``) takes its duration from the state's ``(travel-time ?from ?to ?d)``;
- an operator that presses a door button (``core:PressingAButton``, its precondition binds the door
  with ``(opened-by ?door ?button)``) sets ``(door-open-until ?door t)``: a door pressed at t (the start of
  the press: the touch comes later, so this errs on the safe side) is open until t + its
  ``core:staysOpenFor``.

The annotations (fixtures/annotations/htn-common.owl, ``open-for-passage``) let the base through a door
only when the whole drive ends inside the door's window; so a plan never passes a door after its window:
the planner presses the button again where it can, or finds no plan, and :func:`door_explanation`
says which door and when.

Durations, by precedence: a ``plan:MeasuredDuration`` in the knowledge (``plan:operator``, for a drive
``plan:fromRegion``/``plan:toRegion``, ``plan:seconds``; several are averaged), a ``plan:DurationDefault``
for the robot's platform (``plan:forPlatform``), a common ``plan:DurationDefault``.  A drive without a
measurement is computed from the region poses: the path the simulator's base drives (straight, or
through a door by way of a point ``DOOR_APPROACH`` m before and after it) on a trapezoidal speed profile at
the robot's ``plan:maxBaseSpeed`` and ``plan:maxBaseAcceleration`` (on the robot individual or its class,
as an SRDL would state them; KnowRob's SRDL has no such property, so the defaults below, the project's
simulator's base limits, apply), plus ``DRIVE_SETTLE`` s to come to rest; turning on the spot at
``plan:maxBaseYawRate`` when that takes longer.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from decimal import Decimal
from typing import Any

from rdflib import RDF, Literal, URIRef
from rdflib.term import Node

from planner.owl.names import local_name, symbol
from planner.shop.model import Atom, Domain, Operator
from planner.shop.terms import Term, Var

from .annotations import applies_to
from .errors import TimingError
from .knowledge import Knowledge
from .namespaces import CORE, KNOWROB, PLAN
from .world_state import InitialState

DEFAULT_BASE_SPEED = 0.4  # m/s: the simulator's Platform.max_speed for both stand-in robots
DEFAULT_BASE_ACCELERATION = 0.5  # m/s^2: Platform.acceleration (below mu*g for a drink on the tray)
DEFAULT_YAW_RATE = 0.8  # rad/s: Platform.max_yaw_rate
DRIVE_SETTLE = 0.3  # s: the base settling into the goal pose, measured in the simulator (0.30-0.32 s)
DOOR_APPROACH = 0.9  # m: simulator/process_modules/navigation.py drives through a point this far each side

CLOCK = "clock"
TRAVEL_TIME = "travel-time"
OPEN_UNTIL = "door-open-until"
NEVER_OPENED = -1.0  # a door's open-until before its button was ever pressed

WHICH = ("shortest", "cheapest", "fastest")

_T0, _T1, _D = Var("?t-start"), Var("?t-end"), Var("?step-duration")
_OLD, _WINDOW, _UNTIL = Var("?open-until-before"), Var("?open-window"), Var("?open-until-now")


@dataclass(frozen=True)
class StepTime:
    start: float
    end: float


@dataclass(frozen=True)
class DoorOpening:
    """A press of a door's button: the door is open from ``pressed_at`` until ``open_until``."""

    door: str
    button: str
    step: int  # index into the plan's steps
    pressed_at: float
    open_until: float
    window: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "door": self.door,
            "button": self.button,
            "step": self.step,
            "pressed_at": round(self.pressed_at, 3),
            "open_until": round(self.open_until, 3),
            "window": self.window,
        }


@dataclass(frozen=True)
class DoorPassing:
    """A drive through a door: ``ok`` when it ends inside the door's window."""

    door: str
    step: int
    source: str
    target: str
    start: float
    end: float
    open_until: float | None  # None: the door was never opened

    @property
    def ok(self) -> bool:
        return self.open_until is not None and self.end <= self.open_until + 1e-9


@dataclass(frozen=True)
class Schedule:
    times: tuple[StepTime, ...]
    openings: tuple[DoorOpening, ...]
    passings: tuple[DoorPassing, ...]

    @property
    def duration(self) -> float:
        return self.times[-1].end if self.times else 0.0

    def late(self) -> list[DoorPassing]:
        return [p for p in self.passings if not p.ok]


@dataclass(frozen=True)
class TimingModel:
    """Where each duration comes from and what it is, for one robot in one map."""

    robot: str
    operator_seconds: dict[str, float]
    operator_sources: dict[str, str]
    drives: dict[tuple[str, str], float]
    drive_sources: dict[tuple[str, str], str]
    windows: dict[str, float]  # door -> seconds it stays open after a press
    buttons: dict[str, tuple[str, ...]]  # button -> the doors it opens
    passages: dict[tuple[str, str], str]  # (from, to) -> the door between
    drive_operators: frozenset[str]
    press_operators: frozenset[str]
    base_speed: float
    base_acceleration: float
    yaw_rate: float
    speed_source: str
    measured: int = 0  # how many plan:MeasuredDuration individuals were used
    facts: tuple[Atom, ...] = field(default=())  # what the timed initial state adds

    def step_seconds(self, step: Sequence[Term]) -> float:
        name = str(step[0])
        if name.startswith("!!"):
            return 0.0
        if name in self.drive_operators:
            key = (str(step[2]), str(step[3]))
            if key not in self.drives:
                raise TimingError(f"no travel time for ({' '.join(map(str, step))}): the regions are not connected")
            return self.drives[key]
        if name not in self.operator_seconds:
            raise TimingError(f"no duration for operator {name} (step ({' '.join(map(str, step))}))")
        return self.operator_seconds[name]

    def schedule(self, steps: Iterable[Sequence[Term]]) -> Schedule:
        """The expected start and end of each step, the door openings and the door passings."""
        t = 0.0
        times: list[StepTime] = []
        openings: list[DoorOpening] = []
        passings: list[DoorPassing] = []
        open_until: dict[str, float] = {}
        for i, step in enumerate(steps):
            d = self.step_seconds(step)
            name = str(step[0])
            if name in self.press_operators:
                button = str(step[-1])
                for door in self.buttons.get(button, ()):
                    open_until[door] = t + self.windows[door]
                    openings.append(DoorOpening(door, button, i, t, t + self.windows[door], self.windows[door]))
            if name in self.drive_operators:
                a, b = str(step[2]), str(step[3])
                door_between = self.passages.get((a, b))
                if door_between is not None and door_between in self.windows:  # a door without a button stays as it is
                    passings.append(DoorPassing(door_between, i, a, b, t, t + d, open_until.get(door_between)))
            times.append(StepTime(t, t + d))
            t += d
        return Schedule(tuple(times), tuple(openings), tuple(passings))

    def to_dict(self) -> dict[str, Any]:
        return {
            "base_speed": self.base_speed,
            "base_acceleration": self.base_acceleration,
            "speed_source": self.speed_source,
            "operators": {
                k: {"seconds": v, "source": self.operator_sources[k]} for k, v in self.operator_seconds.items()
            },
            "drives": [
                {"from": a, "to": b, "seconds": round(s, 3), "source": self.drive_sources[(a, b)]}
                for (a, b), s in sorted(self.drives.items())
            ],
            "door_windows": dict(self.windows),
            "measured": self.measured,
        }


# ---------------------------------------------------------------------------- reading the knowledge


def declares_durations(kb: Knowledge) -> bool:
    """Whether the knowledge states any duration: then planning is time-aware unless asked not to be."""
    g = kb.graph
    return any(True for _ in g.subjects(RDF.type, PLAN.DurationDefault)) or any(
        True for _ in g.subjects(RDF.type, PLAN.MeasuredDuration)
    )


def _seconds(kb: Knowledge, node: Node, what: str) -> float:
    value = kb.graph.value(node, PLAN.seconds)
    if value is None:
        raise TimingError(
            f"{what} {node} has no plan:seconds: give it a duration in seconds (an xsd:decimal, e.g. 4.3)"
        )
    py = value.toPython() if isinstance(value, Literal) else value
    if isinstance(py, bool) or not isinstance(py, (int, float, Decimal)):
        raise TimingError(f"{what} {node}: plan:seconds {str(value)!r} is not a number of seconds")
    seconds = float(py)
    if not math.isfinite(seconds) or seconds < 0:
        raise TimingError(f"{what} {node}: plan:seconds is {str(value)}, a duration must be a finite number >= 0")
    return seconds


def _operator_name(kb: Knowledge, node: Node, what: str) -> str:
    name = kb.graph.value(node, PLAN.operator)
    if name is None or not str(name).strip():
        raise TimingError(f'{what} {node} has no plan:operator: name the operator it is the duration of ("!move-to")')
    text = str(name).strip().lower()
    if not text.startswith("!"):
        raise TimingError(f'{what} {node}: plan:operator {str(name)!r} is not an operator name (they start with "!")')
    return text


def _robot_number(kb: Knowledge, robot: URIRef, prop: URIRef, default: float) -> tuple[float, str]:
    for node in (robot, *sorted(kb.types(robot), key=str)):
        value = kb.graph.value(node, prop)
        if value is None:
            continue
        py = value.toPython() if isinstance(value, Literal) else None
        number = float(py) if isinstance(py, (int, float, Decimal)) and not isinstance(py, bool) else math.nan
        if not math.isfinite(number) or number <= 0:
            raise TimingError(f"{node}: {local_name(prop)} {str(value)!r} must be a positive number")
        return number, f"{local_name(prop)} of {local_name(node)}"
    return default, "default"


def _yaw(pose: Sequence[float]) -> float:
    _, _, _, qx, qy, qz, qw = pose
    return math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))


def _drive_time(length: float, turn: float, v: float, a: float, w: float) -> float:
    if length >= v * v / a:
        moving = length / v + v / a
    else:
        moving = 2 * math.sqrt(length / a) if length > 0 else 0.0
    turning = abs(turn) / w
    return max(moving, turning) + DRIVE_SETTLE


def _door_normal(kb: Knowledge, door_iri: URIRef, pose: Sequence[float]) -> tuple[float, float]:
    g = kb.graph
    w, d = g.value(door_iri, KNOWROB.widthOfObject), g.value(door_iri, KNOWROB.depthOfObject)
    yaw = _yaw(pose)
    x_axis, y_axis = (math.cos(yaw), math.sin(yaw)), (-math.sin(yaw), math.cos(yaw))
    try:
        thin_along_x = w is None or d is None or float(str(w)) <= float(str(d))
    except ValueError:
        thin_along_x = True
    return x_axis if thin_along_x else y_axis


def _path_length(
    a: Sequence[float], b: Sequence[float], door: tuple[Sequence[float], tuple[float, float]] | None
) -> float:
    points = [(a[0], a[1])]
    if door is not None:
        (cx, cy, *_), (nx, ny) = door
        side = 1.0 if (a[0] - cx) * nx + (a[1] - cy) * ny > 0 else -1.0
        points += [
            (cx + side * nx * DOOR_APPROACH, cy + side * ny * DOOR_APPROACH),
            (cx - side * nx * DOOR_APPROACH, cy - side * ny * DOOR_APPROACH),
        ]
    points.append((b[0], b[1]))
    return sum(math.dist(p, q) for p, q in zip(points, points[1:]))


def _implements(kb: Knowledge, op: Operator, concept: URIRef) -> bool:
    return op.origin is not None and (URIRef(op.origin), PLAN.implementsAction, concept) in kb.graph


def timing_model(kb: Knowledge, robot: URIRef, state: InitialState, domain: Domain) -> TimingModel:
    """The durations of ``domain``'s operators for ``robot`` and of the drives of the map in ``state``.
    Raises :class:`TimingError` for a duration that is missing, negative or not a number, and for a door
    with a button but no window."""
    g = kb.graph
    facts = state.facts
    # -- declared defaults: the platform's replace the common ones
    common: dict[str, tuple[float, str]] = {}
    platform: dict[str, tuple[float, str]] = {}
    for node in sorted(kb.instances(PLAN.DurationDefault), key=str):
        applies, specific = applies_to(kb, node, robot)
        if not applies:
            continue
        name = _operator_name(kb, node, "plan:DurationDefault")
        (platform if specific else common)[name] = (_seconds(kb, node, "plan:DurationDefault"), f"default {node}")
    seconds = {**{k: v[0] for k, v in common.items()}, **{k: v[0] for k, v in platform.items()}}
    sources = {**{k: v[1] for k, v in common.items()}, **{k: v[1] for k, v in platform.items()}}
    # -- measured durations
    measured_ops: dict[str, list[float]] = defaultdict(list)
    measured_drives: dict[tuple[str, str], list[float]] = defaultdict(list)
    measured = 0
    for node in sorted(kb.instances(PLAN.MeasuredDuration), key=str):
        name = _operator_name(kb, node, "plan:MeasuredDuration")
        value = _seconds(kb, node, "plan:MeasuredDuration")
        measured_with = g.value(node, PLAN.measuredWith)
        if measured_with is not None and measured_with != robot:
            continue  # another robot's measurement: its base and arms are not this robot's
        src, dst = g.value(node, PLAN.fromRegion), g.value(node, PLAN.toRegion)
        if (src is None) != (dst is None):
            raise TimingError(
                f"plan:MeasuredDuration {node} names only one of plan:fromRegion and plan:toRegion: a drive needs both"
            )
        measured += 1
        if src is not None and dst is not None:
            measured_drives[(symbol(src), symbol(dst))].append(value)
        else:
            measured_ops[name].append(value)
    for name, values in measured_ops.items():
        seconds[name] = sum(values) / len(values)
        sources[name] = f"measured ({len(values)})"

    drive_ops = frozenset(op.name for op in domain.operators if _implements(kb, op, CORE.MovingTheBase))
    press_ops = frozenset(op.name for op in domain.operators if _implements(kb, op, CORE.PressingAButton))
    for op in domain.operators:
        if op.name in drive_ops and len(op.head) < 4:
            raise TimingError(
                f"{op.origin}: {op.name} drives the base (core:MovingTheBase) but its head is not "
                f"({op.name} ?robot ?from ?to): the planner cannot tell where it drives"
            )
    missing = sorted(
        op.name for op in domain.operators if not op.internal and op.name not in drive_ops and op.name not in seconds
    )
    if missing:
        raise TimingError(
            f"no duration for operator(s) {', '.join(missing)} of {symbol(robot)}: declare a plan:DurationDefault "
            f'(plan:operator "{missing[0]}" ; plan:seconds ...) in the HTN annotations, or a plan:MeasuredDuration'
        )

    # -- the map: doors, their windows and buttons; passages; drives
    by_pred: dict[str, list[Atom]] = defaultdict(list)
    for f in facts:
        by_pred[str(f[0])].append(f)
    windows: dict[str, float] = {}
    buttons: dict[str, list[str]] = defaultdict(list)
    stays = {str(f[1]): f[2] for f in by_pred["stays-open-for"]}
    # (a window observed in execution, plan:observedOpenFor, already replaced the declared one: world_state.py)
    for f in by_pred["opened-by"]:
        door, button = str(f[1]), str(f[2])
        iri = state.symbols[door].iri if door in state.symbols else door
        if door not in stays:
            raise TimingError(
                f"door {door} ({iri}) is opened by {button} but the map gives no core:staysOpenFor: say how many "
                f"seconds it stays open after a press, e.g. core:staysOpenFor 45.0"
            )
        w = stays[door]
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) or w < 0:
            raise TimingError(f"door {door} ({iri}): core:staysOpenFor {w!r} must be a number of seconds >= 0")
        windows[door] = float(w)
        buttons[button].append(door)
    passage_from = {str(f[1]): str(f[2]) for f in by_pred["passage-from"]}
    passage_to = {str(f[1]): str(f[2]) for f in by_pred["passage-to"]}
    passages: dict[tuple[str, str], str] = {}
    for f in by_pred["through-door"]:
        p = str(f[1])
        if p in passage_from and p in passage_to:
            passages[(passage_from[p], passage_to[p])] = str(f[2])
    pairs = {(str(f[1]), str(f[2])) for f in by_pred["adjacent-to"]} | set(passages)
    speed, speed_source = _robot_number(kb, robot, PLAN.maxBaseSpeed, DEFAULT_BASE_SPEED)
    accel, _ = _robot_number(kb, robot, PLAN.maxBaseAcceleration, DEFAULT_BASE_ACCELERATION)
    yaw_rate, _ = _robot_number(kb, robot, PLAN.maxBaseYawRate, DEFAULT_YAW_RATE)
    drives: dict[tuple[str, str], float] = {}
    drive_sources: dict[tuple[str, str], str] = {}
    for a, b in sorted(pairs):
        if a == b:
            continue
        if (a, b) in measured_drives:
            values = measured_drives[(a, b)]
            drives[(a, b)] = sum(values) / len(values)
            drive_sources[(a, b)] = f"measured ({len(values)})"
            continue
        pa = state.symbols[a].pose if a in state.symbols else None
        pb = state.symbols[b].pose if b in state.symbols else None
        if pa is None or pb is None:
            lacking = a if pa is None else b
            raise TimingError(
                f"region {lacking} has no pose in the map, so the drive {a} -> {b} has no duration: give it a "
                f"knowrob:SemanticMapPerception, or give the drive a plan:MeasuredDuration"
            )
        door_geometry = None
        through = passages.get((a, b))
        info = state.symbols.get(through) if through is not None else None
        if info is not None and info.pose is not None:
            door_geometry = (info.pose, _door_normal(kb, URIRef(info.iri), info.pose))
        length = _path_length(pa, pb, door_geometry)
        turn = math.remainder(_yaw(pb) - _yaw(pa), 2 * math.pi)
        drives[(a, b)] = _drive_time(length, turn, speed, accel, yaw_rate)
        drive_sources[(a, b)] = f"computed: {length:.2f} m at {speed:g} m/s"
    added: list[Atom] = [(CLOCK, 0.0)]
    added += [(TRAVEL_TIME, a, b, round(s, 4)) for (a, b), s in sorted(drives.items())]
    added += [(OPEN_UNTIL, d, NEVER_OPENED) for d in sorted(windows)]
    return TimingModel(
        symbol(robot),
        seconds,
        sources,
        drives,
        drive_sources,
        windows,
        {k: tuple(v) for k, v in buttons.items()},
        passages,
        drive_ops,
        press_ops,
        speed,
        accel,
        yaw_rate,
        speed_source,
        measured,
        tuple(added),
    )


# ---------------------------------------------------------------------------- the timed domain


def _goals(pre: Term) -> list[Term]:
    if pre == () or pre is None:
        return []
    if isinstance(pre, tuple) and all(isinstance(g, tuple) for g in pre):
        return list(pre)
    return [pre]


def _door_var(goals: list[Term], button: Term) -> Term | None:
    for g in goals:
        if isinstance(g, tuple) and len(g) == 3 and g[0] == "opened-by" and g[2] == button:
            return g[1]
    return None


def timed_operator(op: Operator, model: TimingModel) -> Operator:
    if op.internal:
        return op
    if not isinstance(op.delete, tuple) or not isinstance(op.add, tuple):
        raise TimingError(f"{op.origin or op.name}: effects given as a variable cannot be timed")
    goals = _goals(op.precondition)
    goals.append((CLOCK, _T0))
    if op.name in model.drive_operators:
        goals.append((TRAVEL_TIME, op.head[2], op.head[3], _D))
    else:
        goals.append(("assign", _D, model.operator_seconds[op.name]))
    goals.append(("assign", _T1, ("+", _T0, _D)))
    delete: tuple[Term, ...] = (*op.delete, (CLOCK, _T0))
    add: tuple[Term, ...] = (*op.add, (CLOCK, _T1))
    if op.name in model.press_operators:
        door = _door_var(goals, op.head[-1])
        if door is None:
            raise TimingError(
                f"{op.origin or op.name}: {op.name} presses a button (core:PressingAButton) but its precondition "
                f"does not bind the door with (opened-by ?door {op.head[-1]}): the planner cannot open its window"
            )
        goals += [
            (OPEN_UNTIL, door, _OLD),
            ("stays-open-for", door, _WINDOW),
            ("assign", _UNTIL, ("+", _T0, _WINDOW)),
        ]
        delete += ((OPEN_UNTIL, door, _OLD),)
        add += ((OPEN_UNTIL, door, _UNTIL),)
    return replace(op, precondition=tuple(goals), delete=delete, add=add)


def timed_domain(domain: Domain, model: TimingModel) -> Domain:
    """``domain`` with a clock: every operator advances it by its duration (see the module's text)."""
    return Domain(
        domain.name,
        tuple(timed_operator(op, model) for op in domain.operators),
        domain.methods,
        domain.axioms,
        source=domain.source,
    )


# ---------------------------------------------------------------------------- explaining "no plan"


def door_explanation(model: TimingModel, schedule: Schedule) -> tuple[str, list[dict[str, Any]]] | None:
    """Why a plan found without time fails in time: the doors it passes after (or outside) their window."""
    late = schedule.late()[:1]  # the first door missed: the later ones follow from it
    if not late:
        return None
    lines, data = [], []
    for p in late:
        window = model.windows.get(p.door)
        opened = [o for o in schedule.openings if o.door == p.door and o.step < p.step]
        if p.open_until is None or not opened:
            lines.append(
                f"door {p.door} is closed when the robot would drive through it from {p.source} to {p.target} "
                f"at {p.start:.1f} s: its button is never pressed before"
            )
        else:
            last = opened[-1]
            lines.append(
                f"door {p.door} stays open {window:g} s after its button {last.button} is pressed: pressed at "
                f"{last.pressed_at:.1f} s it is open until {last.open_until:.1f} s, but the drive through it from "
                f"{p.source} to {p.target} (from {p.start:.1f} s) ends at {p.end:.1f} s, "
                f"{p.end - last.open_until:.1f} s too late"
            )
        data.append(
            {
                "door": p.door,
                "window": window,
                "from": p.source,
                "to": p.target,
                "start": round(p.start, 3),
                "end": round(p.end, 3),
                "open_until": None if p.open_until is None else round(p.open_until, 3),
            }
        )
    text = (
        "no plan passes the doors in time: the plan found without time would fail at a door.\n"
        + "\n".join("  " + line for line in lines)
        + "\nno way to press the button again in time was found; a longer core:staysOpenFor, or a faster robot, "
        "would do"
    )
    return text, data


__all__ = [
    "TimingModel",
    "Schedule",
    "StepTime",
    "DoorOpening",
    "DoorPassing",
    "timing_model",
    "timed_domain",
    "declares_durations",
    "door_explanation",
    "WHICH",
]
