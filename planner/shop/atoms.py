"""Atomic goals ``(pred args...)``: the facts of the state, found through its indexes, and the axioms
that conclude the predicate.

Facts are tried newest first (SHOP3's ``:mixed`` state order, see :mod:`planner.shop.state`).  Of the
indexes -- by argument value, and for short list arguments by element -- the smallest bucket that
every satisfier must be in is scanned; all buckets keep the predicate's order, so the choice never
changes which satisfier comes first.  In FIRST mode facts come before axioms, in ALL mode axioms
before facts (the ALL answers are reversed afterwards: see :mod:`planner.shop.conditions`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .lisp import UNBOUND, strip
from .patterns import Env, Pattern, Scope, build, compile_pattern, match, undo
from .solutions import FIRST, Continuation, Mode, Solver
from .state import _DEEP, PredicateIndex
from .terms import Term

if TYPE_CHECKING:
    from .conditions import Context


def compile_atom(goal: tuple[Term, ...], scope: Scope, mode: Mode, ctx: Context) -> Solver:
    pred = goal[0]
    pats = [compile_pattern(strip(a), scope) for a in goal[1:]]
    n = len(pats)
    from_state = _state_lookup(pred, pats, ctx)
    if not any(len(ax.head) - 1 == n for ax in ctx.domain.axioms_for(pred)):
        return from_state

    def from_axioms(env: Env, k: Continuation) -> bool:
        for proc in ctx.axiom_procs(pred, n):  # noqa: SIM110 - any() over a generator is slower here
            if proc.call(env, pats, mode, k, goal):
                return True
        return False

    if mode == FIRST:

        def solve(env: Env, k: Continuation) -> bool:
            return from_state(env, k) or from_axioms(env, k)
    else:

        def solve(env: Env, k: Continuation) -> bool:
            return from_axioms(env, k) or from_state(env, k)

    return solve


def _state_lookup(pred: str, pats: list[Pattern], ctx: Context) -> Solver:
    """The facts of the state that unify with ``(pred pats...)``, newest first."""
    n = len(pats)
    key = (pred, n)
    consts = [(i, p[1]) for i, p in enumerate(pats) if p[0] == "c"]
    variables = [(i, p[1]) for i, p in enumerate(pats) if p[0] == "v"]
    structured = [(i, p) for i, p in enumerate(pats) if p[0] in ("l", "d")]
    budget = ctx.budget

    def solve(env: Env, k: Continuation) -> bool:
        pi = ctx.state.index.get(key)
        if pi is None:
            return False
        bound: list[tuple[int, Any]] = list(consts)  # argument position -> the value it must have
        free: list[tuple[int, int]] = []  # argument position -> the slot its value goes to
        for i, slot in variables:
            v = env[slot]
            if v is UNBOUND:
                free.append((i, slot))
            else:
                bound.append((i, v))
        partial: list[tuple[int, Pattern]] = []  # list arguments with unbound variables
        for i, p in structured:
            v = build(p, env)
            if v is UNBOUND:
                partial.append((i, p))
            else:
                bound.append((i, v))
        if not free and not partial:
            vals: list[Any] = [None] * n
            for i, v in bound:
                vals[i] = v
            return k() if (pred, *vals) in pi.all else False
        cands = _narrowest(pi, bound, partial, env)
        if not cands:
            return False
        budget.work += len(cands)
        if budget.work >= budget.next_check:
            budget.check()
        for atom in reversed(cands):
            ok = True
            for i, v in bound:
                if atom[i + 1] != v:
                    ok = False
                    break
            if not ok:
                continue
            trail: list[int] = []
            for i, slot in free:
                cur = env[slot]
                if cur is UNBOUND:
                    env[slot] = atom[i + 1]
                    trail.append(slot)
                elif cur != atom[i + 1]:  # the same variable twice, as in (same ?x ?x)
                    ok = False
                    break
            if ok and partial:
                for i, p in partial:
                    if not match(p, atom[i + 1], env, trail):
                        ok = False
                        break
            if ok and k():
                undo(env, trail)
                return True
            undo(env, trail)
        return False

    return solve


def _narrowest(
    pi: PredicateIndex, bound: list[tuple[int, Any]], partial: list[tuple[int, Pattern]], env: Env
) -> dict[tuple[Any, ...], None] | None:
    """The smallest index bucket every satisfier is in (None: there is no satisfier)."""
    cands = pi.all
    args = pi.args
    for i, v in bound:
        b = args[i].get(v)
        if b is None:
            return None
        if len(b) < len(cands):
            cands = b
    for i, p in partial:
        if p[0] != "l":
            continue
        # a partly bound list argument, e.g. (goal (on ?x ?y)) with ?x known: use the element index
        # for every element that has a value
        deep = pi.deep
        for j, q in enumerate(p[1]):
            sub = build(q, env)
            if sub is UNBOUND:
                continue
            d = deep.get((i, j))
            b = d.get(sub) if d is not None else None
            if not b:
                # no list of this shape with this element; lists longer than the index limit are not
                # in the element index, so fall back to a scan
                if len(p[1]) <= _DEEP:
                    return None
                continue
            if len(b) < len(cands):
                cands = b
    return cands
