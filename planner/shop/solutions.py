"""How compiled goals produce their solutions, and how long they may take.

A compiled goal is a :data:`Solver`, ``solve(env, k) -> bool``: it binds variable slots of ``env``,
calls the continuation ``k()`` once per solution, undoes its own bindings, and returns True as soon as
a ``k()`` returns True (that is how "first solution" stops the search).  Conjunctions are chains of
continuations, so backtracking is ordinary control flow and nothing is copied per solution.

A goal is compiled for one of two modes: :data:`FIRST` (SHOP's just-one order, for operator
preconditions and ``:first``) or :data:`ALL` (the order of SHOP3's ``find-satisfiers``, for method
preconditions); :mod:`planner.shop.conditions` explains the orders.

The :class:`Budget` is the search's time limit, charged by the work done (facts examined, solutions
collected, axioms called) and checked against the clock every :data:`CHECK_EVERY` units, so that a
deadline holds inside one long proof or one huge effect list, not only between search nodes.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Literal, TypeAlias

from .patterns import Env

Mode: TypeAlias = Literal["first", "all"]
FIRST: Mode = "first"
ALL: Mode = "all"

Continuation: TypeAlias = Callable[[], bool]
Solver: TypeAlias = Callable[[Env, Continuation], bool]
Snapshot: TypeAlias = tuple[object, ...]  # an env's values at one solution

CHECK_EVERY = 4096  # work units between two looks at the clock (about a millisecond of work)
_NEVER = sys.maxsize


class TimeUp(Exception):
    """Raised inside a long proof when the search's deadline has passed (caught by the search);
    ``kind`` is the limit: "time" (wall clock) or "cpu time"."""

    def __init__(self, kind: str = "time") -> None:
        super().__init__(kind)
        self.kind = kind


class Budget:
    """The deadline of a search, checked as work is done.

    Hot loops add their work to ``work`` and call :meth:`check` when it reaches ``next_check``; with no
    deadline ``next_check`` is never reached, so an unlimited search pays one addition per loop."""

    __slots__ = ("deadline", "cpu_deadline", "work", "next_check")

    def __init__(self) -> None:
        self.deadline: float | None = None
        self.cpu_deadline: float | None = None
        self.work = 0
        self.next_check = _NEVER

    def start(self, deadline: float | None, cpu_deadline: float | None = None) -> None:
        """Measure from now on against ``deadline`` (a ``time.perf_counter()`` value, or None) and
        ``cpu_deadline`` (a ``time.process_time()`` value, or None)."""
        self.deadline = deadline
        self.cpu_deadline = cpu_deadline
        self.work = 0
        self.next_check = CHECK_EVERY if deadline is not None or cpu_deadline is not None else _NEVER

    def charge(self, units: int) -> None:
        self.work += units
        if self.work >= self.next_check:
            self.check()

    def check(self) -> None:
        """Raise :class:`TimeUp` if the deadline has passed; otherwise look again later."""
        limited = self.deadline is not None or self.cpu_deadline is not None
        self.next_check = self.work + CHECK_EVERY if limited else _NEVER
        if self.deadline is not None and time.perf_counter() > self.deadline:
            raise TimeUp("time")
        if self.cpu_deadline is not None and time.process_time() > self.cpu_deadline:
            raise TimeUp("cpu time")

    def expired(self) -> bool:
        if self.cpu_deadline is not None and time.process_time() > self.cpu_deadline:
            return True
        return self.deadline is not None and time.perf_counter() > self.deadline


def true_k() -> bool:
    return True


def collect_all(inner: Solver, env: Env, budget: Budget) -> list[Snapshot]:
    """Every solution of ``inner`` (compiled in ALL mode) as env snapshots, in SHOP3's order: the
    reverse of the depth-first order, each answer once."""
    natural: list[Snapshot] = []

    def k() -> bool:
        natural.append(tuple(env))
        budget.work += 1
        if budget.work >= budget.next_check:
            budget.check()
        return False

    inner(env, k)
    return list(dict.fromkeys(reversed(natural)))


def restore_each(snaps: list[Snapshot], env: Env, k: Continuation) -> bool:
    """Continue with each snapshot in turn as the environment; the environment is restored after."""
    saved = env[:]
    for snap in snaps:
        env[:] = snap
        if k():
            env[:] = saved
            return True
    env[:] = saved
    return False
