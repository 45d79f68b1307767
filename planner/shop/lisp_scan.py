"""Every call of a Lisp function outside the planner's safe set, found in a domain before any search:
one error lists them all with their lines, instead of stopping at the first one a search reaches.

Lisp is evaluated in ``(eval expr)``, ``(call f args...)``, ``(assign ?v expr)``, ``(assign* ?v expr)``,
``enforce`` arguments, ``:sort-by`` keys and comparison functions, and operator costs."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from .errors import UnsupportedFunctionError
from .lisp import FUNCTIONS
from .model import Domain
from .terms import LispString, Var

_SPECIAL = frozenset({"quote", "function", "if", "and", "or", "when", "unless", "call", "funcall"})
_LISP_GOALS = frozenset({"eval", "call", "assign", "assign*"})

Found = tuple[int | None, str, str]  # (line, function name, where)


def _line(form: Any, default: int | None) -> int | None:
    line = getattr(form, "line", None)
    return line if isinstance(line, int) else default


def _expr(e: Any, line: int | None, where: str) -> Iterator[Found]:
    """Unsupported functions called by the Lisp expression ``e``."""
    stack = [(e, line)]
    while stack:
        form, ln = stack.pop()
        if not isinstance(form, tuple) or not form:
            continue
        ln = _line(form, ln)
        head, args = form[0], form[1:]
        if head == "quote":
            continue
        if head == "function":
            if args and isinstance(args[0], str) and args[0] not in FUNCTIONS:
                yield (ln, args[0], where)
            continue
        if head in ("call", "funcall") and args:
            fn = args[0]
            if isinstance(fn, tuple) and len(fn) == 2 and fn[0] in ("function", "quote"):
                fn = fn[1]
            if isinstance(fn, str) and not isinstance(fn, LispString) and fn not in FUNCTIONS:
                yield (ln, fn, where)
            stack.extend((a, ln) for a in reversed(args[1:]))
            continue
        if (
            isinstance(head, str)
            and not isinstance(head, (Var, LispString))
            and head not in _SPECIAL
            and head not in FUNCTIONS
        ):
            yield (ln, head, where)
        stack.extend((a, ln) for a in reversed(args))


def _goal(g: Any, line: int | None, where: str) -> Iterator[Found]:
    """Unsupported functions in the Lisp parts of a precondition."""
    stack = [(g, line)]
    while stack:
        form, ln = stack.pop()
        if not isinstance(form, tuple) or not form:
            continue
        ln = _line(form, ln)
        head = form[0]
        if head in _LISP_GOALS:
            if head == "call":
                yield from _expr(form, ln, where)
            elif head == "eval":
                yield from _expr(form[1] if len(form) == 2 else form[1:], ln, where)
            elif len(form) == 3:
                yield from _expr(form[2], ln, where)
            continue
        if head == ":sort-by" and len(form) in (3, 4):
            yield from _expr(form[1], ln, where)
            if len(form) == 4:
                yield from _expr(form[2], ln, where)
            stack.append((form[-1], ln))
            continue
        if head == "enforce":
            for a in form[3:] if len(form) > 2 and isinstance(form[2], LispString) else form[2:]:
                yield from _expr(a, ln, where)
            stack.append((form[1] if len(form) > 1 else (), ln))
            continue
        stack.extend((x, ln) for x in reversed(form))


def unsupported_calls(domain: Domain) -> list[Found]:
    found: list[Found] = []
    for op in domain.operators:
        where = f"operator {op.name}"
        found.extend(_goal(op.precondition, op.line, where))
        for effects in (op.delete, op.add):
            if isinstance(effects, tuple):
                found.extend(
                    _goal(tuple(e[2] for e in effects if isinstance(e, tuple) and e[:1] == ("forall",)), op.line, where)
                )
        if isinstance(op.cost, tuple):
            found.extend(_expr(op.cost, op.line, where))
    for m in domain.methods:
        for br in m.branches:
            found.extend(_goal(br.precondition, m.line, f"method {m.name}"))
    for ax in domain.axioms:
        for br in ax.branches:
            found.extend(_goal(br.precondition, ax.line, f"axiom {ax.name}"))
    return list(dict.fromkeys(found))


def check_lisp(domain: Domain) -> None:
    """Raise one :class:`UnsupportedFunctionError` naming every unsupported call with its line."""
    found = unsupported_calls(domain)
    if found:
        raise _error(domain, found, found[0][0])


def combined_error(domain: Domain, reached: UnsupportedFunctionError) -> UnsupportedFunctionError:
    """The error a search raised on reaching an unsupported function, listing the domain's others too."""
    found = unsupported_calls(domain)
    if len(found) <= 1:
        return reached
    err = _error(domain, found, reached.line)
    err.source = reached.source or err.source
    return err


def _error(domain: Domain, found: list[Found], line: int | None) -> UnsupportedFunctionError:
    places = "; ".join(
        (f"line {ln}: " if ln is not None else "")
        + f"Lisp function {name!r} is not in the planner's safe set (in {where})"
        for ln, name, where in found
    )
    return UnsupportedFunctionError(
        f"the domain calls {len(found)} Lisp function(s) the planner does not run -- {places}. The planner "
        "evaluates only its safe set: " + ", ".join(sorted(FUNCTIONS)) + " (plus quote, function, if, and, or, when, "
        "unless, call); user Lisp code (defun, other functions) must be rewritten with these or as axioms",
        source=domain.source,
        line=line,
    )
