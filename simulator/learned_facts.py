"""Facts learned from an execution: what a finished run measured, as OWL a map's overlay can hold.

From a simulator ``ExecutionReport`` (or its stored ``to_dict()`` form, or a robot's report in the same
shape) come:

- **drive times**: every ``!move-to`` step that was done gives the seconds from one region to another;
  the drives of one robot between the same two regions are averaged. Each becomes a
  ``plan:MeasuredDuration`` with ``plan:operator "!move-to"``, ``plan:fromRegion`` / ``plan:toRegion``
  (the map's region IRIs), ``plan:seconds`` (xsd:decimal), ``plan:samples`` (how many drives) and
  ``plan:measuredWith`` (the robot), the vocabulary of ``fixtures/ontology/plan.owl`` that time-aware
  planning reads;
- **the door's open time**: from the door's ``open`` event (fully open) to its next ``closed`` event,
  the last such window of the run, as ``plan:observedOpenFor`` (xsd:decimal, seconds) on the door's IRI.
  A door still open when the run ended gives no measurement (a note says so);
- **object poses seen by passive perception**: each object's last sighting while no arm or tray carried
  it (from the start of its ``!grasp`` / ``!take-from-tray`` to the end of its ``!release``), written the
  way the map states poses (a ``knowrob:SemanticMapPerception`` ``objectActedOn`` the object,
  ``eventOccursAt`` a ``knowrob:RotationMatrix3D`` with ``m00`` .. ``m33``) with a ``knowrob:startTime``
  later than the map's own, so that the planner and the simulator, which both take an object's latest
  perception, see the new pose. With the semantic map given, objects seen where the map already has
  them are left out, and the symbolic poses ``in-center-of`` a moved object move with it.

Pure: no Django, no database. Provenance (which run, when, who) is the overlay service's to add."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from decimal import Decimal
from typing import TYPE_CHECKING, Any

import numpy as np
import rdflib
from rdflib import RDF, XSD, Literal, URIRef

from planner.owl.names import local_name, symbol

from .errors import SimulatorError
from .geometry import Pose

if TYPE_CHECKING:
    from .execution import ExecutionReport
    from .semantic_map import SemanticMap

PLAN = rdflib.Namespace("http://roboearth-deliberation.org/kb/plan.owl#")
KNOWROB = rdflib.Namespace("http://ias.cs.tum.edu/kb/knowrob.owl#")
DRIVE = "!move-to"
TAKES = ("!grasp", "!take-from-tray")  # the object is carried from the start of these ...
PUTS = ("!release",)  # ... to the end of this
FACT_KINDS = ("durations", "doors", "poses")  # drive times, doors' open times, perceived object poses
POSITION_TOLERANCE = 0.01  # m: a sighting this close to the map's pose says nothing new
ANGLE_TOLERANCE = math.radians(2.0)


class LearnedFactsError(SimulatorError):
    """A report the facts cannot be learned from as given (a step that is not a number of seconds, a
    symbol without an IRI, ...): nothing is learned."""


@dataclass(frozen=True)
class MeasuredDrive:
    robot: str  # IRI, or "" when unknown
    source: str  # region IRIs
    target: str
    seconds: float  # the mean of the samples
    samples: int


@dataclass(frozen=True)
class PerceivedPose:
    object: str  # IRI
    type: str
    pose: Pose
    time: float  # simulated seconds since the run began


@dataclass(frozen=True)
class LearnedFacts:
    drives: tuple[MeasuredDrive, ...]
    door_open_for: tuple[tuple[str, float], ...]  # (door IRI, seconds)
    poses: tuple[PerceivedPose, ...]
    notes: tuple[str, ...]  # what could not be learned, and why

    def only(self, kinds: Iterable[str]) -> LearnedFacts:
        """These facts restricted to ``kinds``, some of ``FACT_KINDS`` (an unknown kind is an error)."""
        wanted = set(kinds)
        unknown = sorted(wanted - set(FACT_KINDS))
        if unknown:
            raise LearnedFactsError(f"unknown kind(s) of facts {', '.join(unknown)}; use {', '.join(FACT_KINDS)}")
        return LearnedFacts(
            self.drives if "durations" in wanted else (),
            self.door_open_for if "doors" in wanted else (),
            self.poses if "poses" in wanted else (),
            self.notes,
        )

    @property
    def empty(self) -> bool:
        return not (self.drives or self.door_open_for or self.poses)

    def summary(self) -> str:
        """One line for a person (and a revision message)."""
        parts = [
            f"{len(self.drives)} drive time(s)",
            f"{len(self.door_open_for)} door open time(s)",
            f"{len(self.poses)} object pose(s)",
        ]
        return ", ".join(parts)

    def graph(self, namespace: str, *, observed_at: float = 0.0) -> rdflib.Graph:
        """The facts as a graph; new individuals are ``namespace`` + name. ``observed_at``: when the run
        began (Unix seconds), so that a perception's time is the run's time plus its simulated seconds."""
        if not namespace or namespace[-1] not in "#/":
            raise LearnedFactsError(f"the namespace for new individuals must end in # or /, not {namespace!r}")
        if not math.isfinite(observed_at) or observed_at < 0:
            raise LearnedFactsError(f"observed_at must be a time in Unix seconds, not {observed_at!r}")
        ns = rdflib.Namespace(namespace)
        g = rdflib.Graph()
        g.bind("plan", PLAN)
        g.bind("knowrob", KNOWROB)
        g.bind("overlay", ns)
        for drive in self.drives:
            robot = _name(drive.robot) if drive.robot else "robot"
            node = ns[f"{robot}-move-to-{_name(drive.source)}-{_name(drive.target)}"]
            g.add((node, RDF.type, PLAN.MeasuredDuration))
            g.add((node, PLAN.operator, Literal(DRIVE, datatype=XSD.string)))
            g.add((node, PLAN.fromRegion, URIRef(drive.source)))
            g.add((node, PLAN.toRegion, URIRef(drive.target)))
            g.add((node, PLAN.seconds, _decimal(drive.seconds)))
            g.add((node, PLAN.samples, Literal(drive.samples, datatype=XSD.integer)))
            if drive.robot:
                g.add((node, PLAN.measuredWith, URIRef(drive.robot)))
        for door, seconds in self.door_open_for:
            g.add((URIRef(door), PLAN.observedOpenFor, _decimal(seconds)))
        for seen in self.poses:
            name = _name(seen.object)
            perception, matrix = ns[f"{name}-perception"], ns[f"{name}-rotation-matrix"]
            stamp = ns[f"timepoint_{observed_at + seen.time:.3f}"]
            g.add((perception, RDF.type, KNOWROB.SemanticMapPerception))
            g.add((perception, KNOWROB.objectActedOn, URIRef(seen.object)))
            g.add((perception, KNOWROB.eventOccursAt, matrix))
            g.add((perception, KNOWROB.startTime, stamp))
            g.add((stamp, RDF.type, KNOWROB.TimePoint))
            g.add((matrix, RDF.type, KNOWROB.RotationMatrix3D))
            m = seen.pose.matrix()
            for i in range(4):
                for j in range(4):
                    value = round(float(m[i, j]), 6) + 0.0  # no -0.0
                    g.add((matrix, KNOWROB[f"m{i}{j}"], Literal(value, datatype=XSD.double)))
        return g

    def turtle(self, namespace: str, *, observed_at: float = 0.0) -> str:
        return self.graph(namespace, observed_at=observed_at).serialize(format="turtle")


def _name(iri: str) -> str:
    text = local_name(iri)
    return "".join(c if c.isalnum() or c in "-_." else "-" for c in text) or "x"


def _decimal(value: float) -> Literal:
    return Literal(Decimal(f"{value:.3f}"), datatype=XSD.decimal)


def _seconds(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise LearnedFactsError(f"{where}: {value!r} is not a number of seconds")
    try:
        number = float(value)
    except ValueError:
        raise LearnedFactsError(f"{where}: {value!r} is not a number of seconds") from None
    if not math.isfinite(number):
        raise LearnedFactsError(f"{where}: {value!r} is not a finite number of seconds")
    if number < 0:
        raise LearnedFactsError(f"{where}: {value!r} is negative; a duration is 0 seconds or more")
    return number


def map_symbols(graph: rdflib.Graph) -> dict[str, str]:
    """The symbol table of a map graph: each named individual's plan symbol (lower-cased local name) to
    its IRI, as the planner and the simulator name them."""
    table: dict[str, str] = {}
    for s in graph.subjects():
        if isinstance(s, URIRef):
            table.setdefault(symbol(s), str(s))
    return table


def _carried(steps: Sequence[Mapping[str, Any]]) -> dict[str, list[tuple[float, float]]]:
    """Per object symbol, the simulated time intervals during which the robot carried it."""
    spans: dict[str, list[tuple[float, float]]] = {}
    since: dict[str, float] = {}
    end = 0.0
    for position, step in enumerate(steps):
        action = [str(a) for a in step.get("step") or ()]
        start = _seconds(step.get("started_at", 0.0), f"step {position + 1} started_at")
        end = start + _seconds(step.get("sim_time", 0.0), f"step {position + 1} sim_time")
        if len(action) >= 3 and action[0] in TAKES:
            since.setdefault(action[2], start)
        elif len(action) >= 3 and action[0] in PUTS and step.get("outcome") == "done":
            obj = action[2]
            spans.setdefault(obj, []).append((since.pop(obj, start), end))
    for obj, start in since.items():  # never put down: carried to the end
        spans.setdefault(obj, []).append((start, math.inf))
    return spans


def resting_sightings(report: ExecutionReport) -> dict[str, dict[str, Any]]:
    """The last sighting of each object while the robot did not carry it, by object symbol, in the
    JSON form a stored report keeps (``"perceived"``): position, orientation, type and time."""
    steps = [s.to_dict() for s in report.steps]
    carried = _carried(steps)
    last: dict[str, dict[str, Any]] = {}
    for detection in report.detections:
        if any(a - 1e-9 <= detection.time <= b + 1e-9 for a, b in carried.get(detection.object, ())):
            continue
        last[detection.object] = detection.to_dict()
    return last


POSE_FACTS = ("object-pose", "pose")  # [name, OBJECT, x, y, z, qx, qy, qz, qw]
DOOR_FACTS = ("door-open-for", "observed-open-for")  # [name, DOOR, seconds]


def robot_report_data(steps: Sequence[Mapping[str, Any]], observed_facts: Sequence[Sequence[str]]) -> dict[str, Any]:
    """A robot's execution report (the web API's: per step ``action``, ``outcome`` "succeeded" | "failed"
    | "skipped", ``duration``; observed facts ``[predicate, argument, ...]``) in the form ``learned_facts``
    reads. Observed facts it learns from: ``["object-pose", OBJECT, x, y, z, qx, qy, qz, qw]`` (where the
    robot last saw the object at rest) and ``["door-open-for", DOOR, seconds]``; other facts are left
    (a note says how many)."""
    out_steps: list[dict[str, Any]] = []
    clock = 0.0
    for position, step in enumerate(steps):
        seconds = _seconds(step.get("duration"), f"step {step.get('step', position + 1)} duration")
        outcome = {"succeeded": "done", "failed": "failed"}.get(str(step.get("outcome")), "skipped")
        out_steps.append(
            {"step": list(step.get("action") or ()), "outcome": outcome, "sim_time": seconds, "started_at": clock}
        )
        clock += seconds
    perceived: dict[str, dict[str, Any]] = {}
    doors: dict[str, float] = {}
    other = 0
    for k, fact in enumerate(observed_facts):
        items = [str(x) for x in fact]
        name = items[0].lower() if items else ""
        where = f"observed fact {k + 1} ({' '.join(items)})"
        if name in POSE_FACTS:
            if len(items) != 9:
                raise LearnedFactsError(f"{where}: write [object-pose, OBJECT, x, y, z, qx, qy, qz, qw]")
            try:
                numbers = [float(x) for x in items[2:]]
            except ValueError:
                raise LearnedFactsError(f"{where}: the pose is not made of numbers") from None
            perceived[items[1]] = {"position": numbers[:3], "orientation": numbers[3:], "time": clock, "type": "Thing"}
        elif name in DOOR_FACTS:
            if len(items) != 3:
                raise LearnedFactsError(f"{where}: write [door-open-for, DOOR, seconds]")
            doors[items[1]] = _seconds(items[2], where)
        else:
            other += 1
    data: dict[str, Any] = {"steps": out_steps, "perceived": perceived, "door_open_for": doors}
    if other:
        data["notes"] = [f"{other} observed fact(s) are not measurements (object-pose, door-open-for): left out"]
    return data


def learned_facts(
    report: ExecutionReport | Mapping[str, Any],
    symbols: Mapping[str, str],
    *,
    plan_steps: Sequence[Sequence[str]] | None = None,
    robot_iri: str = "",
    semantic_map: SemanticMap | None = None,
) -> LearnedFacts:
    """What ``report`` measured. ``symbols`` maps the plan's symbols (regions, doors, objects) to IRIs
    (``map_symbols`` of the map graph does); ``plan_steps``, the plan as planned, names the regions of
    executed step k when the executed steps were renamed (a real robot's part names); ``robot_iri``
    is the robot the drives were measured with. Raises ``LearnedFactsError`` for a report that does not
    hold up (durations that are not numbers or are negative, a region or door without an IRI)."""
    from .execution import ExecutionReport

    if isinstance(report, ExecutionReport):
        data = report.to_dict()
        data["perceived"] = resting_sightings(report)
    elif isinstance(report, Mapping):
        data = dict(report)
    else:
        raise LearnedFactsError(f"expected an execution report, not {type(report).__name__}")
    steps = data.get("steps")
    if not isinstance(steps, list):
        raise LearnedFactsError("the report has no list of steps")
    notes: list[str] = []

    def iri_of(name: str, what: str) -> str:
        iri = symbols.get(name) or symbols.get(name.lower())
        if not iri:
            raise LearnedFactsError(f"the {what} {name!r} of the report has no IRI in the symbol table")
        return iri

    drives: dict[tuple[str, str], list[float]] = {}
    for position, step in enumerate(steps):
        if not isinstance(step, Mapping):
            raise LearnedFactsError(f"step {position + 1} of the report is not a step")
        seconds = _seconds(step.get("sim_time"), f"step {position + 1} sim_time")
        action = [str(a) for a in step.get("step") or ()]
        if plan_steps is not None and position < len(plan_steps):
            planned = [str(a) for a in plan_steps[position]]
            if planned and action and planned[0] == action[0]:
                action = planned
        if not action or action[0] != DRIVE or step.get("outcome") != "done":
            continue
        if len(action) != 4:
            raise LearnedFactsError(f"step {position + 1} {' '.join(action)}: !move-to takes robot, from and to")
        source, target = action[2], action[3]
        if semantic_map is not None:
            for region in (source, target):
                if region not in semantic_map.regions:
                    raise LearnedFactsError(
                        f"step {position + 1} {' '.join(action)}: {region!r} is not a region of {semantic_map.source}"
                    )
        if source == target:
            continue
        key = (iri_of(source, "region"), iri_of(target, "region"))
        drives.setdefault(key, []).append(seconds)
    measured = tuple(
        MeasuredDrive(robot_iri, a, b, sum(samples) / len(samples), len(samples))
        for (a, b), samples in sorted(drives.items())
    )
    notes.extend(str(n) for n in data.get("notes") or ())
    doors = _door_windows(data.get("door_events") or [], iri_of, notes)
    stated = data.get("door_open_for") or {}
    if not isinstance(stated, Mapping):
        raise LearnedFactsError("door_open_for must map doors to seconds")
    doors += tuple(
        (iri_of(str(d), "door"), round(_seconds(v, f"door_open_for {d}"), 3)) for d, v in sorted(stated.items())
    )
    poses = _poses(data.get("perceived") or {}, iri_of, semantic_map, symbols, notes)
    return LearnedFacts(measured, doors, poses, tuple(notes))


def _door_windows(events: Iterable[Any], iri_of: Any, notes: list[str]) -> tuple[tuple[str, float], ...]:
    opened: dict[str, float] = {}
    windows: dict[str, float] = {}
    still_open: dict[str, float] = {}
    for event in sorted(events, key=lambda e: _seconds(e.get("time"), "door event time")):
        door, what = str(event.get("door")), str(event.get("event"))
        t = _seconds(event.get("time"), f"door event of {door}")
        if what == "open":
            opened[door] = t
        elif what == "closed" and door in opened:
            windows[door] = t - opened.pop(door)
    for door, t in opened.items():
        still_open[door] = t
    for door, t in sorted(still_open.items()):
        if door not in windows:
            notes.append(f"{door} was still open when the run ended (open since {t:.1f} s): no open time measured")
    return tuple((iri_of(door, "door"), round(seconds, 3)) for door, seconds in sorted(windows.items()))


def _pose_of(item: Mapping[str, Any], where: str) -> Pose:
    position = item.get("position")
    orientation = item.get("orientation", (0.0, 0.0, 0.0, 1.0))
    if not isinstance(position, Sequence) or len(position) != 3 or not isinstance(orientation, Sequence):
        raise LearnedFactsError(f"{where}: a pose needs a position [x, y, z] and an orientation [x, y, z, w]")
    try:
        xyz = tuple(float(v) for v in position)
        quat = tuple(float(v) for v in orientation)
    except (TypeError, ValueError):
        raise LearnedFactsError(f"{where}: the pose is not made of numbers") from None
    if len(quat) != 4 or not all(math.isfinite(v) for v in (*xyz, *quat)):
        raise LearnedFactsError(f"{where}: the pose is not made of finite numbers")
    norm = math.sqrt(sum(v * v for v in quat))
    if norm < 1e-9:
        raise LearnedFactsError(f"{where}: the orientation is not a rotation")
    x, y, z, w = (v / norm for v in quat)
    return Pose((xyz[0], xyz[1], xyz[2]), (x, y, z, w))


def _same_pose(a: Pose, b: Pose) -> bool:
    distance = float(np.linalg.norm(np.subtract(a.position, b.position)))
    dot = abs(sum(p * q for p, q in zip(a.orientation, b.orientation)))
    angle = 2.0 * math.acos(min(1.0, dot))
    return distance <= POSITION_TOLERANCE and angle <= ANGLE_TOLERANCE


def _poses(
    perceived: Mapping[str, Any],
    iri_of: Any,
    semantic_map: SemanticMap | None,
    symbols: Mapping[str, str],
    notes: list[str],
) -> tuple[PerceivedPose, ...]:
    if not isinstance(perceived, Mapping):
        raise LearnedFactsError("the report's perceived objects are not a mapping of object to pose")
    out: list[PerceivedPose] = []
    unchanged = 0
    for name, item in sorted(perceived.items()):
        if not isinstance(item, Mapping):
            raise LearnedFactsError(f"the perceived pose of {name} is not a pose")
        pose = _pose_of(item, f"perceived pose of {name}")
        time = _seconds(item.get("time", 0.0), f"perceived time of {name}")
        known = semantic_map.objects.get(name) if semantic_map is not None else None
        if known is not None and known.pose is not None and _same_pose(known.pose, pose):
            unchanged += 1
            continue
        out.append(PerceivedPose(iri_of(name, "object"), str(item.get("type") or "Thing"), pose, time))
        if semantic_map is None or known is None or known.pose is None:
            continue
        # the symbolic poses in the centre of a moved object move with it
        moved = pose.matrix() @ np.linalg.inv(known.pose.matrix())
        for sp in semantic_map.symbolic_poses.values():
            if sp.relation == "in-center-of" and sp.of == name and sp.pose is not None and sp.name in symbols:
                out.append(
                    PerceivedPose(
                        iri_of(sp.name, "pose"), "SymbolicPose", Pose.from_matrix(moved @ sp.pose.matrix()), time
                    )
                )
    if unchanged:
        notes.append(f"{unchanged} object(s) seen where the map has them: nothing new to say")
    return tuple(out)
