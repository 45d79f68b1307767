"""Monitored execution with recovery, and plans verified in simulation: the one home of both loops,
called by ``python -m planner instantiate --verify``, ``python -m simulator run --replan`` and the site's
simulation and "plan and verify" jobs.

``execute_monitored``: a plan runs in one world (``ExecutionSession``); when a step fails (and a drive
that stopped between regions has backed off to the region it left), the executor's observed state goes
to the deliberation layer (``planner.deliberation.replanning``), which plans the rest
of the task from it, and execution goes on with the new plan, up to ``max_replans`` times (0: no
replanning). The run records, in order, the original plan, each failure with its reason and observed
state, each new plan, and the outcome; the report keeps every step and the recording, however it ends.

``verify_plans``: the plans of a request, the chosen first, each executed monitored in a fresh world,
until one succeeds (verified in simulation, with its simulated duration) or all fail (each attempt says
why)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from planner.deliberation.errors import DeliberationError
from planner.deliberation.pipeline import DEFAULT, Deliberation
from planner.deliberation.replanning import PlanChoice, Replanner, check_replan_limit
from planner.deliberation.sources import Source
from planner.shop import ShopError

from .errors import SemanticMapError, SimulatorError
from .execution import ExecutionReport, ExecutionSession, RunOptions
from .plan_input import Step
from .platforms import Platform
from .semantic_map import SemanticMap, semantic_map_from_graph

DEFAULT_REPLANS = 3


@dataclass
class MonitoredRun:
    """One monitored execution: the whole run's report, and its events in order (``plan``, ``failure``,
    ``recovery`` (the base backed off), ``replan``, ``outcome``), each a JSON-able dict."""

    report: ExecutionReport
    events: list[dict[str, Any]]
    replans: int
    outcome: str  # "succeeded" | "failed"
    reason: str  # why it failed, for a person ("" when it succeeded)

    @property
    def success(self) -> bool:
        return self.outcome == "succeeded"

    @property
    def sim_time(self) -> float:
        return self.report.sim_time

    def to_dict(self) -> dict[str, Any]:
        return {
            "outcome": self.outcome,
            "reason": self.reason,
            "replans": self.replans,
            "events": self.events,
        }


def _plan_event(steps: Sequence[Step], origin: str, number: int, **extra: Any) -> dict[str, Any]:
    actions = [list(s) for s in steps]
    return {
        "kind": "plan",
        "number": number,
        "origin": origin,
        "steps": actions,
        "actions": sum(1 for s in steps if not str(s[0]).startswith("!!")),
        **extra,
    }


def execute_monitored(
    environment: str | Path | SemanticMap,
    robot: str | Path | Platform,
    steps: Sequence[Sequence[Any]],
    *,
    replanner: Replanner | None = None,
    max_replans: int = DEFAULT_REPLANS,
    options: RunOptions | None = None,
    start_region: str | None = None,
    plan_label: str = "the chosen plan",
) -> MonitoredRun:
    """Execute ``steps`` with monitoring: on a failed step, replan (``replanner``) from the observed
    state and go on, at most ``max_replans`` times (0: stop at the first failure; negative: a
    ``ReplanError``). Bad input (map, robot, plan) raises a ``SimulatorError`` before anything moves;
    anything that goes wrong later (a replan the planner refuses) ends the run as failed, with the reason,
    and keeps what was run."""
    limit = check_replan_limit(max_replans)
    original = [tuple(s) for s in steps]
    events: list[dict[str, Any]] = [_plan_event(original, "original", 1, label=plan_label)]
    replans = 0
    outcome, reason = "failed", ""
    with ExecutionSession(environment, robot, start_region=start_region, options=options) as session:
        prepared = session.prepare(list(original))
        choice: PlanChoice | None = replanner.choice_for(original) if replanner is not None else None
        current = original
        while True:
            offset = len(session.reports)
            failed = session.run(prepared, progress_offset=offset, progress_total=offset + len(prepared))
            if failed is None:
                break
            index = offset + len(prepared) - session.unrun - 1  # into the whole run
            in_plan = index - offset  # into the current plan
            observed = session.observe()
            events.append(
                {
                    "kind": "failure",
                    "step": index + 1,
                    "plan_step": in_plan + 1,
                    "action": list(failed.step),
                    "reason": failed.reason,
                    "time": round(failed.started_at + failed.sim_time, 3),
                    "observed": observed.to_dict(),
                }
            )
            if session.error is not None:
                reason = failed.reason
                break
            if observed.region is None and limit > replans and replanner is not None:
                t0 = session.world.time
                reached = session.back_off()
                observed = session.observe()
                events.append(
                    {
                        "kind": "recovery",
                        "action": f"back to {reached}"
                        if reached
                        else f"backing off failed: {session.back_off_failure}",
                        "region": reached,
                        "seconds": round(session.world.time - t0, 3),
                        "observed": observed.to_dict(),
                    }
                )
            if replans >= limit or replanner is None or choice is None:
                reason = f"step {index + 1} {' '.join(map(str, failed.step))} failed: {failed.reason}; " + (
                    "replanning is off (replan limit 0)" if limit == 0 else f"the replan limit {limit} is reached"
                )
                break
            replans += 1
            try:
                failed_before = [tuple(e["action"]) for e in events if e["kind"] == "failure"]
                answer = replanner.replan(choice, in_plan, observed, avoid=failed_before)
            except (DeliberationError, ShopError) as exc:
                events.append({"kind": "replan", "number": replans, "found": False, "explanation": str(exc)})
                reason = f"replanning after step {index + 1} failed: {exc}"
                break
            events.append({"kind": "replan", "number": replans, "after_step": index + 1, **answer.to_dict()})
            if answer.chosen is None:
                reason = f"step {index + 1} failed: {failed.reason}; {answer.explanation}"
                break
            choice = answer.chosen
            current = [tuple(s) for s in choice.steps]
            try:
                prepared = session.prepare(list(current))
            except SimulatorError as exc:  # a new plan the executor refuses ends the run; what ran is kept
                reason = f"the new plan {replans} cannot be executed: {exc}"
                break
            events.append(_plan_event(current, "replan", replans + 1, tasks=list(answer.tasks)))
        report = session.report(goal_steps=original if any(s[0] == "!release" for s in original) else None)
    if not reason and report.success:
        outcome = "succeeded"
    elif not reason:
        reason = "; ".join(c["detail"] for c in report.checks.values() if not c.get("ok")) or "a step failed"
    events.append(
        {
            "kind": "outcome",
            "outcome": outcome,
            "reason": reason,
            "replans": replans,
            "sim_time": round(report.sim_time, 3),
            "steps": len(report.steps),
        }
    )
    return MonitoredRun(report, events, replans, outcome, reason)


class AttemptResult(Protocol):
    """What plan-and-verify needs of one attempt: a :class:`MonitoredRun`, or what the site stored of it."""

    @property
    def success(self) -> bool: ...

    @property
    def sim_time(self) -> float: ...

    outcome: str
    reason: str
    replans: int

    def to_dict(self) -> dict[str, Any]: ...


@dataclass
class Attempt:
    plan_index: int  # into the request's plans
    run: AttemptResult
    extra: dict[str, Any] = field(default_factory=dict)  # e.g. the site's stored simulation run

    def to_dict(self) -> dict[str, Any]:
        return {
            "plan_index": self.plan_index,
            "outcome": self.run.outcome,
            "reason": self.run.reason,
            "replans": self.run.replans,
            "sim_time": round(self.run.sim_time, 3),
            **self.extra,
        }


@dataclass
class Verification:
    """Plans tried in simulation, in order, and the verdict: ``verified`` with the plan that succeeded
    and its simulated duration, or why none could be verified."""

    attempts: list[Attempt] = field(default_factory=list)
    verified: bool = False
    plan_index: int | None = None
    sim_time: float | None = None
    reason: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "verified": self.verified,
            "mark": "verified in simulation" if self.verified else "not verified",
            "plan_index": self.plan_index,
            "sim_time": None if self.sim_time is None else round(self.sim_time, 3),
            "reason": self.reason,
            "attempts": [a.to_dict() for a in self.attempts],
        }


def verification_order(plans: int, chosen: int | None) -> list[int]:
    """The chosen plan first, then the others in the planner's order."""
    first = [chosen] if chosen is not None and 0 <= chosen < plans else []
    return first + [i for i in range(plans) if i not in first]


def verify_plans(
    environment: str | Path | SemanticMap,
    robot: str | Path | Platform,
    plans: Sequence[Sequence[Sequence[Any]]],
    *,
    chosen: int | None = 0,
    replanner: Replanner | None = None,
    max_replans: int = DEFAULT_REPLANS,
    options_for: Callable[[int], RunOptions] | None = None,
    on_attempt: Callable[[Attempt], None] | None = None,
    attempt: Callable[[int], AttemptResult] | None = None,
) -> Verification:
    """Plan and verify: each plan (the chosen first), executed monitored (replanning up to
    ``max_replans`` times) in a fresh world, until one succeeds. ``on_attempt`` sees each attempt as it
    ends. ``attempt(index)``, when given, executes plan ``index`` instead (the site: a stored
    simulation run each, so a job that dies later loses nothing); the loop and the verdict stay here."""
    limit = check_replan_limit(max_replans)
    verification = Verification()
    if not plans:
        verification.reason = "there is no plan to verify"
        return verification
    for index in verification_order(len(plans), chosen):
        if attempt is not None:
            run: AttemptResult = attempt(index)
        else:
            run = execute_monitored(
                environment,
                robot,
                plans[index],
                replanner=replanner,
                max_replans=limit,
                options=options_for(index) if options_for is not None else RunOptions(record=False),
                plan_label=f"plan {index + 1} of {len(plans)}",
            )
        tried = Attempt(index, run)
        verification.attempts.append(tried)
        if on_attempt is not None:
            on_attempt(tried)
        if run.success:
            verification.verified = True
            verification.plan_index = index
            verification.sim_time = run.sim_time
            return verification
    verification.reason = "no plan could be verified in simulation: " + "; ".join(
        f"plan {a.plan_index + 1}: {a.run.reason}" for a in verification.attempts
    )
    return verification


def environment_map(
    environment_iri: str, sources: Sequence[Source], deliberation: Deliberation | None = None
) -> SemanticMap:
    """The simulator's map of ``environment_iri`` from the request's knowledge: the documents that
    describe something in that map (``knowrob:describedInMap``) or define it, read as one graph."""
    from rdflib import Graph, URIRef

    from planner.deliberation.namespaces import KNOWROB, expand

    d = deliberation or DEFAULT
    env = URIRef(expand(environment_iri))
    graph = Graph()
    names = []
    for source in sources:
        g = d.graphs.graph(source)
        if (None, KNOWROB.describedInMap, env) in g or (env, None, None) in g:
            graph += g
            names.append(source.name)
    if not names:
        raise SemanticMapError(f"no document of the knowledge describes the map {environment_iri}")
    return semantic_map_from_graph(graph, ", ".join(names))


def verify_request(
    task_iri: str,
    robot_iri: str,
    environment_iri: str,
    sources: Sequence[Source],
    *,
    plans: Sequence[Sequence[Sequence[Any]]],
    chosen: int | None,
    params: dict[str, str] | None = None,
    max_replans: int = DEFAULT_REPLANS,
    simulator_robot: str | Path | Platform | None = None,
    deliberation: Deliberation | None = None,
    progress: Callable[[int, int, Step], None] | None = None,
    on_attempt: Callable[[Attempt], None] | None = None,
    record: bool = False,
) -> Verification:
    """Plan and verify for a request already planned (``plans``, ``chosen``): the map from its
    knowledge, the robot's simulator model (by default the one named after the robot individual, as the
    site simulates), replanning on the same knowledge. What ``python -m planner instantiate --verify``
    and the site's "plan and verify" job call."""
    from planner.owl.names import local_name

    limit = check_replan_limit(max_replans)
    semantic_map = environment_map(environment_iri, sources, deliberation)
    robot = simulator_robot if simulator_robot is not None else local_name(robot_iri)
    replanner = (
        Replanner(task_iri, robot_iri, environment_iri, sources, params=params, deliberation=deliberation)
        if limit > 0
        else None
    )
    return verify_plans(
        semantic_map,
        robot,
        plans,
        chosen=chosen,
        replanner=replanner,
        max_replans=limit,
        options_for=lambda _i: RunOptions(record=record, progress=progress),
        on_attempt=on_attempt,
    )


def verify_command(args: Any, result: Any, sources: Sequence[Source]) -> dict[str, Any] | None:
    """``python -m planner instantiate --verify``: the verification of ``result`` as JSON-able data with
    a ``text`` line for people; None (after a message on stderr) for bad input (a replan limit, a map or
    robot the simulator cannot use)."""
    import sys

    try:
        verification = verify_request(
            result.task,
            result.robot,
            result.environment,
            sources,
            plans=[p.steps for p in result.plans],
            chosen=result.chosen,
            params=_params_of(args),
            max_replans=check_replan_limit(args.replans),
            simulator_robot=args.sim_robot,
        )
    except (DeliberationError, SimulatorError) as exc:
        print(f"error: --verify: {exc}", file=sys.stderr)
        return None
    data = verification.to_dict()
    if verification.verified:
        assert verification.plan_index is not None and verification.sim_time is not None
        data["text"] = (
            f"verified in simulation: plan {verification.plan_index + 1} succeeded in "
            f"{verification.sim_time:.1f} s simulated"
            + (
                f" after {verification.attempts[-1].run.replans} replan(s)"
                if verification.attempts[-1].run.replans
                else ""
            )
        )
    else:
        data["text"] = "not verified: " + verification.reason
    data["runs"] = [a.run.to_dict() for a in verification.attempts]
    return data


def _params_of(args: Any) -> dict[str, str]:
    from planner.deliberation.parameters import parse_assignments

    params = dict(parse_assignments(args.param))
    start = getattr(args, "start", None)
    if start:
        from planner.deliberation.map_geometry import START_PARAM

        params[START_PARAM] = start
    return params
