"""Goals that evaluate a Lisp expression (with :mod:`planner.shop.lisp`'s safe evaluator): ``(eval expr)``
and ``(call fn args...)`` hold when the value is true; ``(assign ?v expr)`` binds ``?v`` to the value
(or checks it, when bound); ``(assign* ?v expr)`` tries every element of the value's list in turn."""

from __future__ import annotations

from typing import TYPE_CHECKING

from .errors import ShopError
from .lisp import UNBOUND, Evaluator, LispCompiler, truthy
from .patterns import Env, Scope
from .solutions import Continuation, Mode, Solver
from .terms import Var, format_term

if TYPE_CHECKING:
    from .conditions import Context
    from .connectives import Goal


def compile_eval(goal: Goal, scope: Scope, _mode: Mode, _ctx: Context, where: str) -> Solver:
    if len(goal) < 2:
        raise ShopError(f"(eval expression) needs an expression{where}")
    expr = goal[1] if len(goal) == 2 else tuple(goal[1:])
    return _holds_when_true(LispCompiler(scope.slot, where).compile(expr))


def compile_call(goal: Goal, scope: Scope, _mode: Mode, _ctx: Context, where: str) -> Solver:
    if len(goal) < 2:
        raise ShopError(f"(call function args...) needs a function{where}")
    return _holds_when_true(LispCompiler(scope.slot, where).compile(tuple(goal)))


def _holds_when_true(fn: Evaluator) -> Solver:
    def solve(env: Env, k: Continuation) -> bool:
        if truthy(fn(env)):
            return k()
        return False

    return solve


def _assign_target(goal: Goal, scope: Scope, where: str) -> int:
    target = goal[1] if len(goal) == 3 else None
    if not isinstance(target, Var):
        raise ShopError(f"({goal[0]} ?var expression) expected, got {format_term(goal)}{where}")
    return scope.slot(target)


def compile_assign(goal: Goal, scope: Scope, _mode: Mode, _ctx: Context, where: str) -> Solver:
    slot = _assign_target(goal, scope, where)
    fn = LispCompiler(scope.slot, where).compile(goal[2])

    def solve(env: Env, k: Continuation) -> bool:
        value = fn(env)
        cur = env[slot]
        if cur is UNBOUND:
            env[slot] = value
            r = k()
            env[slot] = UNBOUND
            return r
        return k() if cur == value else False

    return solve


def compile_assign_star(goal: Goal, scope: Scope, _mode: Mode, _ctx: Context, where: str) -> Solver:
    slot = _assign_target(goal, scope, where)
    fn = LispCompiler(scope.slot, where).compile(goal[2])

    def solve(env: Env, k: Continuation) -> bool:
        values = fn(env)
        if not isinstance(values, tuple):
            values = (values,)
        cur = env[slot]
        for value in values:
            if cur is UNBOUND:
                env[slot] = value
                r = k()
                env[slot] = UNBOUND
                if r:
                    return True
            elif cur == value and k():
                return True
        return False

    return solve


LISP_GOALS = {
    "eval": compile_eval,
    "call": compile_call,
    "assign": compile_assign,
    "assign*": compile_assign_star,
}
