"""Print a domain or a problem back as SHOP2 text that this reader and SHOP3 both accept.

Operators are always written in SHOP2's five-part form (head, precondition, delete, add, cost), task
lists with explicit ``:ordered``/``:unordered``, so that reading the text again gives an equal model.
"""

from __future__ import annotations

from .model import Domain, Problem, TaskAtom, TaskList
from .terms import Var, format_term


def _list(items) -> str:
    if isinstance(items, Var):
        return items.name
    if not items:
        return "()"
    return "(" + " ".join(format_term(i) for i in items) + ")"


def _formula(f) -> str:
    if isinstance(f, tuple) and not f:
        return "()"
    return format_term(f)


def _task(t: TaskAtom) -> str:
    body = " ".join(format_term(x) for x in (t.name,) + tuple(t.args))
    return f"(:task :immediate {body})" if t.immediate else f"({body})"


def _tasks(tl: TaskList) -> str:
    if not tl.items:
        return "()"
    inner = " ".join(_tasks(i) if isinstance(i, TaskList) else _task(i) for i in tl.items)
    return f"({':ordered' if tl.ordered else ':unordered'} {inner})"


def write_operator(op) -> str:
    return (
        f"(:operator {format_term(op.head)}\n    {_formula(op.precondition)}\n"
        f"    {_list(op.delete)}\n    {_list(op.add)}\n    {format_term(op.cost)})"
    )


def write_method(m) -> str:
    parts = [f"(:method {format_term(m.head)}"]
    for br in m.branches:
        if br.name is not None:
            parts.append(f"  {br.name}")
        parts.append(f"  {_formula(br.precondition)}")
        parts.append(f"  {_tasks(br.tasks)}")
    return "\n  ".join(parts) + ")"


def write_axiom(ax) -> str:
    parts = [f"(:- {format_term(ax.head)}"]
    for br in ax.branches:
        if br.name is not None:
            parts.append(br.name)
        parts.append(_formula(br.precondition))
    return " ".join(parts) + ")"


def write_domain(domain: Domain) -> str:
    items = [write_operator(o) for o in domain.operators]
    items += [write_method(m) for m in domain.methods]
    items += [write_axiom(a) for a in domain.axioms]
    body = "\n\n  ".join(items)
    return f"(defdomain {format_term(domain.name)}\n (\n  {body}\n ))\n"


def write_problem(problem: Problem) -> str:
    state = "\n   ".join(format_term(a) for a in problem.state)
    dom = f" {format_term(problem.domain_name)}" if problem.domain_name else ""
    return f"(defproblem {format_term(problem.name)}{dom}\n  ({state})\n  {_tasks(problem.tasks)})\n"
