"""Patterns over variable slots, and the one-way unification of a pattern with a ground value.

A clause (operator, method, axiom) numbers its variables once (:class:`Scope`); a term of the clause is
compiled into a pattern that refers to those numbers, and at run time the variables' values live in an
``env`` list indexed by them.  A pattern is a tagged tuple:

* ``("c", value)`` a constant (a ground term: symbol, number, ground list);
* ``("v", slot)`` a variable;
* ``("l", (patterns...))`` a list with at least one variable in it;
* ``("d", (patterns...), tail)`` a dotted list such as ``(?first . ?rest)``.

:func:`match` binds slots and records them on a trail, :func:`undo` unbinds them: backtracking never
copies an environment.
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Sequence
from typing import Any, TypeAlias

from .lisp import UNBOUND
from .terms import DottedList, Term, Var, make_list

Pattern: TypeAlias = tuple[Any, ...]
Env: TypeAlias = list[Any]  # slot -> value, UNBOUND where the variable has no value yet
Trail: TypeAlias = list[int]  # slots bound since a choice point, to be unbound on backtracking


class Scope:
    """Variable -> slot numbering for one clause (operator, method, axiom, or a goal bound at run time)."""

    def __init__(self) -> None:
        self.slots: dict[Var, int] = {}

    def slot(self, var: Var) -> int:
        s = self.slots.get(var)
        if s is None:
            s = self.slots[var] = len(self.slots)
        return s

    def __len__(self) -> int:
        return len(self.slots)

    def names(self) -> list[str]:
        return [v.name for v in self.slots]


def compile_pattern(term: Term, scope: Scope) -> Pattern:
    if isinstance(term, Var):
        return ("v", scope.slot(term))
    if isinstance(term, tuple):
        parts = tuple(compile_pattern(t, scope) for t in term)
        if all(p[0] == "c" for p in parts):
            return ("c", tuple(p[1] for p in parts))
        return ("l", parts)
    if isinstance(term, DottedList):
        return ("d", tuple(compile_pattern(t, scope) for t in term.items), compile_pattern(term.tail, scope))
    return ("c", term)


def tuple_builder(parts: tuple[Pattern, ...] | list[Pattern]) -> Callable[[Env], tuple[Any, ...]] | None:
    """``fn(env) -> tuple`` for a list of ("c" | "v") patterns, built with C-level item access; the
    tuple may contain UNBOUND (callers check with ``UNBOUND in t``).  None for other patterns."""
    if not all(q[0] in ("c", "v") for q in parts):
        return None
    if not parts:
        return lambda _env: ()
    if all(q[0] == "v" for q in parts):
        slots = [q[1] for q in parts]
        if len(slots) == 1:
            s0 = slots[0]
            return lambda env: (env[s0],)
        getter: Callable[[Env], tuple[Any, ...]] = operator.itemgetter(*slots)
        return getter
    if parts[0][0] == "c" and all(q[0] == "v" for q in parts[1:]):
        head = (parts[0][1],)
        slots = [q[1] for q in parts[1:]]
        if not slots:
            return lambda _env: head
        if len(slots) == 1:
            s0 = slots[0]
            return lambda env: head + (env[s0],)
        rest: Callable[[Env], tuple[Any, ...]] = operator.itemgetter(*slots)
        return lambda env: head + rest(env)
    spec = [(q[0] == "v", q[1]) for q in parts]
    return lambda env: tuple(env[x] if is_var else x for is_var, x in spec)


def build(p: Pattern, env: Sequence[Any]) -> Any:
    """The value of pattern ``p`` under ``env``, or UNBOUND if some variable in it has no value."""
    kind = p[0]
    if kind == "c":
        return p[1]
    if kind == "v":
        return env[p[1]]
    items = []
    for q in p[1]:
        v = build(q, env)
        if v is UNBOUND:
            return UNBOUND
        items.append(v)
    if kind == "l":
        return tuple(items)
    tail = build(p[2], env)
    if tail is UNBOUND:
        return UNBOUND
    return make_list(tuple(items), tail)


def match(p: Pattern, value: object, env: Env, trail: Trail) -> bool:
    """Unify pattern ``p`` with the ground ``value``, binding slots (recorded in ``trail``)."""
    kind = p[0]
    if kind == "v":
        cur: object = env[p[1]]
        if cur is UNBOUND:
            env[p[1]] = value
            trail.append(p[1])
            return True
        return cur == value
    if kind == "c":
        const: object = p[1]
        return const == value
    if kind == "l":
        if not isinstance(value, tuple) or len(value) != len(p[1]):
            return False
        for q, v in zip(p[1], value):  # noqa: SIM110 - all() over a generator is slower in this hot loop
            if not match(q, v, env, trail):
                return False
        return True
    items = p[1]
    if isinstance(value, tuple):
        if len(value) < len(items):
            return False
        for q, v in zip(items, value):
            if not match(q, v, env, trail):
                return False
        return match(p[2], value[len(items) :], env, trail)
    if isinstance(value, DottedList):
        if len(value.items) < len(items):
            return False
        for q, v in zip(items, value.items):
            if not match(q, v, env, trail):
                return False
        rest = value.items[len(items) :]
        return match(p[2], DottedList(rest, value.tail) if rest else value.tail, env, trail)
    return False


def undo(env: Env, trail: Trail) -> None:
    for s in trail:
        env[s] = UNBOUND


def strip_pattern(p: Pattern) -> Term:
    """A pattern as a term again, its variables shown by slot (for messages)."""
    if p[0] == "c":
        return p[1]
    if p[0] == "v":
        return Var(f"?slot{p[1]}")
    if p[0] == "d":
        return DottedList(tuple(strip_pattern(q) for q in p[1]), strip_pattern(p[2]))
    return tuple(strip_pattern(q) for q in p[1])


def unbound_names(p: Pattern, env: Env, scope: Scope) -> list[str]:
    """The names of the variables of ``p`` that have no value in ``env`` (for messages)."""
    names = scope.names()
    out: list[str] = []
    stack = [p]
    while stack:
        q = stack.pop()
        if q[0] == "v":
            if env[q[1]] is UNBOUND:
                out.append(names[q[1]])
        elif q[0] == "l":
            stack.extend(reversed(q[1]))
        elif q[0] == "d":
            stack.append(q[2])
            stack.extend(reversed(q[1]))
    return out
