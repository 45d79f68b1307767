"""The logical connectives and quantifiers of SHOP's preconditions, and the goals that gather or order
solutions: ``and``, ``or``, ``not``, ``imply``, ``enforce``, ``forall``, ``exists``, ``:first``,
``:sort-by``, ``setof``/``bagof`` and ``:external``.

Each ``compile_*`` function takes the goal, the clause's :class:`~planner.shop.patterns.Scope`, the
mode and the :class:`~planner.shop.conditions.Context` (which compiles the subgoals), and returns a
:data:`~planner.shop.solutions.Solver`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeAlias

from .errors import ShopError, UnboundVariableError
from .lisp import UNBOUND, LispCompiler, LispFunction, format_message, strip, truthy
from .patterns import Env, Scope, build, compile_pattern
from .solutions import (
    ALL,
    FIRST,
    Budget,
    Continuation,
    Mode,
    Snapshot,
    Solver,
    collect_all,
    restore_each,
    true_k,
)
from .terms import LispString, Term, Var, format_term

if TYPE_CHECKING:
    from .conditions import Context

Goal: TypeAlias = tuple[Term, ...]
Compile: TypeAlias = Callable[[Goal, Scope, Mode, "Context", str], Solver]


class GoalList(tuple[Any, ...]):
    """``("and", goals...)`` for a list of goals written without a connective, ``((p ?x) (q ?y))``, which
    SHOP3 proves goal by goal; a plain ``("and", ...)`` tuple is an ``and`` as written (see
    :func:`compile_and`)."""

    __slots__ = ()


def goal_list(goals: Any) -> GoalList:
    return GoalList(("and", *goals))


def compile_and(goal: Goal, scope: Scope, mode: Mode, ctx: Context, where: str) -> Solver:
    """A list of goals is proved goal by goal, depth first.  An ``(and ...)`` as written is, in SHOP3,
    a query of its own (``standard-satisfiers-for-and``): every answer of its conjuncts is gathered in
    SHOP's all-answers order and the goals after it are tried with each in turn, in either mode -- so
    ``(and (p ?x))`` gives its answers in the reverse of ``((p ?x))``'s order."""
    if not isinstance(goal, GoalList):
        if len(goal) == 1:
            return lambda _env, k: k()
        body = ctx.compile_goal(goal_list(goal[1:]), scope, ALL, where)
        budget = ctx.budget

        def explicit(env: Env, k: Continuation) -> bool:
            snaps = collect_all(body, env, budget)
            return bool(snaps) and restore_each(snaps, env, k)

        return explicit
    parts = [ctx.compile_goal(g, scope, mode, where) for g in goal[1:]]
    if not parts:
        return lambda _env, k: k()
    if len(parts) == 1:
        return parts[0]
    if len(parts) == 2:
        a, b = parts

        def and2(env: Env, k: Continuation) -> bool:
            return a(env, lambda: b(env, k))

        return and2

    def chain(i: int) -> Solver:
        if i == len(parts) - 1:
            return parts[i]
        first, rest = parts[i], chain(i + 1)
        return lambda env, k: first(env, lambda: rest(env, k))

    return chain(0)


def compile_or(goal: Goal, scope: Scope, _mode: Mode, ctx: Context, where: str) -> Solver:
    """SHOP3's ``or``: each disjunct's answers are gathered (in SHOP's order) and tried in turn, in
    either mode -- so even a just-one query takes the disjunct's first answer in SHOP's all-answers
    order, as SHOP3 does."""
    parts = [ctx.compile_goal(g, scope, ALL, where) for g in goal[1:]]
    budget = ctx.budget

    def solve(env: Env, k: Continuation) -> bool:
        for p in parts:
            snaps = collect_all(p, env, budget)
            if snaps and restore_each(snaps, env, k):
                return True
        return False

    return solve


def compile_not(goal: Goal, scope: Scope, _mode: Mode, ctx: Context, where: str) -> Solver:
    if len(goal) != 2:
        raise ShopError(f"(not ...) takes exactly one formula, got {format_term(goal)}{where}")
    inner = ctx.compile_goal(goal[1], scope, FIRST, where)

    def solve(env: Env, k: Continuation) -> bool:
        if inner(env, true_k):
            return False
        return k()

    return solve


def compile_imply(goal: Goal, scope: Scope, mode: Mode, ctx: Context, where: str) -> Solver:
    """SHOP3's ``(imply A B)`` is ``(or (not A) B)``."""
    if len(goal) != 3:
        raise ShopError(f"(imply A B) takes two formulas, got {format_term(goal)}{where}")
    return compile_or(("or", ("not", goal[1]), goal[2]), scope, mode, ctx, where)


def compile_enforce(goal: Goal, scope: Scope, mode: Mode, ctx: Context, where: str) -> Solver:
    """SHOP3's ``(enforce clause message args...)``: the clause must hold, else planning stops with
    the message, formatted as Lisp's ``format`` would with the arguments' values."""
    if len(goal) < 2:
        raise ShopError(f"(enforce clause [message args...]) needs a clause{where}")
    inner = ctx.compile_goal(goal[1], scope, mode, where)
    lisp = LispCompiler(scope.slot, where)
    control = goal[2] if len(goal) > 2 and isinstance(goal[2], LispString) else None
    arg_forms = goal[3:] if control is not None else goal[2:]
    templates = [
        lisp.template(a[1] if isinstance(a, tuple) and len(a) == 2 and a[0] == "quote" else a) for a in arg_forms
    ]

    def message(env: Env) -> str:
        values = [t(env) for t in templates]
        if control is None:
            return " ".join(format_term(v) for v in values)
        return format_message(str(control), values)

    def solve(env: Env, k: Continuation) -> bool:
        held = False

        def k1() -> bool:
            nonlocal held
            held = True
            return k()

        if inner(env, k1):
            return True
        if not held:
            text = message(env)
            clause = lisp.template(strip(goal[1]))(env)
            raise ShopError(
                f"enforce failed: {format_term(clause)} does not hold" + (f": {text}" if text else "") + where
            )
        return False

    return solve


def _one_var(goal: Goal) -> Goal:
    """SHOP3 also reads ``(forall ?x bounds conditions)``: a single variable without its list."""
    if len(goal) == 4 and isinstance(goal[1], Var):
        return (goal[0], (goal[1],), goal[2], goal[3])
    return goal


def compile_forall(goal: Goal, scope: Scope, _mode: Mode, ctx: Context, where: str) -> Solver:
    """``(forall (?vars) bounds conditions)``: every answer of the bounds satisfies the conditions.

    The variable list opens no scope of its own, as in SHOP3, whose prover substitutes every binding
    made so far into the goals left (a plain tree walk) and never reads the list: a quantified ``?x``
    is the clause's ``?x`` (same slot), so an inner ``(exists (?x) ...)`` under a bound ``?x`` tests
    that value instead of shadowing it (SHOP3 4.3.1's results, tests/shop/test_shop_features.py).
    The bounds' bindings are undone when the quantifier is done, in both."""
    goal = _one_var(goal)
    if len(goal) != 4 or not isinstance(goal[1], tuple):
        raise ShopError(f"(forall (?vars) bounds conditions) expected, got {format_term(goal)}{where}")
    bounds = ctx.compile_precondition(goal[2], scope, FIRST, where)
    conds = ctx.compile_precondition(goal[3], scope, FIRST, where)

    def solve(env: Env, k: Continuation) -> bool:
        violated = False

        def each() -> bool:
            nonlocal violated
            if not conds(env, true_k):
                violated = True
                return True
            return False

        bounds(env, each)
        return False if violated else k()

    return solve


def compile_exists(goal: Goal, scope: Scope, _mode: Mode, ctx: Context, where: str) -> Solver:
    """``(exists (?vars) bounds condition)``: some answer of the bounds satisfies the condition;
    scoped as :func:`compile_forall` (no shadowing, as in SHOP3) and binding nothing outside."""
    goal = _one_var(goal)
    if len(goal) != 4 or not isinstance(goal[1], tuple):
        raise ShopError(f"(exists (?vars) bounds condition) expected, got {format_term(goal)}{where}")
    bounds = ctx.compile_precondition(goal[2], scope, FIRST, where)
    conds = ctx.compile_precondition(goal[3], scope, FIRST, where)

    def solve(env: Env, k: Continuation) -> bool:
        if bounds(env, lambda: conds(env, true_k)):
            return k()
        return False

    return solve


def compile_setof(goal: Goal, scope: Scope, _mode: Mode, ctx: Context, where: str) -> Solver:
    """SHOP3's ``(setof term goal ?result)`` (distinct values) and ``bagof`` (every value)."""
    if len(goal) != 4 or not isinstance(goal[3], Var):
        raise ShopError(f"({goal[0]} term goal ?result) expected, got {format_term(goal)}{where}")
    term = compile_pattern(goal[1], scope)
    inner = ctx.compile_goal(goal[2], scope, ALL, where)
    out_slot = scope.slot(goal[3])
    distinct = goal[0] == "setof"
    budget = ctx.budget

    def solve(env: Env, k: Continuation) -> bool:
        values: list[Any] = []
        for snap in collect_all(inner, env, budget):
            v = build(term, snap)
            if v is UNBOUND:
                raise UnboundVariableError(
                    f"{goal[0]}: the collected term {format_term(goal[1])} is not bound by its goal{where}"
                )
            values.append(v)
        if not values:
            return False
        result = tuple(dict.fromkeys(values)) if distinct else tuple(values)
        cur = env[out_slot]
        if cur is UNBOUND:
            env[out_slot] = result
            r = k()
            env[out_slot] = UNBOUND
            return r
        return k() if cur == result else False

    return solve


def compile_first(goal: Goal, scope: Scope, _mode: Mode, ctx: Context, where: str) -> Solver:
    """SHOP2's ``(:first goals...)``: only the first satisfier, in just-one order."""
    inner = ctx.compile_precondition(tuple(goal[1:]), scope, FIRST, where)

    def solve(env: Env, k: Continuation) -> bool:
        found: list[Snapshot] = []

        def k1() -> bool:
            found.append(tuple(env))
            return True

        inner(env, k1)
        if not found:
            return False
        return restore_each(found, env, k)

    return solve


@dataclass(frozen=True, slots=True)
class SortBy:
    """``(:sort-by key [#'fn] goals)`` compiled: the key, the comparison and the goals (ALL mode)."""

    key: Callable[[Env], Any]
    less: LispFunction
    inner: Solver

    def solutions(self, env: Env, budget: Budget) -> list[Snapshot]:
        """Every satisfier of the goals, stably sorted by the key (SBCL's list merge sort is stable)."""
        keyed = [(self.key(list(s)), s) for s in collect_all(self.inner, env, budget)]
        less = self.less

        def cmp(a: tuple[Any, Snapshot], b: tuple[Any, Snapshot]) -> int:
            if truthy(less(a[0], b[0])):
                return -1
            if truthy(less(b[0], a[0])):
                return 1
            return 0

        keyed.sort(key=functools.cmp_to_key(cmp))
        return [s for _, s in keyed]


def sort_by(goal: Goal, scope: Scope, ctx: Context, where: str) -> SortBy:
    if len(goal) == 3:
        key, fn, body = goal[1], None, goal[2]
    elif len(goal) == 4:
        key, fn, body = goal[1], goal[2], goal[3]
    else:
        raise ShopError(f"(:sort-by key [#'function] goals) expected, got {format_term(goal)}{where}")
    lisp = LispCompiler(scope.slot, where)
    less = lisp.compile(fn if fn is not None else ("function", "<"))([])
    if not callable(less):
        raise ShopError(f"(:sort-by key #'function goals): {format_term(fn)} is not a function{where}")
    return SortBy(lisp.compile(key), less, ctx.compile_precondition(body, scope, ALL, where))


def compile_sort_by(goal: Goal, scope: Scope, _mode: Mode, ctx: Context, where: str) -> Solver:
    sorter = sort_by(goal, scope, ctx, where)
    budget = ctx.budget

    def solve(env: Env, k: Continuation) -> bool:
        return restore_each(sorter.solutions(env, budget), env, k)

    return solve


def compile_external(goal: Goal, scope: Scope, mode: Mode, ctx: Context, where: str) -> Solver:
    """SHOP3's ``(:external goals...)`` asks an external source first; here it is the goals themselves."""
    return ctx.compile_precondition(tuple(goal[1:]), scope, mode, where)


CONNECTIVES: dict[str, Compile] = {
    "and": compile_and,
    "or": compile_or,
    "not": compile_not,
    "imply": compile_imply,
    "enforce": compile_enforce,
    "forall": compile_forall,
    "exists": compile_exists,
    "setof": compile_setof,
    "bagof": compile_setof,
    ":first": compile_first,
    ":sort-by": compile_sort_by,
    ":external": compile_external,
}
