"""Why a search found no plan: for each top task, every method and branch that was tried, and the
first precondition literal that failed in the initial state (what SHOP itself never tells you)."""
from __future__ import annotations

from dataclasses import dataclass

from .conditions import Condition, Scope, normalize
from .lisp import UNBOUND
from .network import top_tasks
from .terms import format_term


@dataclass(frozen=True, slots=True)
class BranchReport:
    method: str
    branch: str
    outcome: str             # "head-mismatch" | "precondition-failed" | "applicable"
    failed_literal: str | None = None
    line: int | None = None

    def to_dict(self) -> dict:
        return {"method": self.method, "branch": self.branch, "outcome": self.outcome,
                "failed_literal": self.failed_literal, "line": self.line}


@dataclass(frozen=True, slots=True)
class TaskReport:
    task: str
    branches: tuple

    def to_dict(self) -> dict:
        return {"task": self.task, "branches": [b.to_dict() for b in self.branches]}


@dataclass(frozen=True, slots=True)
class Explanation:
    tasks: tuple

    def to_dict(self) -> dict:
        return {"tasks": [t.to_dict() for t in self.tasks]}

    def to_text(self) -> str:
        lines = []
        for t in self.tasks:
            lines.append(f"task {t.task}:")
            if not t.branches:
                lines.append("  no method or operator applies")
            for b in t.branches:
                where = f" (line {b.line})" if b.line else ""
                if b.outcome == "precondition-failed":
                    lines.append(f"  {b.method} / {b.branch}{where}: fails at {b.failed_literal}")
                elif b.outcome == "head-mismatch":
                    lines.append(f"  {b.method} / {b.branch}{where}: the head does not match the task")
                else:
                    lines.append(f"  {b.method} / {b.branch}{where}: precondition holds; the failure "
                                 f"is further down its decomposition")
        return "\n".join(lines)


def _first_failing(pre, head_pats, args, ctx) -> tuple[str, str | None]:
    """Try ever longer prefixes of the precondition's conjunction; report the first that fails."""
    from .search import _unify_head
    goal = normalize(pre)
    wrap = ("and",)
    if isinstance(goal, tuple) and goal and goal[0] == ":first":
        goal, wrap = normalize(tuple(goal[1:])), (":first",)
    elif isinstance(goal, tuple) and goal and goal[0] == ":sort-by":
        goal = normalize(goal[-1])
    conjuncts = list(goal[1:]) if isinstance(goal, tuple) and goal and goal[0] == "and" else [goal]
    for i in range(1, len(conjuncts) + 1):
        scope = Scope()
        from .conditions import compile_pattern
        from .lisp import strip
        pats = [compile_pattern(strip(a), scope) for a in head_pats]
        try:
            cond = Condition(wrap + tuple(conjuncts[:i]), scope, ctx, "")
        except Exception as exc:  # an unsupported construct: report it rather than hide the rest
            return "precondition-failed", f"{format_term(conjuncts[i - 1])} ({exc})"
        env = [UNBOUND] * len(scope)
        if _unify_head(pats, args, env) is None:
            return "head-mismatch", None
        try:
            ok = cond.first(env) is not None
        except Exception as exc:
            return "precondition-failed", f"{format_term(conjuncts[i - 1])} ({exc})"
        if not ok:
            return "precondition-failed", format_term(conjuncts[i - 1])
    return "applicable", None


def explain_failure(planner, problem) -> Explanation:
    from .search import network_of
    from .state import State
    state = State(problem.state)
    planner.ctx.state = state
    reports = []
    net = network_of(problem.tasks)
    for leaf in top_tasks(net):
        task_text = format_term((leaf.name,) + tuple(leaf.args))
        branches = []
        if leaf.primitive:
            op = planner.domain.operator(leaf.name)
            if op is not None:
                outcome, lit = _first_failing(op.precondition, op.head[1:], leaf.args, planner.ctx)
                branches.append(BranchReport(op.name, "operator", outcome, lit, op.line))
        else:
            for m in planner.domain.methods_for(leaf.name):
                for i, br in enumerate(m.branches):
                    outcome, lit = _first_failing(br.precondition, m.head[1:], leaf.args, planner.ctx)
                    branches.append(BranchReport(m.name, br.name or f"branch-{i + 1}", outcome, lit, m.line))
        reports.append(TaskReport(task_text, tuple(branches)))
    return Explanation(tuple(reports))
