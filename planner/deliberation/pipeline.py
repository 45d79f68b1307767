"""The paper's Fig. 3 pipeline as one service function: OWL knowledge -> capability check -> initial
state -> SHOP2 domain and problem -> all plans, the shortest chosen -> CRAM plan.

`instantiate` is what the command line (``python -m planner instantiate``) and the site call. The
knowledge comes as `Source` values (or ``(name, bytes, format)`` triples), so the site can pass
document revisions without files. Everything before planning is cached per set of source hashes and
request, so a second request on unchanged knowledge skips parsing and compiling.

The domain and problem are built as :mod:`planner.shop` objects and planned with directly; their SHOP2
text (``domain_text``, ``problem_text``) is an export, for people, downloads and ``--shop-out``.

A request's ``time_limit`` is one deadline for all the search it does: the search for plans, the
explanation of a failure and the search for the recipe task that fails share it.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field, replace
from typing import Any, TypeVar

from rdflib import URIRef

from planner.owl.names import local_name, symbol
from planner.shop import Domain, Problem, SearchResult, ShopError, TaskList, find_plans, prepare
from planner.shop.plan import Plan
from planner.shop.terms import Term, format_term
from planner.shop.writer import write_domain, write_problem

from .annotations import CompiledDomain, compile_domain
from .capabilities import CapabilityReport, RobotCapabilities, match
from .cpl import write_cpl
from .errors import AnnotationError, DeliberationError, ParameterError, TimingError, UnknownIdentifierError
from .knowledge import Knowledge
from .map_geometry import with_map_facts
from .namespaces import KNOWROB, expand
from .parameters import ParameterSpec, parameter_problems, recipe_parameters
from .recipes import PlannedAction, task_network
from .sources import GraphCache, Source
from .timing import WHICH, Schedule, TimingModel, declares_durations, door_explanation, timed_domain, timing_model
from .world_state import InitialState, build_initial_state, map_members

Progress = Callable[[str, dict[str, Any]], None]
_K = TypeVar("_K")
_V = TypeVar("_V")


@dataclass(frozen=True)
class PlanSummary:
    steps: tuple[tuple[Term, ...], ...]  # ("!op", "arg", ...) including internal "!!" steps, as found
    cost: float
    actions: int  # steps that are not internal
    schedule: Schedule | None = None  # with time: each step's expected start and end, the door windows

    @property
    def duration(self) -> float | None:
        return None if self.schedule is None else self.schedule.duration

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"steps": [list(s) for s in self.steps], "cost": self.cost, "actions": self.actions}
        if self.schedule is not None:
            out["duration"] = round(self.schedule.duration, 3)
            out["times"] = [[round(t.start, 3), round(t.end, 3)] for t in self.schedule.times]
            out["doors"] = [o.to_dict() for o in self.schedule.openings]
        return out


@dataclass(frozen=True)
class Planning:
    """What a request plans with: the initial state, the compiled domain, the task network, and the
    planner's domain and problem built from them (with their SHOP2 text, an export)."""

    state: InitialState
    domain: CompiledDomain
    network: tuple[PlannedAction, ...]
    problem: Problem
    domain_text: str
    problem_text: str
    timing: TimingModel | None = None  # time-aware: the durations; domain and problem have the clock
    untimed_domain: Domain | None = None  # the same without time, for explaining a "no plan" with time
    untimed_problem: Problem | None = None


@dataclass(frozen=True)
class Compiled:
    """Everything a plan request needs before search; cached.  ``planning`` is None when the robot
    lacks what the recipe needs (the report says what)."""

    kb: Knowledge
    report: CapabilityReport
    planning: Planning | None


@dataclass(frozen=True)
class InstantiationResult:
    task: str
    robot: str
    environment: str
    report: CapabilityReport
    plans: tuple[PlanSummary, ...]
    chosen: int | None
    cpl: str
    domain_text: str
    problem_text: str
    explanation: dict[str, Any] | None
    explanation_text: str
    tree: dict[str, Any] | None
    limit: str | None
    timings: dict[str, float] = field(default_factory=dict)
    network: tuple[PlannedAction, ...] = ()
    cached: bool = False
    which: str = "shortest"
    timing: dict[str, Any] | None = None  # the durations planned with (None: planning without time)

    @property
    def executable(self) -> bool:
        """The robot can do the task here: it has what the recipe needs and a plan exists."""
        return self.report.executable and self.chosen is not None

    @property
    def chosen_plan(self) -> PlanSummary | None:
        return None if self.chosen is None else self.plans[self.chosen]

    def to_dict(self) -> dict[str, Any]:
        return {
            "executable": self.executable,
            "missing": list(self.report.missing),
            "plans": [p.to_dict() for p in self.plans],
            "chosen": self.chosen,
            "cpl": self.cpl,
            "timings": dict(self.timings),
            "task": self.task,
            "robot": self.robot,
            "environment": self.environment,
            "capabilities": self.report.to_dict(),
            "tasks": [task_text(t) for t in self.network],
            "explanation": self.explanation,
            "explanation_text": self.explanation_text,
            "limit": self.limit,
            "cached": self.cached,
            "which": self.which,
            "timed": self.timing is not None,
            "timing": self.timing,
        }


def task_text(action: PlannedAction) -> str:
    """A task of the network as SHOP2 writes it: ``(pick-up-object amigo-robot1 coke1)``."""
    return format_term(action.task.call())


def as_sources(items: Iterable[Source | tuple[str, bytes | str, str | None]]) -> tuple[Source, ...]:
    """`Source` values from sources or ``(name, bytes, format)`` triples (format may be None)."""
    out = []
    for item in items:
        if isinstance(item, Source):
            out.append(item)
        else:
            name, data, fmt = item
            out.append(Source(name, data if isinstance(data, bytes) else data.encode("utf-8"), fmt))
    return tuple(out)


class Deliberation:
    """The pipeline with its caches (parsed graphs, merged knowledge, compiled requests)."""

    def __init__(self, capacity: int = 32) -> None:
        self.graphs = GraphCache()
        self._kbs: OrderedDict[tuple[str, ...], Knowledge] = OrderedDict()
        self._compiled: OrderedDict[tuple[Any, ...], Compiled] = OrderedDict()
        # refusals are as deterministic as compilations: the same request is refused again without the work
        self._refused: OrderedDict[tuple[Any, ...], DeliberationError] = OrderedDict()
        self._capacity = capacity
        self._lock = threading.Lock()

    def clear(self) -> None:
        self.graphs.clear()
        with self._lock:
            self._kbs.clear()
            self._compiled.clear()
            self._refused.clear()

    def _remember(self, table: OrderedDict[_K, _V], key: _K, value: _V) -> None:
        with self._lock:
            table[key] = value
            table.move_to_end(key)
            while len(table) > self._capacity:
                table.popitem(last=False)

    def knowledge(self, sources: tuple[Source, ...]) -> Knowledge:
        key = tuple(sorted(s.digest for s in sources))
        with self._lock:
            kb = self._kbs.get(key)
        if kb is None:
            kb = Knowledge.merge([self.graphs.graph(s) for s in sources], [s.name for s in sources])
            self._remember(self._kbs, key, kb)
        return kb

    def compile(
        self,
        task: URIRef,
        robot: URIRef,
        environment: URIRef,
        sources: tuple[Source, ...],
        params: dict[str, URIRef],
        timings: dict[str, float],
        progress: Progress,
        timed: bool | None = None,
    ) -> tuple[Compiled, bool]:
        """Everything before the search for this request: (compiled, whether it came from the cache).
        ``timed``: plan with time (True), without (False), or with time when the knowledge states durations
        (None, the default)."""
        key = (
            tuple(sorted(s.digest for s in sources)),
            str(task),
            str(robot),
            str(environment),
            tuple(sorted(params.items())),
            timed,
        )
        with self._lock:
            hit = self._compiled.get(key)
            refused = self._refused.get(key)
        if hit is not None:
            return hit, True
        if refused is not None:
            raise refused.with_traceback(None)
        try:
            return self._compile(key, task, robot, environment, sources, params, timings, progress, timed)
        except DeliberationError as exc:
            self._remember(self._refused, key, exc)
            raise

    def _compile(
        self,
        key: tuple[Any, ...],
        task: URIRef,
        robot: URIRef,
        environment: URIRef,
        sources: tuple[Source, ...],
        params: dict[str, URIRef],
        timings: dict[str, float],
        progress: Progress,
        timed: bool | None,
    ) -> tuple[Compiled, bool]:
        t0 = time.perf_counter()
        progress("parse", {"documents": len(sources)})
        kb = self.knowledge(sources)
        t1 = time.perf_counter()
        timings["parse"] = t1 - t0
        kb.require(task, "task")
        kb.require(robot, "robot")
        kb.require(environment, "environment")
        progress("match", {})
        report = match(kb, task, robot, RobotCapabilities(kb, robot))
        t2 = time.perf_counter()
        timings["match"] = t2 - t1
        try:  # what the map lacks, derived from its geometry (map_geometry.py); a refusal keeps the verdict
            kb, params = with_map_facts(kb, environment, params)
        except DeliberationError as exc:
            exc.report = report
            raise
        # a typo or a value of the wrong type would only show up as "no plan": checked against the recipe
        members = map_members(kb, environment)
        problems = parameter_problems(kb, recipe_parameters(kb, task, members), params, members)
        planning = None
        try:
            if problems and not report.executable:
                raise ParameterError.of(problems)
            if report.executable:
                progress("compile", {})
                use_time = declares_durations(kb) if timed is None else timed
                planning = _planning(kb, task, robot, environment, params, problems, timed=use_time)
        except DeliberationError as exc:  # the verdict stays with the refusal: shown first either way
            exc.report = report
            raise
        if report.executable:
            timings["compile"] = time.perf_counter() - t2
        compiled = Compiled(kb, report, planning)
        self._remember(self._compiled, key, compiled)
        return compiled, False

    def check(
        self, task_iri: str, robot_iri: str, sources: Iterable[Source | tuple[str, bytes | str, str | None]]
    ) -> CapabilityReport:
        """The capability verdict alone (KnowRob's ``action_feasible_on_robot``), without a map or planning."""
        kb = self.knowledge(as_sources(sources))
        task, robot = expand(str(task_iri)), expand(str(robot_iri))
        kb.require(task, "task")
        kb.require(robot, "robot")
        return match(kb, task, robot, RobotCapabilities(kb, robot))

    def parameters(
        self, task_iri: str, environment_iri: str, sources: Iterable[Source | tuple[str, bytes | str, str | None]]
    ) -> list[ParameterSpec]:
        """The recipe's parameters with their types and the map's candidates (``--list-params``)."""
        kb = self.knowledge(as_sources(sources))
        task, environment = expand(str(task_iri)), expand(str(environment_iri))
        kb.require(task, "task")
        kb.require(environment, "environment")
        kb, _ = with_map_facts(kb, environment, {})  # derived symbolic poses and regions are candidates too
        return recipe_parameters(kb, task, map_members(kb, environment))

    def instantiate(
        self,
        task_iri: str,
        robot_iri: str,
        environment_iri: str,
        sources: Iterable[Source | tuple[str, bytes | str, str | None]],
        *,
        params: dict[str, str] | None = None,
        progress: Progress | None = None,
        time_limit: float | None = 30.0,
        max_nodes: int | None = None,
        cpl_name: str = "generated-plan",
        timed: bool | None = None,
        which: str = "shortest",
    ) -> InstantiationResult:
        """Plan ``task_iri`` for ``robot_iri`` in ``environment_iri`` (see :func:`instantiate`)."""
        if which not in WHICH:
            raise ParameterError(f"which plan: {which!r} is not one of {', '.join(WHICH)}")
        started = time.perf_counter()
        deadline = started + time_limit if time_limit is not None else None
        report_progress: Progress = progress or _no_progress
        source_tuple = as_sources(sources)
        task, robot, environment = expand(str(task_iri)), expand(str(robot_iri)), expand(str(environment_iri))
        resolved = resolve_params(params or {})
        timings: dict[str, float] = {}
        compiled, cached = self.compile(
            task, robot, environment, source_tuple, resolved, timings, report_progress, timed=timed
        )
        planning = compiled.planning
        if which == "fastest" and planning is not None and planning.timing is None:
            raise TimingError(
                "the fastest plan needs durations: the knowledge states none (plan:DurationDefault in the HTN "
                "annotations), or planning without time was asked for"
            )
        common: dict[str, Any] = dict(
            task=str(task),
            robot=str(robot),
            environment=str(environment),
            report=compiled.report,
            domain_text=planning.domain_text if planning else "",
            problem_text=planning.problem_text if planning else "",
            network=planning.network if planning else (),
            cached=cached,
            which=which,
            timing=planning.timing.to_dict() if planning and planning.timing else None,
        )
        if planning is None:
            timings["total"] = time.perf_counter() - started
            return InstantiationResult(
                plans=(),
                chosen=None,
                cpl="",
                explanation=None,
                explanation_text=compiled.report.explain(),
                tree=None,
                limit=None,
                timings=timings,
                **common,
            )
        t0 = time.perf_counter()
        report_progress("plan", {})
        result = _search(
            planning.domain.domain,
            planning.problem,
            which="all",
            deadline=deadline,
            max_nodes=max_nodes,
            progress=lambda n: report_progress("plan", {"nodes_expanded": n}),
        )
        timings["plan"] = time.perf_counter() - t0
        plans = tuple(_summary(p, planning.timing) for p in result.plans)
        chosen = _choose(plans, which)
        cpl, tree, explanation, text = "", None, None, ""
        if chosen is not None:
            t1 = time.perf_counter()
            report_progress("cpl", {})
            plan = result.plans[chosen]
            cpl = write_cpl(
                plan.steps,
                planning.state.facts,
                planning.state.symbols,
                name=cpl_name,
                frame=symbol(environment),
                comment=f"CRAM plan for {local_name(task)} on {local_name(robot)} in {local_name(environment)}\n"
                f"plan {chosen + 1} of {len(plans)}, {plans[chosen].actions} actions",
            )
            timings["cpl"] = time.perf_counter() - t1
            tree = plan.tree.to_dict() if plan.tree is not None else None
        else:
            if result.explanation is not None:
                explanation = result.explanation.to_dict()
                text = result.explanation.to_text()
            if result.limit:
                text = f"search stopped by its {result.limit} limit before a plan was found. " + text
            else:
                doors = _door_explanation(planning, deadline, max_nodes)
                if doors is not None:
                    explanation = dict(explanation or {}, late_doors=doors[1])
                    text = doors[0] + "\n" + text
                failing = _first_failing_task(planning, deadline, max_nodes)
                if failing is not None:
                    done, failed = failing
                    explanation = dict(explanation or {}, failing_task=failed)
                    before = ("after " + ", ".join(done) + " (which can be achieved), ") if done else ""
                    text = f"no plan: {before}the task {failed} cannot be achieved.\n" + text
        timings["total"] = time.perf_counter() - started
        return InstantiationResult(
            plans=plans,
            chosen=chosen,
            cpl=cpl,
            explanation=explanation,
            explanation_text=text,
            tree=tree,
            limit=result.limit,
            timings=timings,
            **common,
        )


def _no_progress(_stage: str, _info: dict[str, Any]) -> None:
    return None


def _summary(plan: Plan, model: TimingModel | None) -> PlanSummary:
    steps = tuple((s.name, *s.args) for s in plan.steps)
    schedule = model.schedule(steps) if model is not None else None
    return PlanSummary(steps, float(plan.cost), len(plan.actions), schedule)


def _choose(plans: tuple[PlanSummary, ...], which: str) -> int | None:
    """The plan to run: the shortest (fewest actions, the paper's choice), the cheapest (least cost) or the
    fastest (least expected duration); ties go to the plan found first."""
    if not plans:
        return None
    if which == "cheapest":
        return min(range(len(plans)), key=lambda i: (plans[i].cost, plans[i].actions, i))
    if which == "fastest":
        return min(range(len(plans)), key=lambda i: (plans[i].duration or 0.0, plans[i].actions, i))
    return min(range(len(plans)), key=lambda i: (plans[i].actions, i))


def _door_explanation(
    planning: Planning, deadline: float | None, max_nodes: int | None
) -> tuple[str, list[dict[str, Any]]] | None:
    """With time and no plan: the first plan without time, scheduled, says which door closes too soon."""
    if planning.timing is None or planning.untimed_domain is None or planning.untimed_problem is None:
        return None
    found = _search(
        planning.untimed_domain,
        planning.untimed_problem,
        which="first",
        deadline=deadline,
        max_nodes=max_nodes,
        explain=False,
    )
    if not found.plans:
        return None
    steps = [(s.name, *s.args) for s in found.plans[0].steps]
    return door_explanation(planning.timing, planning.timing.schedule(steps))


def _planning(
    kb: Knowledge,
    task: URIRef,
    robot: URIRef,
    environment: URIRef,
    params: dict[str, URIRef],
    problems: list[str],
    *,
    timed: bool = False,
) -> Planning:
    """The planner's domain and problem for the request, checked and compiled by the planner.
    ``problems`` are those of the given parameters; they are refused together with the missing ones.
    ``timed``: with a clock and durations (timing.py)."""
    state = build_initial_state(kb, robot, environment)
    domain = compile_domain(kb, robot, name=f"deliberation-{symbol(robot)}")
    untimed_domain = domain.domain
    timing = timing_model(kb, robot, state, untimed_domain) if timed else None
    if timing is not None:
        domain = replace(domain, domain=timed_domain(untimed_domain, timing))
    members = [URIRef(i.iri) for i in state.symbols.values() if i.kind in ("object", "location")]
    try:
        network = tuple(task_network(kb, task, domain.links, robot=robot, params=params, environment_members=members))
    except ParameterError as exc:
        raise ParameterError.of([*problems, *exc.problems]) from exc
    if problems:
        raise ParameterError.of(problems)
    untimed_problem = Problem(
        f"{symbol(task)}-{symbol(robot)}-{symbol(environment)}",
        domain.domain.name,
        state.facts,
        TaskList(True, tuple(a.task for a in network)),
        source=f"<problem for {symbol(robot)} in {symbol(environment)}>",
    )
    problem = untimed_problem if timing is None else replace(untimed_problem, state=state.facts + timing.facts)
    try:
        prepare(domain.domain, problem)
    except ShopError as exc:  # the annotations compiled to something the planner refuses
        raise AnnotationError(f"the HTN annotations compile to a domain the planner refuses: {exc}") from exc
    about = f"task {task}\nrobot {robot}\nenvironment {environment}"
    return Planning(
        state,
        domain,
        network,
        problem,
        write_domain(domain.domain, comment="SHOP2 domain compiled from the HTN annotations for\n" + about),
        write_problem(
            problem, comment="SHOP2 problem compiled from the semantic map, the SRDL and the recipe:\n" + about
        ),
        timing,
        untimed_domain if timing is not None else None,
        untimed_problem if timing is not None else None,
    )


def _search(domain: Domain, problem: Problem, **options: Any) -> SearchResult:
    """The planner's search; what it refuses at run time is an annotation error (it names the element)."""
    try:
        return find_plans(domain, problem, **options)
    except ShopError as exc:
        raise AnnotationError(f"the HTN annotations compile to a domain the planner refuses: {exc}") from exc


def _first_failing_task(
    planning: Planning, deadline: float | None, max_nodes: int | None
) -> tuple[list[str], str] | None:
    """Which recipe task makes planning fail: the shortest prefix of the task network without a plan.
    The planner explains the top task; this says which step of the recipe the map or robot blocks.

    The top-level tasks are ordered and SHOP never looks ahead, so every plan for a prefix starts with
    a plan for each shorter prefix: once a prefix has no plan, no longer one has.  The shortest such
    prefix is found by bisection, in about log2(n) searches, which share the request's deadline."""
    tasks = [a.task for a in planning.network]
    if len(tasks) < 2:
        return None
    shortest_failing, longest_planned = len(tasks), 0  # the whole network has no plan
    while longest_planned + 1 < shortest_failing:
        k = (longest_planned + shortest_failing) // 2
        prefix = Problem(
            "prefix", planning.problem.domain_name, planning.problem.state, TaskList(True, tuple(tasks[:k]))
        )
        found = _search(
            planning.domain.domain, prefix, which="first", deadline=deadline, max_nodes=max_nodes, explain=False
        )
        if found.limit:
            return None
        if found.plans:
            longest_planned = k
        else:
            shortest_failing = k
    texts = [format_term(t.call()) for t in tasks]
    return texts[: shortest_failing - 1], texts[shortest_failing - 1]


def resolve_params(params: dict[str, str]) -> dict[str, URIRef]:
    """``{"objectActedOn": "world:coke1"}`` -> full IRIs; a bare property name is a KnowRob one."""
    out = {}
    for prop, value in params.items():
        p = str(prop)
        if ":" not in p:
            p = str(KNOWROB[p])
        out[str(expand(p))] = expand(str(value))
    return out


DEFAULT = Deliberation()


def instantiate(
    task_iri: str,
    robot_iri: str,
    environment_iri: str,
    graphs_or_sources: Iterable[Source | tuple[str, bytes | str, str | None]],
    *,
    params: dict[str, str] | None = None,
    progress: Progress | None = None,
    time_limit: float | None = 30.0,
    max_nodes: int | None = None,
    timed: bool | None = None,
    which: str = "shortest",
) -> InstantiationResult:
    """The service entry point: plan ``task`` for ``robot`` in ``environment`` from the given sources
    (`Source` values or ``(name, bytes, format)`` triples). Raises `DeliberationError` subclasses for
    input a person must fix; "no plan" and "robot cannot" are results, not errors.  ``time_limit``
    (seconds) bounds all the searching the request does, together.  ``timed``: plan with time (a clock,
    durations, door windows: timing.py) when True, without when False, and with time when the knowledge
    states durations when None.  ``which`` chooses the plan: ``shortest`` (fewest actions, the paper's
    choice), ``cheapest`` (least cost) or ``fastest`` (least expected duration; needs time)."""
    return DEFAULT.instantiate(
        task_iri,
        robot_iri,
        environment_iri,
        graphs_or_sources,
        params=params,
        progress=progress,
        time_limit=time_limit,
        max_nodes=max_nodes,
        timed=timed,
        which=which,
    )


__all__ = [
    "instantiate",
    "Deliberation",
    "InstantiationResult",
    "PlanSummary",
    "as_sources",
    "resolve_params",
    "task_text",
    "UnknownIdentifierError",
]
