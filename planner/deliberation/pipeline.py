"""The paper's Fig. 3 pipeline as one service function: OWL knowledge -> capability check -> initial
state -> SHOP2 domain and problem -> all plans, the shortest chosen -> CRAM plan.

`instantiate` is what the command line (``python -m planner instantiate``) and the site call. The
knowledge comes as `Source` values (or ``(name, bytes, format)`` triples), so the site can pass
document revisions without files. Everything before planning is cached per set of source hashes and
request, so a second request on unchanged knowledge skips parsing and compiling.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass, field

from rdflib import URIRef

from .annotations import CompiledDomain, compile_domain
from .capabilities import CapabilityReport, RobotCapabilities, match
from .cpl import write_cpl
from .errors import AnnotationError, DeliberationError, UnknownIdentifierError
from .knowledge import Knowledge
from .namespaces import KNOWROB, expand, local_name, symbol
from .recipes import PlannedAction, task_network
from .shop_syntax import ProblemSpec
from .sources import GraphCache, Source
from .world_state import InitialState, build_initial_state

Progress = Callable[[str, dict], None]


class PlanningUnavailable(DeliberationError):
    """The HTN planner (planner.shop) cannot be imported."""


@dataclass(frozen=True)
class PlanSummary:
    steps: tuple[tuple, ...]  # ("!op", "arg", ...) including internal "!!" steps, as found
    cost: float
    actions: int  # steps that are not internal

    def to_dict(self) -> dict:
        return {"steps": [list(s) for s in self.steps], "cost": self.cost, "actions": self.actions}


@dataclass(frozen=True)
class Compiled:
    """Everything a plan request needs before search; cached."""

    kb: Knowledge
    report: CapabilityReport
    state: InitialState | None
    domain: CompiledDomain | None
    network: tuple[PlannedAction, ...]
    domain_text: str
    problem_text: str
    parsed: tuple | None  # (planner Domain, planner Problem)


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
    explanation: dict | None
    explanation_text: str
    tree: dict | None
    limit: str | None
    timings: dict = field(default_factory=dict)
    network: tuple = ()
    cached: bool = False

    @property
    def executable(self) -> bool:
        """The robot can do the task here: it has what the recipe needs and a plan exists."""
        return self.report.executable and self.chosen is not None

    @property
    def chosen_plan(self) -> PlanSummary | None:
        return None if self.chosen is None else self.plans[self.chosen]

    def to_dict(self) -> dict:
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
            "tasks": [t.task.text() for t in self.network],
            "explanation": self.explanation,
            "explanation_text": self.explanation_text,
            "limit": self.limit,
            "cached": self.cached,
        }


def as_sources(items) -> tuple[Source, ...]:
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

    def __init__(self, capacity: int = 32):
        self.graphs = GraphCache()
        self._kbs: OrderedDict = OrderedDict()
        self._compiled: OrderedDict = OrderedDict()
        self._capacity = capacity
        self._lock = threading.Lock()

    def clear(self) -> None:
        self.graphs.clear()
        with self._lock:
            self._kbs.clear()
            self._compiled.clear()

    def _remember(self, table: OrderedDict, key, value):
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

    def compile(self, task, robot, environment, sources, params, timings, progress) -> tuple[Compiled, bool]:
        key = (
            tuple(sorted(s.digest for s in sources)),
            str(task),
            str(robot),
            str(environment),
            tuple(sorted(params.items())),
        )
        with self._lock:
            hit = self._compiled.get(key)
        if hit is not None:
            return hit, True
        t0 = time.perf_counter()
        progress("parse", {"documents": len(sources)})
        kb = self.knowledge(sources)
        t1 = time.perf_counter()
        timings["parse"] = t1 - t0
        kb.require(task, "task")
        kb.require(robot, "robot")
        kb.require(environment, "environment")
        for prop, value in params.items():  # a typo here would only show up as "no plan"
            kb.require(URIRef(value), f"parameter {local_name(prop)}")
        progress("match", {})
        report = match(kb, task, robot, RobotCapabilities(kb, robot))
        t2 = time.perf_counter()
        timings["match"] = t2 - t1
        if not report.executable:
            compiled = Compiled(kb, report, None, None, (), "", "", None)
            self._remember(self._compiled, key, compiled)
            return compiled, False
        progress("compile", {})
        state = build_initial_state(kb, robot, environment)
        domain = compile_domain(kb, robot, name=f"deliberation-{symbol(robot)}")
        members = [URIRef(i.iri) for i in state.symbols.values() if i.kind in ("object", "location")]
        network = tuple(task_network(kb, task, domain.links, robot=robot, params=params, environment_members=members))
        problem = ProblemSpec(
            f"{symbol(task)}-{symbol(robot)}-{symbol(environment)}",
            domain.spec.name,
            state.facts,
            tuple(a.task for a in network),
        )
        about = f"task {task}\nrobot {robot}\nenvironment {environment}"
        domain_text = domain.spec.text("SHOP2 domain compiled from the HTN annotations for\n" + about)
        problem_text = problem.text("SHOP2 problem compiled from the semantic map, the SRDL and the recipe:\n" + about)
        shop = _shop()
        try:
            parsed = (
                shop.parse_domain(domain_text, source=f"<domain compiled for {local_name(robot)}>"),
                shop.parse_problems(problem_text, source=f"<problem {problem.name}>")[0],
            )
        except shop.ShopError as exc:  # the annotations compiled to something the planner refuses
            raise AnnotationError(
                f"the HTN annotations compile to a domain the planner refuses: {exc} "
                f"(write it out with --shop-out to see the line)"
            ) from exc
        timings["compile"] = time.perf_counter() - t2
        compiled = Compiled(kb, report, state, domain, network, domain_text, problem_text, parsed)
        self._remember(self._compiled, key, compiled)
        return compiled, False

    def instantiate(
        self,
        task_iri,
        robot_iri,
        environment_iri,
        sources,
        *,
        params=None,
        progress: Progress | None = None,
        time_limit: float | None = 30.0,
        max_nodes: int | None = None,
        cpl_name: str = "generated-plan",
    ) -> InstantiationResult:
        started = time.perf_counter()
        progress = progress or (lambda stage, info: None)
        sources = as_sources(sources)
        task, robot, environment = expand(str(task_iri)), expand(str(robot_iri)), expand(str(environment_iri))
        resolved = resolve_params(params or {})
        timings: dict = {}
        compiled, cached = self.compile(task, robot, environment, sources, resolved, timings, progress)
        common = dict(
            task=str(task),
            robot=str(robot),
            environment=str(environment),
            report=compiled.report,
            domain_text=compiled.domain_text,
            problem_text=compiled.problem_text,
            network=compiled.network,
            cached=cached,
        )
        if compiled.parsed is None:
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
        shop = _shop()
        t0 = time.perf_counter()
        progress("plan", {})
        result = shop.find_plans(
            *compiled.parsed,
            which="all",
            time_limit=time_limit,
            max_nodes=max_nodes,
            progress=lambda n: progress("plan", {"nodes_expanded": n}),
        )
        timings["plan"] = time.perf_counter() - t0
        plans = tuple(
            PlanSummary(tuple((s.name, *s.args) for s in p.steps), float(p.cost), len(p.actions)) for p in result.plans
        )
        chosen = min(range(len(plans)), key=lambda i: (plans[i].actions, i)) if plans else None
        cpl, tree, explanation, text = "", None, None, ""
        if chosen is not None:
            t1 = time.perf_counter()
            progress("cpl", {})
            cpl = write_cpl(
                result.plans[chosen].steps,
                compiled.state.facts,
                compiled.state.symbols,
                name=cpl_name,
                comment=f"CRAM plan for {local_name(task)} on {local_name(robot)} in {local_name(environment)}\n"
                f"plan {chosen + 1} of {len(plans)}, {plans[chosen].actions} actions",
            )
            timings["cpl"] = time.perf_counter() - t1
            try:
                tree = result.plans[chosen].tree.to_dict()
            except AttributeError:
                tree = None
        else:
            if result.explanation is not None:
                explanation = result.explanation.to_dict()
                text = result.explanation.to_text()
            if result.limit:
                text = f"search stopped by its {result.limit} limit before a plan was found. " + text
            else:
                failing = _first_failing_task(shop, compiled, time_limit)
                if failing is not None:
                    done, task = failing
                    explanation = dict(explanation or {}, failing_task=task)
                    before = ("after " + ", ".join(done) + " (which can be achieved), ") if done else ""
                    text = f"no plan: {before}the task {task} cannot be achieved.\n" + text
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


def _first_failing_task(shop, compiled: Compiled, time_limit) -> tuple[list[str], str] | None:
    """Which recipe task makes planning fail: the shortest prefix of the task network without a plan.
    The planner explains the top task; this says which step of the recipe the map or robot blocks."""
    tasks = [a.task for a in compiled.network]
    if len(tasks) < 2:
        return None
    facts = compiled.state.facts
    for k in range(1, len(tasks) + 1):
        problem = ProblemSpec("prefix", compiled.domain.spec.name, facts, tuple(tasks[:k]))
        found = shop.find_plans(
            compiled.parsed[0], shop.parse_problems(problem.text())[0], which="first", time_limit=time_limit
        )
        if found.limit:
            return None
        if not found.plans:
            return [t.text() for t in tasks[: k - 1]], tasks[k - 1].text()
    return None


def resolve_params(params: dict) -> dict:
    """``{"objectActedOn": "world:coke1"}`` -> full IRIs; a bare property name is a KnowRob one."""
    out = {}
    for prop, value in params.items():
        p = str(prop)
        if ":" not in p:
            p = str(KNOWROB[p])
        out[str(expand(p))] = expand(str(value))
    return out


def _shop():
    try:
        import planner.shop as shop

        shop.find_plans  # noqa: B018 - the API must be complete
    except (ImportError, AttributeError) as exc:
        raise PlanningUnavailable(f"the HTN planner planner.shop is not available: {exc}") from exc
    return shop


DEFAULT = Deliberation()


def instantiate(
    task_iri,
    robot_iri,
    environment_iri,
    graphs_or_sources,
    *,
    params=None,
    progress=None,
    time_limit: float | None = 30.0,
    max_nodes: int | None = None,
) -> InstantiationResult:
    """The service entry point: plan ``task`` for ``robot`` in ``environment`` from the given sources
    (`Source` values or ``(name, bytes, format)`` triples). Raises `DeliberationError` subclasses for
    input a person must fix; "no plan" and "robot cannot" are results, not errors."""
    return DEFAULT.instantiate(
        task_iri,
        robot_iri,
        environment_iri,
        graphs_or_sources,
        params=params,
        progress=progress,
        time_limit=time_limit,
        max_nodes=max_nodes,
    )


__all__ = [
    "instantiate",
    "Deliberation",
    "InstantiationResult",
    "PlanSummary",
    "as_sources",
    "resolve_params",
    "PlanningUnavailable",
    "UnknownIdentifierError",
]
