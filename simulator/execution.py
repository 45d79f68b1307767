"""The executor: runs a plan's steps through the robot's process modules in a fresh PyBullet world and
reports, per step, done or failed with the reason, simulated and wall time; then the checks that matter
(the drink is at the drop-off, no arm holds anything). It stops at the first failure and reports what
it then observes of the world (``ExecutionReport.observed``), so that a new plan can go on from there.

``run_plan`` is the one entry point for the command line and the web layer; ``ExecutionSession`` keeps
one world across several plans (monitored execution, ``simulator.monitoring``)."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NotRequired, TypedDict

import numpy as np

from planner.deliberation.observed import ObservedDoor, ObservedObject, ObservedState

from .errors import PlanFormatError, SemanticMapError, UnknownOperatorError, UnknownSymbolError
from .native_output import native_stdout_to_stderr
from .perception import Detection, PassivePerception
from .plan_input import Step, plan_symbol, steps_from_data
from .platforms import Platform, platform_named
from .process_modules import ARITY, CONTRACT, SIGNATURES, operators_for
from .process_modules.context import ExecutionContext, StepFailure
from .process_modules.gripper import resting_on
from .recording import FrameStreamer, LiveFrame, Recorder, Recording, snapshot, step_marks
from .robot import Robot
from .semantic_map import SemanticMap, read_semantic_map
from .srdl_reader import platform_from_srdl
from .world import World

MONITOR_MARGIN = 1.0  # m beyond an arm's reach: base step-in (0.3 m), shoulder offset and a margin


class Check(TypedDict):
    """One final check of a run: whether it holds and, for a person, why."""

    ok: bool
    detail: str
    object: NotRequired[str | None]
    location: NotRequired[str | None]
    holding: NotRequired[dict[str, str]]


class DoorEvent(TypedDict):
    door: str
    event: str  # "pressed" | "open" | "closed"
    time: float


@dataclass(frozen=True)
class StepReport:
    step: Step
    outcome: str  # "done" | "failed"
    reason: str
    sim_time: float  # simulated seconds this step took
    wall_time: float
    started_at: float  # simulated time at the start of the step

    def to_dict(self) -> dict[str, Any]:
        return {
            "step": list(self.step),
            "outcome": self.outcome,
            "reason": self.reason,
            "sim_time": round(self.sim_time, 3),
            "wall_time": round(self.wall_time, 4),
            "started_at": round(self.started_at, 3),
        }


@dataclass
class ExecutionReport:
    robot: str
    environment: str
    steps: list[StepReport]
    sim_time: float
    wall_time: float
    physics_steps: int
    checks: dict[str, Check]
    total_steps: int
    detections: list[Detection] = field(default_factory=list)
    door_events: list[DoorEvent] = field(default_factory=list)
    recording: Recording | None = None
    model: str = ""  # which robot model ran: the project's stand-in or a real URDF
    observed: ObservedState | None = None  # the world as observed when a step failed
    recovered: tuple[int, ...] = ()  # indices (into steps) of failed steps that a new plan recovered from
    error: str | None = None  # a fault of the simulator itself that ended a step

    @property
    def success(self) -> bool:
        return (
            len(self.steps) == self.total_steps
            and all(s.outcome == "done" or k in self.recovered for k, s in enumerate(self.steps))
            and all(c.get("ok") for c in self.checks.values())
        )

    @property
    def failed_step(self) -> StepReport | None:
        """The failed step that ended the run (not one a new plan recovered from)."""
        return next((s for k, s in enumerate(self.steps) if s.outcome == "failed" and k not in self.recovered), None)

    def to_dict(self) -> dict[str, Any]:
        """The report as the command line's ``--json`` prints it (and the web layer stores it)."""
        first_seen: dict[str, float] = {}
        for d in self.detections:
            first_seen.setdefault(d.object, round(d.time, 3))
        return {
            "success": self.success,
            "robot": self.robot,
            "model": self.model,
            "environment": self.environment,
            "steps": [s.to_dict() for s in self.steps],
            "sim_time": round(self.sim_time, 3),
            "wall_time": round(self.wall_time, 4),
            "physics_steps": self.physics_steps,
            "checks": self.checks,
            "detections": {"count": len(self.detections), "first_seen": first_seen},
            "door_events": self.door_events,
            "observed": self.observed.to_dict() if self.observed is not None else None,
            "error": self.error,
            "recovered": list(self.recovered),
        }


def resolve_platform(robot: str | Path | Platform) -> Platform:
    if isinstance(robot, Platform):
        return robot
    text = str(robot)
    if text.endswith((".owl", ".rdf", ".ttl")):
        return platform_from_srdl(text)
    if text.endswith(".urdf"):
        from .real_robots import platform_from_urdf

        return platform_from_urdf(text)
    return platform_named(text)


def _article(word: str) -> str:
    return "an" if word[0] in "aeiou" else "a"


def known_symbols(platform: Platform, semantic_map: SemanticMap) -> dict[str, set[str]]:
    """The symbols each kind of operator argument may take in this world with this robot."""
    objects = set(semantic_map.objects)
    return {
        "robot": {platform.robot_symbol},
        "region": set(semantic_map.regions),
        "arm": {a.symbol for a in platform.arms},
        "pose": set(semantic_map.symbolic_poses),
        "object": objects,
        "location": set(semantic_map.symbolic_poses) | objects,
        "gripper-state": {"object-state-open", "object-state-closed"},
        "tray": {platform.tray.symbol} if platform.tray else set(),
        "tray-configuration": set(platform.tray.configurations) if platform.tray else set(),
    }


def validate(steps: list[Step], platform: Platform, semantic_map: SemanticMap | None = None) -> None:
    """Refuse, before anything moves, a plan the executor cannot run: an operator outside the contract or
    the platform's process modules, the wrong number of arguments, a symbol the world or robot lacks."""
    ops = operators_for(platform)
    symbols = known_symbols(platform, semantic_map) if semantic_map is not None else None
    for k, step in enumerate(steps, 1):
        name = step[0]
        if name.startswith("!!"):
            continue
        if name not in CONTRACT:
            raise UnknownOperatorError(
                f"step {k} {' '.join(step)}: unknown operator {name}; the simulator runs only "
                f"{', '.join(sorted(CONTRACT))} (fixtures/README.md) and skips internal !!operators"
            )
        if name not in ops:
            raise UnknownOperatorError(
                f"step {k} {' '.join(step)}: {platform.name} has no {CONTRACT[name][0]} process module for {name}"
            )
        if len(step) - 1 != ARITY[name]:
            raise UnknownOperatorError(
                f"step {k} {' '.join(step)}: {name} takes {ARITY[name]} arguments, got {len(step) - 1}"
            )
        if symbols is None or semantic_map is None:
            continue
        for kind, arg in zip(SIGNATURES[name], step[1:]):
            if arg not in symbols[kind]:
                known = ", ".join(sorted(symbols[kind])) or "none"
                raise UnknownSymbolError(
                    f"step {k} {' '.join(step)}: {arg!r} is not {_article(kind)} {kind} of "
                    f"{platform.name} in {semantic_map.source} (known: {known})"
                )


@dataclass(frozen=True)
class Disturbance:
    """Something that happens to the world, not done by the robot: at the start of step ``at_step``
    (1-based, counted over the whole run, replanned steps included) ``object`` is moved to ``place``, a
    symbolic pose on top of a piece of furniture (``bed1-top``) or the piece of furniture itself, at the
    point of its top nearest to the region closest to it. For tests of monitored execution: a drink
    taken away while the robot drives."""

    at_step: int
    object: str
    place: str

    @classmethod
    def parse(cls, text: str) -> Disturbance:
        """``K:OBJECT=PLACE`` (the command line's ``--disturb``)."""
        step, sep, rest = text.partition(":")
        obj, sep2, place = rest.partition("=")
        if not (sep and sep2 and step.strip().isdigit() and obj.strip() and place.strip()):
            raise PlanFormatError(f"disturbance {text!r}: expected STEP:OBJECT=PLACE, e.g. 2:coke1=bed1-top")
        return cls(int(step), obj.strip(), place.strip())


def run_plan(
    environment_source: str | Path | SemanticMap,
    robot_source_or_name: str | Path | Platform,
    steps: list[Step] | object,
    *,
    frame_callback: Callable[[LiveFrame], None] | None = None,
    frame_rate: float = 10.0,
    progress: Callable[[int, int, Step], None] | None = None,
    record: bool = True,
    record_rate: float = 10.0,
    detection_callback: Callable[[Detection], None] | None = None,
    time_limit: float | None = None,
    start_region: str | None = None,
    goal: tuple[str, str] | None = None,
    scene_callback: Callable[[list[bytes]], None] | None = None,
    symbols: dict[str, str] | None = None,
    disturbances: Iterable[Disturbance] = (),
) -> ExecutionReport:
    """Execute ``steps`` (tuples, or the planner's plan data) by ``robot`` in ``environment``.

    ``time_limit`` bounds wall-clock seconds; ``goal`` is (object, symbolic location) for the final check,
    by default the object and location of the plan's last ``!release``. ``symbols`` maps plan symbols to
    the identifiers (IRIs) of what they stand for, when those differ from the symbols themselves.
    ``scene_callback`` receives, once the world is built, the meshcat commands of the scene
    (``replay.scene_commands``); the frames that ``frame_callback`` then gets turn into viewer updates
    with ``replay.frame_commands``. Bad input (map, robot, plan) raises a :class:`SimulatorError` before
    anything is simulated. The report of a run that fails keeps the steps done, the failed one with its
    reason, the recording up to there and the observed state at the failure (``report.observed``)."""
    options = RunOptions(
        frame_callback,
        frame_rate,
        progress,
        record,
        record_rate,
        detection_callback,
        time_limit,
        goal,
        scene_callback,
        symbols,
        tuple(disturbances),
    )
    with ExecutionSession(environment_source, robot_source_or_name, start_region=start_region, options=options) as run:
        plan = run.prepare(steps)
        run.run(plan)
        return run.report()


@dataclass(frozen=True)
class RunOptions:
    frame_callback: Callable[[LiveFrame], None] | None = None
    frame_rate: float = 10.0
    progress: Callable[[int, int, Step], None] | None = None
    record: bool = True
    record_rate: float = 10.0
    detection_callback: Callable[[Detection], None] | None = None
    time_limit: float | None = None
    goal: tuple[str, str] | None = None
    scene_callback: Callable[[list[bytes]], None] | None = None
    symbols: dict[str, str] | None = None
    disturbances: tuple[Disturbance, ...] = ()


class ExecutionSession:
    """One world and one robot that plans are executed in, one after the other: what monitored execution
    needs (a plan fails, a new plan goes on from where the robot is). ``run`` executes steps until one
    fails; ``observe`` says what the world is like now; ``report`` is the report of everything run so
    far. Use it as a context manager (the world is closed at the end)."""

    def __init__(
        self,
        environment_source: str | Path | SemanticMap,
        robot_source_or_name: str | Path | Platform,
        *,
        start_region: str | None = None,
        options: RunOptions | None = None,
    ) -> None:
        self.map = (
            environment_source if isinstance(environment_source, SemanticMap) else read_semantic_map(environment_source)
        )
        self.platform = resolve_platform(robot_source_or_name)
        self.options = options or RunOptions()
        start_name = start_region or self.map.start_region
        if start_name is None or start_name not in self.map.regions:
            raise SemanticMapError(
                f"{self.map.source}: no start region for the robot (core:robotStartRegion), "
                f"or {start_name!r} is not a region"
            )
        for d in self.options.disturbances:
            _check_disturbance(d, self.map)
        self.start_region = start_name
        self.reports: list[StepReport] = []
        self.executed: list[Step] = []  # every step run, in order (the failed one included)
        self.unrun = 0  # steps of the last plan that were not run (after its failed step)
        self.recovered: list[int] = []  # indices of failed steps a later plan went on from
        self.error: str | None = None
        self.back_off_failure = ""  # why the last back_off stopped short, if it did
        self._wall0 = time.perf_counter()
        self._unalias = {v: k for k, v in self.platform.aliases.items()}
        self._world: World | None = None

    # --- lifecycle ----------------------------------------------------------------------------------

    def __enter__(self) -> ExecutionSession:
        self._start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _start(self) -> None:
        o = self.options
        with native_stdout_to_stderr():
            world = World(self.map)
            self._world = world
            robot = Robot(world.bullet, self.platform)
            world.attach_robot(robot, self.map.regions[self.start_region].pose)
            world.step(int(0.5 / world.dt))  # let the drink settle on the cabinet before anything moves
            world.time = 0.0
            deadline = time.monotonic() + o.time_limit if o.time_limit is not None else None
            self.ctx = ExecutionContext(world, robot, region=self.start_region, deadline_wall=deadline)
            self.perception = PassivePerception(robot, o.detection_callback)
            world.observers.append(self.perception)
            self.recorder = Recorder(world, o.record_rate) if o.record else None
            if self.recorder:
                world.observers.append(self.recorder)
            if o.frame_callback is not None:
                world.observers.append(FrameStreamer(world, o.frame_callback, o.frame_rate))
            if o.scene_callback is not None:
                from .replay import scene_commands

                o.scene_callback(scene_commands(snapshot(world), animate=False))

    def close(self) -> None:
        if self._world is not None:
            self._world.close()

    @property
    def world(self) -> World:
        assert self._world is not None, "the session is not started (use it in a with statement)"
        return self._world

    # --- running -----------------------------------------------------------------------------------

    def prepare(self, steps: list[Step] | object) -> list[Step]:
        """The plan as the executor runs it (symbols and the robot's aliases applied), checked against
        the robot and the map (:func:`validate`: a :class:`SimulatorError` before anything moves)."""
        plan = steps if isinstance(steps, list) and all(isinstance(s, tuple) for s in steps) else steps_from_data(steps)
        symbols = self.options.symbols
        if symbols:
            plan = [(s[0], *(plan_symbol(symbols.get(a, a)) for a in s[1:])) for s in plan]
        if self.platform.aliases:  # the project's SRDL names for the parts of a real robot's model
            plan = [(s[0], *(self.platform.aliases.get(a, a) for a in s[1:])) for s in plan]
        validate(plan, self.platform, self.map)
        return plan

    def run(
        self, steps: list[Step], *, progress_offset: int = 0, progress_total: int | None = None
    ) -> StepReport | None:
        """Execute ``steps`` (prepared) until one fails; returns the failed step's report, or None when
        all were done. An error inside a process module ends the step as failed, with the error as its
        reason, so the steps before it and the recording are kept."""
        world, ctx, o = self.world, self.ctx, self.options
        ops = operators_for(self.platform)
        total = progress_total if progress_total is not None else len(steps)
        if self.reports and self.reports[-1].outcome == "failed":
            self.recovered.append(len(self.reports) - 1)  # this plan goes on from that failure
        self.unrun = 0
        for k, step in enumerate(steps, 1):
            if o.progress is not None:
                o.progress(progress_offset + k, total, step)
            number = len(self.executed) + 1
            for d in o.disturbances:
                if d.at_step == number:
                    self._disturb(d)
            self.executed.append(step)
            t0, w0 = world.time, time.perf_counter()
            name, args = step[0], step[1:]
            if name.startswith("!!"):
                self.reports.append(
                    StepReport(step, "done", "internal operator: bookkeeping only, nothing to execute", 0.0, 0.0, t0)
                )
                continue
            try:
                self._monitor(step)
                with native_stdout_to_stderr():
                    note = ops[name][1](ctx, *args)
                outcome, reason = "done", note or ""
            except StepFailure as failure:
                outcome, reason = "failed", str(failure)
            except Exception as exc:  # noqa: BLE001 (a fault of the simulator itself: the run so far is kept)
                outcome, reason = "failed", f"the simulator failed in this step: {type(exc).__name__}: {exc}"
                self.error = reason
            report = StepReport(step, outcome, reason, world.time - t0, time.perf_counter() - w0, t0)
            self.reports.append(report)
            if outcome == "failed":
                self.unrun = len(steps) - k
                return report
        return None

    def back_off(self) -> str | None:
        """After a drive that stopped between regions (a closed door, an obstacle): drive the base back
        to the region it left, by the approach point of a door on the way, as a robot backs away before it
        tries again. Returns the region it is in afterwards (None: still between regions)."""
        from .process_modules.navigation import current_region, drive, waypoints

        ctx = self.ctx
        here = current_region(ctx)
        if here is not None or ctx.region not in self.map.regions:
            return here
        region = self.map.regions[ctx.region]
        goal = np.array(region.pose.position[:2])
        paths = [[goal]]
        last = self.executed[-1] if self.executed else None
        x, y, yaw = ctx.robot.base_pose()
        if last is not None and last[0] == "!move-to" and last[2] == ctx.region and last[3] in self.map.regions:
            way = waypoints(ctx, last[2], last[3])
            if len(way) > 1 and math.dist((x, y), goal) > math.dist(way[0], goal):
                paths.insert(0, [way[0], goal])  # came through the approach point before the door: back that way
        self.back_off_failure = ""
        for points in paths:  # backwards, without turning (a turn next to a door leaf would touch it)
            try:
                with native_stdout_to_stderr():
                    drive(ctx, points, yaw, target=region.name)
            except StepFailure as failure:
                self.back_off_failure = str(failure)
                continue
            break
        return current_region(ctx)

    def _monitor(self, step: Step) -> None:
        """Execution monitoring before a step acts: an object the arm is to go to (``!move-arm-to`` its
        ``in-center-of`` pose) must be seen within the arm's reach of where the robot stands
        (its reach, plus the base's step-in and a margin), else the step fails at once with where the
        object was seen, as a robot that looks before it reaches does; what the plan expected no
        longer holds, and a new plan is needed, not a long search for an arm posture."""
        name, args = step[0], step[1:]
        ctx, m = self.ctx, self.map
        if name == "!move-arm-to":
            sp = m.symbolic_poses.get(args[1])
            if sp is None or sp.relation != "in-center-of" or args[0] in ctx.holding:
                return
            arm, obj = args[0], sp.of
        else:
            return
        if obj not in self.world.bodies or ctx.holder_of(obj) is not None:
            return
        try:
            reach = self.platform.arm(arm).reach
        except KeyError:
            return
        x, y, _ = ctx.robot.base_pose()
        pose = self.world.object_pose(obj)
        distance = math.dist((x, y), pose.position[:2])
        if distance > reach + MONITOR_MARGIN:
            on = self._support_of(obj)
            where = f"on {on}" if on else "not on anything the map knows"
            px, py, pz = pose.position
            raise StepFailure(
                f"{obj} is not where the plan expects it: seen at ({px:.2f}, {py:.2f}, {pz:.2f}), {where}, "
                f"{distance:.1f} m from {self.platform.robot_symbol} (beyond the reach of {arm})"
            )

    def _disturb(self, d: Disturbance) -> None:
        """Move ``d.object`` onto the top of ``d.place`` (see :class:`Disturbance`), upright, at rest."""
        world, m = self.world, self.map
        holder = self.ctx.holder_of(d.object)
        if holder is not None:  # taken out of the hand
            self.world.bullet.removeConstraint(self.ctx.holding.pop(holder).constraint)
        sp = m.symbolic_poses.get(d.place)
        support = sp.of if sp is not None else d.place
        pose, size = m.object(support).placed()
        _, obj_size = m.object(d.object).placed()
        near = min(m.regions.values(), key=lambda r: math.dist(r.pose.position[:2], pose.position[:2]))
        rot = pose.matrix()[:3, :3]
        centre = np.array(pose.position)
        local = rot.T @ (np.array([*near.pose.position[:2], centre[2]]) - centre)
        half = np.maximum(np.array(size) / 2 - 0.12, 0.0)
        local = np.clip(local, -half, half)
        point = centre + rot @ np.array([local[0], local[1], 0.0])
        z = centre[2] + size[2] / 2 + obj_size[2] / 2 + 0.002
        body = world.bodies[d.object]
        world.bullet.resetBasePositionAndOrientation(body, [float(point[0]), float(point[1]), float(z)], [0, 0, 0, 1])
        world.bullet.resetBaseVelocity(body, [0, 0, 0], [0, 0, 0])
        self.ctx.on_tray.discard(d.object)

    # --- what the world is like ---------------------------------------------------------------------

    def observe(self) -> ObservedState:
        """The observed state now: the robot's region, what its arms hold, its grippers and which arms are
        parked, the tray, every manipulable object's pose and what it rests on, each door's state with
        the time of its last press and when it starts closing. Names are the plan's (aliases undone)."""
        from .process_modules.navigation import current_region
        from .process_modules.tray import tray_configuration

        ctx, world, p = self.ctx, self.world, self.platform
        plan_name = self._unalias.get
        grippers, parked = {}, []
        for arm in p.arms:
            fingers = ctx.robot.positions(arm.finger_joints) if arm.finger_joints else ()
            opening = sum(fingers) / len(fingers) if fingers else arm.finger_closed
            closer_open = abs(opening - arm.finger_open) < abs(opening - arm.finger_closed)
            grippers[plan_name(arm.symbol, arm.symbol)] = "object-state-open" if closer_open else "object-state-closed"
            joints = ctx.robot.positions(arm.joints)
            if arm.park and max(abs(a - b) for a, b in zip(joints, arm.park)) <= 0.05:
                parked.append(plan_name(arm.symbol, arm.symbol))
        objects: dict[str, ObservedObject] = {}
        for name, body in world.bodies.items():
            if world.info[body].kind != "dynamic" or name not in self.map.objects:
                continue
            pose = world.object_pose(name)
            on = None if ctx.holder_of(name) is not None or name in ctx.on_tray else self._support_of(name)
            objects[name] = ObservedObject((*pose.position, *pose.orientation), on)
        doors = {}
        for door in world.doors.values():
            until = door.pressed_at + door.stays_open_for if door.pressed_at is not None else None
            doors[door.name] = ObservedDoor(door.state, door.stays_open_for, door.pressed_at, until)
        tray = p.tray
        region = current_region(ctx)
        return ObservedState(
            robot=p.robot_symbol,
            region=region,
            last_region=ctx.region,
            time=world.time,
            holding={plan_name(a, a): h.object for a, h in ctx.holding.items()},
            grippers=grippers,
            parked=tuple(parked),
            on_tray=tuple(sorted(ctx.on_tray)),
            tray=plan_name(tray.symbol, tray.symbol) if tray else None,
            tray_configuration=tray_configuration(ctx, tray) if tray else None,
            objects=objects,
            doors=doors,
        )

    def _support_of(self, obj: str) -> str | None:
        """The map object ``obj`` rests on upright, found among the static bodies just below it."""
        world = self.world
        lo, hi = world.aabb(world.bodies[obj])
        below = world.in_box(lo - np.array([0.0, 0.0, 0.05]), np.array([hi[0], hi[1], lo[2] + 0.01]), ("static",))
        for body in below:
            name = world.info[body].name
            if name in self.map.objects and self.map.objects[name].size is not None:
                ok, _ = resting_on(self.ctx, obj, name)
                if ok:
                    return name
        return None

    # --- the report -----------------------------------------------------------------------------------

    def report(self, *, goal_steps: Iterable[Step] | None = None) -> ExecutionReport:
        """The report of everything run in this session; ``goal_steps``: the plan whose last ``!release``
        the final checks look at (default: the steps executed)."""
        world = self.world
        failed = self.reports[-1] if self.reports and self.reports[-1].outcome == "failed" else None
        checks = final_checks(self.ctx, goal_steps if goal_steps is not None else self.executed, self.options.goal)
        door_events: list[DoorEvent] = [
            {"door": d.name, "event": e, "time": round(t, 3)} for d in world.doors.values() for t, e in d.events
        ]
        report = ExecutionReport(
            self.platform.robot_symbol,
            self.map.source,
            list(self.reports),
            world.time,
            time.perf_counter() - self._wall0,
            world.steps,
            checks,
            len(self.reports) + self.unrun,
            self.perception.detections,
            sorted(door_events, key=lambda e: e["time"]),
            self.recorder.recording if self.recorder else None,
            self.platform.model_description,
        )
        if self.recorder is not None:  # the replay's captions and time line
            self.recorder.recording.steps = step_marks(self.reports, len(self.reports) + self.unrun)
        report.observed = self.observe() if failed is not None else None
        report.error = self.error
        report.recovered = tuple(self.recovered)
        return report


def _check_disturbance(d: Disturbance, m: SemanticMap) -> None:
    if d.at_step < 1:
        raise PlanFormatError(f"disturbance at step {d.at_step}: steps are counted from 1")
    obj = m.objects.get(d.object)
    if obj is None or not obj.manipulable:
        raise UnknownSymbolError(f"disturbance: {d.object!r} is not a manipulable object of {m.source}")
    sp = m.symbolic_poses.get(d.place)
    support = sp.of if sp is not None and sp.relation == "on-top-of" else d.place
    if support not in m.objects or m.objects[support].pose is None or m.objects[support].size is None:
        places = sorted(n for n, p in m.symbolic_poses.items() if p.relation == "on-top-of")
        raise UnknownSymbolError(
            f"disturbance: {d.place!r} is not a place of {m.source} to put {d.object} on "
            f"(known: {', '.join(places) or 'none'})"
        )


def final_checks(ctx: ExecutionContext, steps: Iterable[Step], goal: tuple[str, str] | None) -> dict[str, Check]:
    """Whether the object of ``goal`` (by default: of the plan's last ``!release``) rests, let go of, on
    its drop-off, and whether every arm is free."""
    if goal is None:
        releases = [s for s in steps if s[0] == "!release"]
        goal = (releases[-1][2], releases[-1][3]) if releases else None
    checks: dict[str, Check] = {}
    if goal is not None:
        obj, location = goal
        m = ctx.world.map
        sp = m.symbolic_poses.get(location)
        support = sp.of if sp is not None else location
        if obj in ctx.world.bodies and support in m.objects and support in ctx.world.bodies:
            ok, where = resting_on(ctx, obj, support)
            ok = bool(ok and ctx.holder_of(obj) is None)
            checks["drink_at_drop_off"] = {
                "ok": ok,
                "object": obj,
                "location": location,
                "detail": f"{obj} is at {where}",
            }
        else:
            checks["drink_at_drop_off"] = {
                "ok": False,
                "object": obj,
                "location": location,
                "detail": f"{obj} or {support} is not in the world",
            }
    else:
        checks["drink_at_drop_off"] = {
            "ok": False,
            "object": None,
            "location": None,
            "detail": "the plan releases nothing, so nothing reaches a drop-off",
        }
    holding = {arm: h.object for arm, h in ctx.holding.items()}
    checks["arms_free"] = {
        "ok": bool(not holding),
        "holding": holding,
        "detail": "no arm holds anything" if not holding else ", ".join(f"{a} holds {o}" for a, o in holding.items()),
    }
    return checks
