"""Replanning from what execution observed: the observed state (``planner.deliberation.observed``) ->
the facts of a new initial state, and the remaining task of the recipe planned again from there.

The new initial state is the request's own (``world_state.build_initial_state``: the map, the SRDL, the
recipe's static facts) with the facts that change during execution replaced by what was observed: where
the robot is, what each arm holds, its grippers and parked arms, the tray, what each object rests on,
each door's state. Everything else (the topology, reachability, types) stays as the map says.

The remaining task is the suffix of the recipe's task network from the top-level task the failed step
belonged to (found from the executed plan's decomposition tree). When that suffix has no plan from the
observed state (e.g. the drink fell out of the hand while it was carried: "carry" needs it in hand), the
tasks before it are put back one by one, since their effects were lost, until a plan is found or the
whole network has none.

Pure planning: no simulator here (``simulator.monitoring`` runs the loop)."""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

from rdflib import URIRef

from planner.shop import Problem, TaskList, find_plans, prepare
from planner.shop.model import Atom
from planner.shop.plan import Plan, TreeNode
from planner.shop.terms import Term, format_term

from .errors import DeliberationError
from .namespaces import expand
from .observed import ObservedState
from .pipeline import DEFAULT, Deliberation, Planning, as_sources, resolve_params
from .sources import Source
from .timing import CLOCK, OPEN_UNTIL
from .world_state import InitialState

# Facts of the initial state that execution changes; each is replaced by what was observed.
ROBOT_FACTS = ("robot-at",)
ARM_FACTS = ("holds", "gripper-state", "arm-parked")
TRAY_FACTS = ("on-tray", "tray-config")
OBJECT_FACTS = ("on-physical", "object-at")
DOOR_FACTS = ("door-state",)
# With time (timing.py): the clock and each door's window are observed too.
CLOCK_FACTS = (CLOCK,)
WINDOW_FACTS = (OPEN_UNTIL,)


class ReplanError(DeliberationError):
    """A replan that cannot be attempted: a bad limit, a request the robot cannot plan, an observed
    state naming a robot or region the request does not know."""


def check_replan_limit(limit: Any) -> int:
    """The replan limit as an int: 0 means no replanning; negative or not a whole number is an error."""
    if isinstance(limit, bool):
        raise ReplanError(f"the replan limit must be a whole number (0: no replanning), not {limit!r}")
    if not isinstance(limit, int):
        try:
            number = float(limit)
        except (TypeError, ValueError):
            raise ReplanError(f"the replan limit must be a whole number (0: no replanning), not {limit!r}") from None
        if not number.is_integer():
            raise ReplanError(f"the replan limit must be a whole number (0: no replanning), not {limit!r}")
        limit = int(number)
    if limit < 0:
        raise ReplanError(f"the replan limit must be 0 (no replanning) or more, not {limit}")
    return int(limit)


def observed_facts(state: InitialState, observed: ObservedState) -> tuple[Atom, ...]:
    """The initial state's facts with the changing ones replaced by ``observed`` (see the module's doc).
    An observed robot, arm, object or door the state does not know is an error (a different request);
    a robot between regions is where it was last (``last_region``: where the drive that stopped began)."""
    robot = observed.robot
    symbols = state.symbols
    if robot not in symbols:
        raise ReplanError(f"the observed state is of {robot!r}, not a robot of this request")
    region = observed.region or observed.last_region
    if region is not None and region not in symbols:
        raise ReplanError(f"the observed region {region!r} is not a region of the map")
    arms = {str(f[1]) for f in state.facts if f[0] == "arm-of" and f[2] == robot}
    for what, names in (("arm", observed.holding), ("arm", observed.grippers), ("object", observed.objects)):
        unknown = sorted(n for n in names if n not in symbols)
        if unknown:
            raise ReplanError(f"the observed state names {what}(s) {', '.join(unknown)} this request does not know")
    moved = set(observed.objects) | set(observed.holding.values()) | set(observed.on_tray)
    trays = {str(f[1]) for f in state.facts if f[0] == "tray-of" and f[2] == robot}

    def changes(f: Atom) -> bool:
        name = f[0]
        if name in ROBOT_FACTS:
            return f[1] == robot and region is not None
        if name in ARM_FACTS:
            return f[1] in arms
        if name in TRAY_FACTS:
            return (f[2] if name == "on-tray" else f[1]) in trays
        if name in OBJECT_FACTS:
            return f[1] in moved
        if name in DOOR_FACTS:
            return f[1] in observed.doors
        if name in CLOCK_FACTS:
            return True
        if name in WINDOW_FACTS:
            door = observed.doors.get(str(f[1]))
            return door is not None and door.open_until is not None
        return False

    timed = any(f[0] in CLOCK_FACTS for f in state.facts)

    facts: list[Atom] = [f for f in state.facts if not changes(f)]
    if region is not None:
        facts.append(("robot-at", robot, region))
    for arm in sorted(arms):
        held = observed.holding.get(arm)
        if held is not None:
            facts.append(("holds", arm, held))
        facts.append(("gripper-state", arm, observed.grippers.get(arm, "object-state-closed")))
        if arm in observed.parked:
            facts.append(("arm-parked", arm))
    for tray in sorted(trays):
        facts += [("on-tray", obj, tray) for obj in observed.on_tray]
        if observed.tray_configuration in ("tray-up", "tray-down"):
            facts.append(("tray-config", tray, observed.tray_configuration))
    for name, obj in sorted(observed.objects.items()):
        if obj.on is not None and obj.on in symbols:
            facts.append(("on-physical", name, obj.on))
    for name, door in sorted(observed.doors.items()):
        facts.append(
            ("door-state", name, "object-state-open" if door.open_at(observed.time) else "object-state-closed")
        )
        if timed and door.open_until is not None:
            facts.append((OPEN_UNTIL, name, round(door.open_until, 3)))
    if timed:  # the planner's clock goes on from the time of the observation
        facts.append((CLOCK, round(observed.time, 3)))
    return tuple(dict.fromkeys(facts))


def observed_initial_state(state: InitialState, observed: ObservedState) -> InitialState:
    """``state`` with :func:`observed_facts` and the objects' observed poses (the CPL's designators)."""
    symbols = dict(state.symbols)
    for name, obj in observed.objects.items():
        if name in symbols:
            symbols[name] = replace(symbols[name], pose=obj.pose)
    start = observed.region or observed.last_region or state.start_region
    return InitialState(observed_facts(state, observed), symbols, state.robot, start)


def step_roots(roots: Sequence[TreeNode]) -> list[int]:
    """For each plan step (by index), the top-level task (index into ``roots``) it belongs to."""
    owner: dict[int, int] = {}

    def walk(node: TreeNode, root: int) -> None:
        if node.step is not None:
            owner[node.step] = root
        for child in node.children:
            walk(child, root)

    for i, root in enumerate(roots):
        walk(root, i)
    return [owner[k] for k in sorted(owner)]


@dataclass(frozen=True)
class PlanChoice:
    """A plan with what replanning needs of it: its steps, the tasks of the network it achieves (an
    offset into the request's network) and, per step, which of those tasks it belongs to."""

    steps: tuple[tuple[Term, ...], ...]
    cost: float
    actions: int
    offset: int  # the first task of the request's network this plan achieves
    owners: tuple[int, ...]  # per step: the index (into the network) of the top-level task it belongs to

    def to_dict(self) -> dict[str, Any]:
        return {"steps": [list(s) for s in self.steps], "cost": self.cost, "actions": self.actions}


@dataclass(frozen=True)
class Replan:
    """The answer of one replan: the plans found from the observed state (the chosen one first), the
    tasks planned (``tasks``), how long it took, or why nothing was found."""

    plans: tuple[PlanChoice, ...]
    tasks: tuple[str, ...]
    facts_changed: tuple[tuple[list[str], list[str]], ...]  # (removed, added) facts, as text
    seconds: float
    explanation: str = ""
    state: InitialState | None = field(default=None, compare=False)

    @property
    def chosen(self) -> PlanChoice | None:
        return self.plans[0] if self.plans else None

    def to_dict(self) -> dict[str, Any]:
        return {
            "found": bool(self.plans),
            "plans": len(self.plans),
            "chosen": self.chosen.to_dict() if self.chosen else None,
            "tasks": list(self.tasks),
            "removed": self.facts_changed[0][0] if self.facts_changed else [],
            "added": self.facts_changed[0][1] if self.facts_changed else [],
            "seconds": round(self.seconds, 4),
            "explanation": self.explanation,
        }


class Replanner:
    """One plan request (task, robot, environment, knowledge, parameters) that can be planned again from
    observed states. The request is compiled once (the pipeline's cache), as the first plan was."""

    def __init__(
        self,
        task_iri: str,
        robot_iri: str,
        environment_iri: str,
        sources: Iterable[Source | tuple[str, bytes | str, str | None]],
        *,
        params: dict[str, str] | None = None,
        deliberation: Deliberation | None = None,
        time_limit: float | None = 30.0,
        timed: bool | None = None,
    ) -> None:
        """``timed`` as for ``Deliberation.instantiate``: replan with time (a clock going on from the
        observed time, the observed door windows), without, or as the knowledge says (None)."""
        self.deliberation = deliberation or DEFAULT
        self.time_limit = time_limit
        task, robot, environment = expand(str(task_iri)), expand(str(robot_iri)), expand(str(environment_iri))
        compiled, _ = self.deliberation.compile(
            URIRef(task),
            URIRef(robot),
            URIRef(environment),
            as_sources(sources),
            resolve_params(params or {}),
            {},
            lambda _stage, _info: None,
            timed=timed,
        )
        if compiled.planning is None:
            raise ReplanError(f"{robot} cannot execute {task}: {compiled.report.explain()}")
        self.planning: Planning = compiled.planning
        self.tasks = tuple(a.task for a in self.planning.network)
        self._original: tuple[PlanChoice, ...] | None = None
        self._untimed: tuple[PlanChoice, ...] | None = None

    @property
    def state(self) -> InitialState:
        return self.planning.state

    def task_texts(self, offset: int = 0) -> tuple[str, ...]:
        return tuple(format_term(t.call()) for t in self.tasks[offset:])

    def original_plans(self) -> tuple[PlanChoice, ...]:
        """The request's plans from its initial state, in the planner's order, with their trees."""
        if self._original is None:
            result = find_plans(
                self.planning.domain.domain, self.planning.problem, which="all", deadline=self._deadline()
            )
            self._original = tuple(self._choice(p, 0) for p in result.plans)
        return self._original

    def _untimed_plans(self) -> tuple[PlanChoice, ...]:
        """With time: the request's plans without time (a plan made without time, replanned with it)."""
        p = self.planning
        if self._untimed is None:
            self._untimed = ()
            if p.untimed_domain is not None and p.untimed_problem is not None:
                found = find_plans(p.untimed_domain, p.untimed_problem, which="all", deadline=self._deadline())
                self._untimed = tuple(self._choice(plan, 0) for plan in found.plans)
        return self._untimed

    def choice_for(self, steps: Sequence[Sequence[Term]]) -> PlanChoice:
        """The request's plan with these steps (planned with time or, when the request has time, without);
        a plan the request did not produce (a plan file) counts as achieving the whole network, each step
        owned by the first task, so a failure replans it all."""
        wanted = tuple(tuple(s) for s in steps)
        for choice in (*self.original_plans(), *self._untimed_plans()):
            if choice.steps == wanted:
                return choice
        return PlanChoice(wanted, 0.0, sum(1 for s in wanted if not str(s[0]).startswith("!!")), 0, (0,) * len(wanted))

    def replan(
        self,
        plan: PlanChoice,
        failed_step: int,
        observed: ObservedState,
        *,
        avoid: Iterable[Sequence[Term]] = (),
    ) -> Replan:
        """Plan the rest of the request from ``observed``, after step ``failed_step`` (0-based, into
        ``plan.steps``) of ``plan`` failed: from the task that step belonged to, or earlier (see the
        module's doc). ``Replan.plans`` is empty when no suffix of the network has a plan. The plans are
        ranked by how many of the actions that already failed (``avoid``, the failed step always among
        them) they do again, then by length: a press with the other arm before the same press again."""
        failed_actions = {tuple(a) for a in avoid}
        if 0 <= failed_step < len(plan.steps):
            failed_actions.add(tuple(plan.steps[failed_step]))
        started = time.perf_counter()
        initial = replace(self.state, facts=tuple(self.planning.problem.state))  # with time: the clock too
        state = observed_initial_state(initial, observed)
        before, after = set(initial.facts), set(state.facts)
        changed = (
            [format_term(f) for f in initial.facts if f not in after],
            [format_term(f) for f in state.facts if f not in before],
        )
        if not 0 <= failed_step < len(plan.steps):
            raise ReplanError(f"step {failed_step + 1} is not a step of the plan (it has {len(plan.steps)})")
        first = plan.owners[failed_step] if plan.owners else plan.offset
        domain = self.planning.domain.domain
        deadline = self._deadline()
        tried: list[str] = []
        for offset in range(first, -1, -1):
            tasks = self.tasks[offset:]
            problem = Problem(
                f"{self.planning.problem.name}-replan", domain.name, state.facts, TaskList(True, tuple(tasks))
            )
            prepare(domain, problem)
            result = find_plans(domain, problem, which="all", deadline=deadline)
            if result.plans:
                choices = sorted(
                    (self._choice(p, offset) for p in result.plans),
                    key=lambda c: (sum(1 for s in c.steps if s in failed_actions), c.actions),
                )  # stable: the planner's order among equally ranked plans, as the first plan was chosen
                return Replan(
                    tuple(choices), self.task_texts(offset), (changed,), time.perf_counter() - started, "", state
                )
            why = result.explanation.to_text() if result.explanation is not None else ""
            if result.limit:
                why = f"the search stopped by its {result.limit} limit. " + why
            tried.append(f"from {format_term(tasks[0].call())}: {why.strip() or 'no plan'}")
            if result.limit:
                break
        text = "no plan from the observed state for the rest of the task; " + "; ".join(tried)
        return Replan((), self.task_texts(first), (changed,), time.perf_counter() - started, text, state)

    def _choice(self, plan: Plan, offset: int) -> PlanChoice:
        steps = tuple((s.name, *s.args) for s in plan.steps)
        roots = plan.tree.roots if plan.tree is not None else ()
        owned = step_roots(roots)
        owners = tuple(offset + r for r in owned) if len(owned) == len(steps) else (offset,) * len(steps)
        return PlanChoice(steps, float(plan.cost), len(plan.actions), offset, owners)

    def _deadline(self) -> float | None:
        return time.perf_counter() + self.time_limit if self.time_limit is not None else None
