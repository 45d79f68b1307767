"""Why a search found no plan -- what SHOP itself never tells a domain author.

Two views: for each top task of the problem, every method branch (or the operator) and the first
precondition literal that fails in the initial state; and the deepest dead end the search reached,
replayed from its steps, with the same report for the tasks it could not continue with there.
Literals are shown with the task's values substituted."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

from .clauses import network_of, unify_head
from .conditions import Condition, Scope, TimeUp, conjuncts
from .errors import ShopError
from .lisp import UNBOUND, strip
from .model import Problem
from .network import Leaf, resolve, top_tasks
from .patterns import Env, compile_pattern
from .state import State
from .terms import Term, Var, format_term

if TYPE_CHECKING:
    from .search import Planner, SearchNode

Outcome = Literal["head-mismatch", "precondition-failed", "applicable", "not-evaluated"]
_OUT_OF_TIME = "no time was left to prove it: the time limit ran out"


@dataclass(frozen=True, slots=True)
class BranchReport:
    method: str
    branch: str
    outcome: Outcome
    failed_literal: str | None = None
    line: int | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "branch": self.branch,
            "outcome": self.outcome,
            "failed_literal": self.failed_literal,
            "line": self.line,
        }


@dataclass(frozen=True, slots=True)
class TaskReport:
    task: str
    branches: tuple[BranchReport, ...]

    def to_dict(self) -> dict[str, Any]:
        return {"task": self.task, "branches": [b.to_dict() for b in self.branches]}


@dataclass(frozen=True, slots=True)
class DeadEnd:
    """The deepest point the search reached: after ``steps_done`` steps, none of ``pending`` (the
    tasks SHOP would try next) could be done; each is reported as for the top tasks."""

    steps_done: int
    last_steps: tuple[str, ...]
    pending: tuple[TaskReport, ...]

    def to_dict(self) -> dict[str, Any]:
        return {
            "steps_done": self.steps_done,
            "last_steps": list(self.last_steps),
            "pending": [t.to_dict() for t in self.pending],
        }


@dataclass(frozen=True, slots=True)
class Explanation:
    tasks: tuple[TaskReport, ...]
    deepest: DeadEnd | None = None

    def to_dict(self) -> dict[str, Any]:
        return {
            "tasks": [t.to_dict() for t in self.tasks],
            "deepest": self.deepest.to_dict() if self.deepest is not None else None,
        }

    def to_text(self) -> str:
        lines = _report_lines(self.tasks)
        if self.deepest is not None:
            d = self.deepest
            lines.append(
                f"deepest point reached: after {d.steps_done} step(s)"
                + (f" (last: {', '.join(d.last_steps)})" if d.last_steps else "")
                + ", nothing could be done for:"
            )
            lines += ["  " + line for line in _report_lines(d.pending)]
        return "\n".join(lines)


def _report_lines(tasks: tuple[TaskReport, ...]) -> list[str]:
    lines = []
    for t in tasks:
        lines.append(f"task {t.task}:")
        if not t.branches:
            lines.append("  no method or operator applies")
        for b in t.branches:
            where = f" (line {b.line})" if b.line else ""
            if b.outcome == "precondition-failed":
                lines.append(f"  {b.method} / {b.branch}{where}: fails at {b.failed_literal}")
            elif b.outcome == "head-mismatch":
                lines.append(f"  {b.method} / {b.branch}{where}: the head does not match the task")
            elif b.outcome == "not-evaluated":
                lines.append(f"  {b.method} / {b.branch}{where}: not evaluated: {b.failed_literal}")
            elif b.branch == "operator":
                lines.append(f"  {b.method}{where}: applicable here; the plan fails after it")
            else:
                lines.append(
                    f"  {b.method} / {b.branch}{where}: precondition holds; the failure "
                    f"is further down its decomposition"
                )
    return lines


def _with_values(term: Term, scope: Scope, env: Env) -> Term:
    """``term`` with the variables the task's arguments bound replaced by their values."""
    if isinstance(term, Var):
        slot = scope.slots.get(term)
        value = env[slot] if slot is not None and slot < len(env) else UNBOUND
        return term if value is UNBOUND else value
    if isinstance(term, tuple):
        return tuple(_with_values(t, scope, env) for t in term)
    return term


def _first_failing(
    planner: Planner, pre: Term, head_args: tuple[Term, ...], args: tuple[Term, ...]
) -> tuple[Outcome, str | None]:
    """Try ever longer prefixes of the precondition's conjunction (in the planner's current state);
    report the first conjunct whose addition leaves no satisfier, shown with the task's values."""
    wrap, goals = conjuncts(pre)
    budget = planner.ctx.budget
    for i in range(1, len(goals) + 1):
        scope = Scope()
        pats = [compile_pattern(strip(a), scope) for a in head_args]
        literal = goals[i - 1]
        try:
            cond = Condition(wrap + tuple(goals[:i]), scope, planner.ctx, "")
        except ShopError as exc:  # an unsupported construct: report it rather than hide the rest
            return "precondition-failed", f"{format_term(strip(literal))} ({exc})"
        env = [UNBOUND] * len(scope)
        if unify_head(pats, args, env) is None:
            return "head-mismatch", None
        shown = format_term(_with_values(strip(literal), scope, env))
        if budget.expired():
            return "not-evaluated", f"{shown} ({_OUT_OF_TIME})"
        try:
            ok = cond.first(env) is not None
        except ShopError as exc:
            return "precondition-failed", f"{shown} ({exc})"
        except TimeUp:
            return "not-evaluated", f"{shown} ({_OUT_OF_TIME})"
        if not ok:
            return "precondition-failed", shown
    return "applicable", None


def _task_report(planner: Planner, leaf: Leaf, args: tuple[Term, ...]) -> TaskReport:
    task_text = format_term((leaf.name,) + tuple(args))
    branches = []
    if leaf.primitive:
        op = planner.domain.operator(leaf.name)
        if op is not None:
            outcome, lit = _first_failing(planner, op.precondition, op.head[1:], args)
            branches.append(BranchReport(op.name, "operator", outcome, lit, op.line))
    else:
        for m in planner.domain.methods_for(leaf.name):
            for i, br in enumerate(m.branches):
                outcome, lit = _first_failing(planner, br.precondition, m.head[1:], args)
                branches.append(BranchReport(m.name, br.name or f"branch-{i + 1}", outcome, lit, m.line))
    return TaskReport(task_text, tuple(branches))


def _dead_end_report(planner: Planner, problem: Problem, node: SearchNode) -> DeadEnd | None:
    """Replay the steps that led to the deepest dead end and explain its pending tasks there."""
    steps = planner.steps_of(node)
    state = State(problem.state)
    planner.ctx.state = state
    budget = planner.ctx.budget
    try:
        for step in steps:
            if budget.expired():
                return None
            cop = planner.operator(step.name)
            if cop is None or planner.apply(cop, step.args, {}, state) is None:
                return None  # cannot happen for steps the search applied; be safe rather than wrong
    except TimeUp:
        return None
    immediate = [leaf for leaf in node.top if leaf.immediate]
    pending = immediate[:1] or list(node.top[:5])
    reports = tuple(
        _task_report(planner, leaf, leaf.args if leaf.ground else resolve(leaf.args, node.bindings)) for leaf in pending
    )
    return DeadEnd(len(steps), tuple(s.to_text() for s in steps[-3:]), reports)


def explain_failure(planner: Planner, problem: Problem, dead_end: SearchNode | None = None) -> Explanation:
    """Why ``problem`` has no plan: a report per top task in the initial state, and one for the
    deepest dead end the search reached.  Bounded by the planner's budget (the search's deadline):
    what there is no time left to prove is reported as not evaluated."""
    planner.ctx.state = State(problem.state)
    net = network_of(problem.tasks)
    reports = tuple(_task_report(planner, leaf, leaf.args) for leaf in top_tasks(net))
    deepest = None
    if dead_end is not None and dead_end.plan is not None:
        deepest = _dead_end_report(planner, problem, dead_end)
    return Explanation(reports, deepest)
