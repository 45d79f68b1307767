"""The executor: runs a plan's steps through the robot's process modules in a fresh PyBullet world and
reports, per step, done or failed with the reason, simulated and wall time; then the checks that matter
(the drink is at the drop-off, no arm holds anything). It stops at the first failure.

``run_plan`` is the one entry point for the command line and the web layer."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NotRequired, TypedDict

from .errors import SemanticMapError, UnknownOperatorError, UnknownSymbolError
from .native_output import native_stdout_to_stderr
from .perception import Detection, PassivePerception
from .plan_input import Step, plan_symbol, steps_from_data
from .platforms import Platform, platform_named
from .process_modules import ARITY, CONTRACT, SIGNATURES, operators_for
from .process_modules.context import ExecutionContext, StepFailure
from .process_modules.gripper import resting_on
from .recording import FrameStreamer, LiveFrame, Recorder, Recording, snapshot
from .robot import Robot
from .semantic_map import SemanticMap, read_semantic_map
from .srdl_reader import platform_from_srdl
from .world import World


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

    @property
    def success(self) -> bool:
        return (
            len(self.steps) == self.total_steps
            and all(s.outcome == "done" for s in self.steps)
            and all(c.get("ok") for c in self.checks.values())
        )

    @property
    def failed_step(self) -> StepReport | None:
        return next((s for s in self.steps if s.outcome == "failed"), None)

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
) -> ExecutionReport:
    """Execute ``steps`` (tuples, or the planner's plan data) by ``robot`` in ``environment``.

    ``time_limit`` bounds wall-clock seconds; ``goal`` is (object, symbolic location) for the final check,
    by default the object and location of the plan's last ``!release``. ``symbols`` maps plan symbols to
    the identifiers (IRIs) of what they stand for, when those differ from the symbols themselves.
    ``scene_callback`` receives, once the world is built, the meshcat commands of the scene
    (``replay.scene_commands``); the frames that ``frame_callback`` then gets turn into viewer updates
    with ``replay.frame_commands``. Bad input (map, robot, plan) raises a :class:`SimulatorError` before
    anything is simulated."""
    semantic_map = (
        environment_source if isinstance(environment_source, SemanticMap) else read_semantic_map(environment_source)
    )
    platform = resolve_platform(robot_source_or_name)
    plan = steps if isinstance(steps, list) and all(isinstance(s, tuple) for s in steps) else steps_from_data(steps)
    if symbols:
        plan = [(s[0], *(plan_symbol(symbols.get(a, a)) for a in s[1:])) for s in plan]
    if platform.aliases:  # the project's SRDL names for the parts of a real robot's model
        plan = [(s[0], *(platform.aliases.get(a, a) for a in s[1:])) for s in plan]
    validate(plan, platform, semantic_map)
    start_name = start_region or semantic_map.start_region
    if start_name is None or start_name not in semantic_map.regions:
        raise SemanticMapError(
            f"{semantic_map.source}: no start region for the robot (core:robotStartRegion), "
            f"or {start_name!r} is not a region"
        )
    options = _RunOptions(
        frame_callback, frame_rate, progress, record, record_rate, detection_callback, time_limit, goal, scene_callback
    )
    wall0 = time.perf_counter()
    with native_stdout_to_stderr():
        world = World(semantic_map)
        try:
            return _execute(world, platform, plan, start_name, options, wall0)
        finally:
            world.close()


@dataclass(frozen=True)
class _RunOptions:
    frame_callback: Callable[[LiveFrame], None] | None
    frame_rate: float
    progress: Callable[[int, int, Step], None] | None
    record: bool
    record_rate: float
    detection_callback: Callable[[Detection], None] | None
    time_limit: float | None
    goal: tuple[str, str] | None
    scene_callback: Callable[[list[bytes]], None] | None


def _execute(
    world: World, platform: Platform, steps: list[Step], start_name: str, options: _RunOptions, wall0: float
) -> ExecutionReport:
    semantic_map = world.map
    robot = Robot(world.bullet, platform)
    world.attach_robot(robot, semantic_map.regions[start_name].pose)
    world.step(int(0.5 / world.dt))  # let the drink settle on the cabinet before anything moves
    world.time = 0.0
    deadline = time.monotonic() + options.time_limit if options.time_limit is not None else None
    ctx = ExecutionContext(world, robot, region=start_name, deadline_wall=deadline)
    perception = PassivePerception(robot, options.detection_callback)
    world.observers.append(perception)
    recorder = Recorder(world, options.record_rate) if options.record else None
    if recorder:
        world.observers.append(recorder)
    if options.frame_callback is not None:
        world.observers.append(FrameStreamer(world, options.frame_callback, options.frame_rate))
    if options.scene_callback is not None:
        from .replay import scene_commands

        options.scene_callback(scene_commands(snapshot(world), animate=False))
    ops = operators_for(platform)
    reports: list[StepReport] = []
    for k, step in enumerate(steps, 1):
        if options.progress is not None:
            options.progress(k, len(steps), step)
        t0, w0 = world.time, time.perf_counter()
        name, args = step[0], step[1:]
        if name.startswith("!!"):
            reports.append(
                StepReport(step, "done", "internal operator: bookkeeping only, nothing to execute", 0.0, 0.0, t0)
            )
            continue
        try:
            ops[name][1](ctx, *args)
            outcome, reason = "done", ""
        except StepFailure as failure:
            outcome, reason = "failed", str(failure)
        reports.append(StepReport(step, outcome, reason, world.time - t0, time.perf_counter() - w0, t0))
        if outcome == "failed":
            break
    checks = final_checks(ctx, steps, options.goal)
    door_events: list[DoorEvent] = [
        {"door": d.name, "event": e, "time": round(t, 3)} for d in world.doors.values() for t, e in d.events
    ]
    return ExecutionReport(
        platform.robot_symbol,
        semantic_map.source,
        reports,
        world.time,
        time.perf_counter() - wall0,
        world.steps,
        checks,
        len(steps),
        perception.detections,
        sorted(door_events, key=lambda e: e["time"]),
        recorder.recording if recorder else None,
        platform.model_description,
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
