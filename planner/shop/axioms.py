"""Axioms ``(:- head [name] tail ...)`` compiled for calls from goals.

An axiom's branches are if-then-else, as SHOP's cut makes them: once a branch has given a solution, the
later branches are not tried.  The caller's arguments are unified with the head in the axiom's own
environment; caller variables the head leaves open are linked to the head's terms and get their values
from each solution of the branch.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .errors import ShopError
from .lisp import UNBOUND
from .patterns import Env, Pattern, Scope, build, compile_pattern, match, undo
from .solutions import Continuation, Mode, Solver
from .terms import format_term

if TYPE_CHECKING:
    from .conditions import Context
    from .model import Axiom


class AxiomProc:
    """One axiom, its head compiled once and its branches compiled on first use per mode."""

    def __init__(self, axiom: Axiom, ctx: Context) -> None:
        self.axiom = axiom
        self.ctx = ctx
        self.scope = Scope()
        self.head = [compile_pattern(a, self.scope) for a in axiom.head[1:]]
        self._branches: dict[Mode, list[Solver]] = {}
        self.where = f" in axiom {axiom.name}" + (f" (line {axiom.line})" if axiom.line else "")

    def branches(self, mode: Mode) -> list[Solver]:
        br = self._branches.get(mode)
        if br is None:
            compile_branch = self.ctx.compile_precondition
            br = [compile_branch(b.precondition, self.scope, mode, self.where) for b in self.axiom.branches]
            self._branches[mode] = br
        return br

    def call(self, env: Env, cpats: list[Pattern], mode: Mode, k: Continuation, goal: Any = None) -> bool:
        """Prove the axiom for the caller's argument patterns ``cpats`` (over the caller's ``env``).

        A caller argument that is a structure with unbound variables, such as ``(?o . ?os1)`` in
        ``(= ?os (?o . ?os1))``, is unified with the value the head gives it: at once when the head
        term is a constant or an already bound variable, else after each solution of the branch."""
        branches = self.branches(mode)
        axenv: Env = [UNBOUND] * len(self.scope)
        ctrail: list[int] = []
        links: list[tuple[Pattern, Pattern]] = []  # caller pattern <- the head term that will give its value
        for hp, cp in zip(self.head, cpats):
            if cp[0] == "v" and env[cp[1]] is UNBOUND:
                cs = cp[1]
                if hp[0] == "c":
                    env[cs] = hp[1]
                    ctrail.append(cs)
                elif hp[0] == "v" and axenv[hp[1]] is not UNBOUND:
                    env[cs] = axenv[hp[1]]
                    ctrail.append(cs)
                else:
                    links.append((cp, hp))
                continue
            value = build(cp, env)
            if value is UNBOUND:  # a structure with unbound variables
                known = build(hp, axenv)
                if known is not UNBOUND:
                    if not match(cp, known, env, ctrail):
                        undo(env, ctrail)
                        return False
                    continue
                if hp[0] == "v":
                    links.append((cp, hp))
                    continue
                undo(env, ctrail)
                shown = format_term(goal) if goal is not None else f"({self.axiom.name} ...)"
                raise ShopError(
                    f"the call {shown} gives axiom {self.axiom.name} a partly bound structure where its head "
                    f"{format_term(self.axiom.head)} has a structure too; the planner unifies these only when "
                    f"one of them is ground: bind the structure's variables before the call{self.where}"
                )
            if not match(hp, value, axenv, []):
                undo(env, ctrail)
                return False
        committed = False

        def k2() -> bool:
            nonlocal committed
            committed = True
            bound: list[int] = []
            for cp, hp in links:
                v: Any = build(hp, axenv)
                if v is UNBOUND:
                    continue
                if not match(cp, v, env, bound):
                    undo(env, bound)
                    return False
            r = k()
            undo(env, bound)
            return r

        ctx = self.ctx
        ctx.inferences += 1
        budget = ctx.budget
        budget.work += 1
        if budget.work >= budget.next_check:
            budget.check()
        for br in branches:
            if br(axenv, k2):
                undo(env, ctrail)
                return True
            if committed:
                break
        undo(env, ctrail)
        return False
