"""Why a search found no plan -- what SHOP itself never tells a domain author.

Two views: for each top task of the problem, every method branch (or the operator) and the first
precondition literal that fails in the initial state; and the deepest dead end the search reached,
replayed from its steps, with the same report for the tasks it could not continue with there.
Literals are shown with the task's values substituted."""

from __future__ import annotations

from dataclasses import dataclass

from .clauses import unify_head
from .conditions import Condition, Scope, TimeUp, compile_pattern, normalize
from .errors import ShopError
from .lisp import UNBOUND, strip
from .network import top_tasks
from .terms import Var, format_term


@dataclass(frozen=True, slots=True)
class BranchReport:
    method: str
    branch: str
    outcome: str  # "head-mismatch" | "precondition-failed" | "applicable" | "not-evaluated"
    failed_literal: str | None = None
    line: int | None = None

    def to_dict(self) -> dict:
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
    branches: tuple

    def to_dict(self) -> dict:
        return {"task": self.task, "branches": [b.to_dict() for b in self.branches]}


@dataclass(frozen=True, slots=True)
class DeadEnd:
    """The deepest point the search reached: after ``steps_done`` steps, none of ``pending`` (the
    tasks SHOP would try next) could be done; each is reported as for the top tasks."""

    steps_done: int
    last_steps: tuple
    pending: tuple

    def to_dict(self) -> dict:
        return {
            "steps_done": self.steps_done,
            "last_steps": list(self.last_steps),
            "pending": [t.to_dict() for t in self.pending],
        }


@dataclass(frozen=True, slots=True)
class Explanation:
    tasks: tuple
    deepest: DeadEnd | None = None

    def to_dict(self) -> dict:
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


def _report_lines(tasks) -> list:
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


def _with_values(term, scope, env):
    """``term`` with the variables the task's arguments bound replaced by their values."""
    if isinstance(term, Var):
        slot = scope.slots.get(term)
        value = env[slot] if slot is not None and slot < len(env) else UNBOUND
        return term if value is UNBOUND else value
    if isinstance(term, tuple):
        return tuple(_with_values(t, scope, env) for t in term)
    return term


def _first_failing(pre, head_pats, args, ctx) -> tuple[str, str | None]:
    """Try ever longer prefixes of the precondition's conjunction (in the state of ``ctx``);
    report the first conjunct whose addition leaves no satisfier, shown with the task's values."""
    goal = normalize(pre)
    wrap = ("and",)
    if isinstance(goal, tuple) and goal and goal[0] == ":first":
        goal, wrap = normalize(tuple(goal[1:])), (":first",)
    elif isinstance(goal, tuple) and goal and goal[0] == ":sort-by":
        goal = normalize(goal[-1])
    conjuncts = list(goal[1:]) if isinstance(goal, tuple) and goal and goal[0] == "and" else [goal]
    for i in range(1, len(conjuncts) + 1):
        scope = Scope()
        pats = [compile_pattern(strip(a), scope) for a in head_pats]
        literal = conjuncts[i - 1]
        try:
            cond = Condition(wrap + tuple(conjuncts[:i]), scope, ctx, "")
        except ShopError as exc:  # an unsupported construct: report it rather than hide the rest
            return "precondition-failed", f"{format_term(strip(literal))} ({exc})"
        env = [UNBOUND] * len(scope)
        if unify_head(pats, args, env) is None:
            return "head-mismatch", None
        shown = format_term(_with_values(strip(literal), scope, env))
        try:
            ok = cond.first(env) is not None
        except ShopError as exc:
            return "precondition-failed", f"{shown} ({exc})"
        except TimeUp:
            return "not-evaluated", f"{shown} (proving it took longer than the explanation's time budget)"
        if not ok:
            return "precondition-failed", shown
    return "applicable", None


def _task_report(planner, leaf, args) -> TaskReport:
    task_text = format_term((leaf.name,) + tuple(args))
    branches = []
    if leaf.primitive:
        op = planner.domain.operator(leaf.name)
        if op is not None:
            outcome, lit = _first_failing(op.precondition, op.head[1:], args, planner.ctx)
            branches.append(BranchReport(op.name, "operator", outcome, lit, op.line))
    else:
        for m in planner.domain.methods_for(leaf.name):
            for i, br in enumerate(m.branches):
                outcome, lit = _first_failing(br.precondition, m.head[1:], args, planner.ctx)
                branches.append(BranchReport(m.name, br.name or f"branch-{i + 1}", outcome, lit, m.line))
    return TaskReport(task_text, tuple(branches))


def _dead_end_report(planner, problem, node) -> DeadEnd | None:
    """Replay the steps that led to the deepest dead end and explain its pending tasks there."""
    from .network import resolve
    from .state import State

    steps = planner.steps_of(node)
    state = State(problem.state)
    planner.ctx.state = state
    try:
        for step in steps:
            cop = planner.operator(step.name)
            if cop is None or planner.apply(cop, step.args, {}, state) is None:
                return None  # cannot happen for steps the search applied; be safe rather than wrong
    except TimeUp:
        return None
    top = node[1]
    immediate = [leaf for leaf in top if leaf.immediate]
    pending = immediate[:1] or list(top[:5])
    reports = tuple(
        _task_report(planner, leaf, leaf.args if leaf.ground else resolve(leaf.args, node[6])) for leaf in pending
    )
    return DeadEnd(len(steps), tuple(s.to_text() for s in steps[-3:]), reports)


def explain_failure(planner, problem, dead_end=None) -> Explanation:
    from .clauses import network_of
    from .state import State

    planner.ctx.state = State(problem.state)
    net = network_of(problem.tasks)
    reports = tuple(_task_report(planner, leaf, leaf.args) for leaf in top_tasks(net))
    deepest = None
    if dead_end is not None and dead_end[2] is not None:
        deepest = _dead_end_report(planner, problem, dead_end)
    return Explanation(reports, deepest)
