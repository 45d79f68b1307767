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
from .patterns import Env, Pattern, Scope, build, compile_pattern, match, strip_pattern, undo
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

    def call(self, env: Env, cpats: list[Pattern], mode: Mode, k: Continuation) -> bool:
        """Prove the axiom for the caller's argument patterns ``cpats`` (over the caller's ``env``)."""
        branches = self.branches(mode)
        axenv: Env = [UNBOUND] * len(self.scope)
        ctrail: list[int] = []
        links: list[tuple[int, Pattern]] = []  # caller slot <- the head term that will give its value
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
                    links.append((cs, hp))
                continue
            value = build(cp, env)
            if value is UNBOUND:
                undo(env, ctrail)
                raise ShopError(
                    f"axiom {self.axiom.name} called with a partly bound structured argument "
                    f"{format_term(strip_pattern(cp))}; bind its variables first{self.where}"
                )
            if not match(hp, value, axenv, []):
                undo(env, ctrail)
                return False
        committed = False

        def k2() -> bool:
            nonlocal committed
            committed = True
            bound: list[int] = []
            for cs, hp in links:
                v: Any = build(hp, axenv)
                if v is UNBOUND:
                    continue
                cur = env[cs]
                if cur is UNBOUND:
                    env[cs] = v
                    bound.append(cs)
                elif cur != v:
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
