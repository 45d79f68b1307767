"""Preconditions compiled once into closures: SHOP's theorem prover without re-interpreting terms.

A precondition is compiled into a :data:`~planner.shop.solutions.Solver` (the continuation protocol is
described in :mod:`planner.shop.solutions`).  This module dispatches each goal to the module of its
concept -- atoms (:mod:`~planner.shop.atoms`: facts and axioms), connectives and quantifiers
(:mod:`~planner.shop.connectives`), Lisp evaluation (:mod:`~planner.shop.lisp_goals`) -- and holds the
run-time :class:`Context` they share.

Satisfier order follows SHOP3 exactly, because SHOP's plans depend on it:

* ``first`` mode (operator preconditions, ``:first``): candidates in state order (newest fact first,
  see :mod:`planner.shop.state`), facts before axioms, axioms in the order written, depth first.
* ``all`` mode (method preconditions): SHOP3 gathers every answer and, at every choice point, puts the
  answers of later candidates in front (``shop-union`` of new answers with old ones) -- which is the
  reverse of the depth-first order, with facts still before axioms.  We enumerate depth first with
  axioms before facts and reverse the whole list, dropping repeated answers (SHOP keeps each answer
  once, by the values of the query's variables).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .atoms import compile_atom
from .axioms import AxiomProc
from .connectives import CONNECTIVES, Goal, SortBy, goal_list, sort_by
from .errors import ShopError, UnboundVariableError
from .lisp import UNBOUND
from .lisp_goals import LISP_GOALS
from .patterns import Env, Scope
from .solutions import ALL, FIRST, Budget, Continuation, Mode, Snapshot, Solver, TimeUp, collect_all
from .state import State
from .terms import Term, Var, format_term

if TYPE_CHECKING:
    from .model import Domain

__all__ = ["ALL", "FIRST", "Condition", "Context", "Scope", "TimeUp", "compile_goal", "normalize"]

_DYNAMIC_CACHE = 20_000


class Context:
    """What compiled goals need at run time: the domain's axioms, the current state, and the budget
    of time that long proofs charge (a precondition can take longer than a search node)."""

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.state = State()  # the search's state, set when it starts
        self.budget = Budget()
        self.inferences = 0  # axiom calls, reported in the search statistics
        self._axiom_procs: dict[tuple[str, int], list[AxiomProc]] = {}
        self._dynamic: dict[tuple[Term, Mode], tuple[Solver, int]] = {}

    def compile_goal(self, goal: Term, scope: Scope, mode: Mode, where: str) -> Solver:
        return compile_goal(goal, scope, mode, self, where)

    def compile_precondition(self, pre: Term, scope: Scope, mode: Mode, where: str) -> Solver:
        return compile_goal(normalize(pre), scope, mode, self, where)

    def axiom_procs(self, pred: str, arity: int) -> list[AxiomProc]:
        key = (pred, arity)
        procs = self._axiom_procs.get(key)
        if procs is None:
            procs = [AxiomProc(ax, self) for ax in self.domain.axioms_for(pred) if len(ax.head) - 1 == arity]
            self._axiom_procs[key] = procs
        return procs

    def dynamic_goal(self, value: Term, mode: Mode) -> tuple[Solver, int]:
        """A goal known only at run time (a variable's value), compiled once: (solver, slots it needs)."""
        key = (value, mode)
        entry = self._dynamic.get(key)
        if entry is None:
            if len(self._dynamic) >= _DYNAMIC_CACHE:
                self._dynamic.clear()  # a compiled domain lives long; keep its caches bounded
            scope = Scope()
            solve = compile_goal(normalize(value), scope, mode, self, " in a goal bound at run time")
            entry = self._dynamic[key] = (solve, len(scope))
        return entry


def normalize(pre: Term) -> Term:
    """A precondition as one formula: () is true, a list of goals is their conjunction."""
    if isinstance(pre, Var):
        return pre
    if not isinstance(pre, tuple):
        raise ShopError(f"a precondition must be a list, got {format_term(pre)}")
    if not pre:
        return goal_list(())
    if isinstance(pre[0], (tuple, Var)):
        return goal_list(pre)
    return pre


def compile_goal(goal: Term, scope: Scope, mode: Mode, ctx: Context, where: str = "") -> Solver:
    """Compile one formula (already :func:`normalize`\\ d at the top) into ``solve(env, k)``."""
    if isinstance(goal, Var):
        return _compile_dynamic(goal, scope, mode, ctx, where)
    if not isinstance(goal, tuple) or not goal:
        raise ShopError(f"not a goal: {goal!r}{where}")
    head = goal[0]
    if isinstance(head, (tuple, Var)):
        # a list of goals in a goal's place: SHOP3 reads it as (and goals...), or as its one goal
        inner = goal[0] if len(goal) == 1 else ("and", *goal)
        return compile_goal(inner, scope, mode, ctx, where)
    if not isinstance(head, str):
        raise ShopError(f"a goal must start with a predicate or a connective, got {format_term(goal)}{where}")
    handler = CONNECTIVES.get(head) or LISP_GOALS.get(head)
    if handler is not None:
        return handler(goal, scope, mode, ctx, where)
    return compile_atom(goal, scope, mode, ctx)


def _compile_dynamic(var: Var, scope: Scope, mode: Mode, ctx: Context, where: str) -> Solver:
    """A goal held by a variable, e.g. ``(:- (holds ?g) (?g))``: compiled when its value is known."""
    slot = scope.slot(var)

    def solve(env: Env, k: Continuation) -> bool:
        value = env[slot]
        if value is UNBOUND:
            raise UnboundVariableError(f"the goal variable {var.name} has no value when it is proved{where}")
        inner, n = ctx.dynamic_goal(value, mode)
        return inner([UNBOUND] * n, k)

    return solve


class Condition:
    """A clause's precondition, compiled (when the clause is loaded) for both modes the planner asks for."""

    def __init__(self, pre: Term, scope: Scope, ctx: Context, where: str) -> None:
        self.pre = normalize(pre)
        self.scope = scope
        self.ctx = ctx
        self.where = where
        head = self.pre[0] if isinstance(self.pre, tuple) and self.pre else None
        self.kind = head if head in (":first", ":sort-by") else "plain"
        # compiled eagerly so that errors (unsupported functions ...) surface when the clause is loaded
        self._first = compile_goal(self.pre, scope, FIRST, ctx, where)
        self._all: Solver | None = None
        self._sort: SortBy | None = None
        if self.kind == ":sort-by":
            assert isinstance(self.pre, tuple)
            self._sort = sort_by(self.pre, scope, ctx, where)
        elif self.kind != ":first":
            self._all = compile_goal(self.pre, scope, ALL, ctx, where)

    def first(self, env: Env) -> Snapshot | None:
        """The first satisfier (an env snapshot) in SHOP's just-one order, or None."""
        found: list[Snapshot] = []

        def k() -> bool:
            found.append(tuple(env))
            return True

        self._first(env, k)
        return found[0] if found else None

    def all(self, env: Env) -> list[Snapshot]:
        """Every satisfier in the order SHOP3's find-satisfiers returns them."""
        if self._sort is not None:
            return self._sort.solutions(env, self.ctx.budget)
        if self._all is None:  # (:first ...): its one satisfier
            snap = self.first(env)
            return [snap] if snap is not None else []
        return collect_all(self._all, env, self.ctx.budget)


def conjuncts(pre: Term) -> tuple[Goal, tuple[Term, ...]]:
    """A precondition as (wrapper, conjuncts): ``(:first a b)`` -> ``((":first",), (a, b))``, a plain
    conjunction -> ``(("and",), (...))``, ``:sort-by`` -> its goals; for explaining failures."""
    goal = normalize(pre)
    wrap: Goal = ("and",)
    if isinstance(goal, tuple) and goal and goal[0] == ":first":
        goal, wrap = normalize(tuple(goal[1:])), (":first",)
    elif isinstance(goal, tuple) and goal and goal[0] == ":sort-by":
        goal = normalize(goal[-1])
    if isinstance(goal, tuple) and goal and goal[0] == "and":
        return wrap, tuple(goal[1:])
    return wrap, (goal,)
