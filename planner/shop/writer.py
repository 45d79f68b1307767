"""Print a domain or a problem back as SHOP2 text that this reader and SHOP3 both accept.

Operators are always written in SHOP2's five-part form (head, precondition, delete, add, cost), task
lists with explicit ``:ordered``/``:unordered``, so that reading the text again gives an equal model.
"""

from __future__ import annotations

from .model import Axiom, Domain, Method, Operator, Problem, TaskAtom, TaskList
from .terms import Term, Var, format_term


def _list(items: Term) -> str:
    if isinstance(items, Var):
        return items.name
    if not items:
        return "()"
    return "(" + " ".join(format_term(i) for i in items) + ")"


def _formula(f: Term) -> str:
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


def write_operator(op: Operator) -> str:
    return (
        f"(:operator {format_term(op.head)}\n    {_formula(op.precondition)}\n"
        f"    {_list(op.delete)}\n    {_list(op.add)}\n    {format_term(op.cost)})"
    )


def write_method(m: Method) -> str:
    parts = [f"(:method {format_term(m.head)}"]
    for br in m.branches:
        if br.name is not None:
            parts.append(f"  {format_term(br.name)}")
        parts.append(f"  {_formula(br.precondition)}")
        parts.append(f"  {_tasks(br.tasks if br.tasks is not None else TaskList(True, ()))}")
    return "\n  ".join(parts) + ")"


def write_axiom(ax: Axiom) -> str:
    parts = [f"(:- {format_term(ax.head)}"]
    for br in ax.branches:
        if br.name is not None:
            parts.append(format_term(br.name))
        parts.append(_formula(br.precondition))
    return " ".join(parts) + ")"


def _comment(text: str) -> str:
    return "".join(f";;; {line}\n" for line in text.splitlines())


def write_domain(domain: Domain, comment: str = "") -> str:
    """``(defdomain ...)`` text, after ``comment`` written as ``;;;`` lines."""
    items = [write_operator(o) for o in domain.operators]
    items += [write_method(m) for m in domain.methods]
    items += [write_axiom(a) for a in domain.axioms]
    body = "\n\n  ".join(items)
    return f"{_comment(comment)}(defdomain {format_term(domain.name)}\n (\n  {body}\n ))\n"


def write_problem(problem: Problem, comment: str = "") -> str:
    """``(defproblem ...)`` text, after ``comment`` written as ``;;;`` lines."""
    state = "\n   ".join(format_term(a) for a in problem.state)
    dom = f" {format_term(problem.domain_name)}" if problem.domain_name else ""
    return f"{_comment(comment)}(defproblem {format_term(problem.name)}{dom}\n  ({state})\n  {_tasks(problem.tasks)})\n"
