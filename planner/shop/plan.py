"""What a search returns: plans (steps with costs and their decomposition tree), statistics, the
limit that stopped the search, and, when nothing was found, an explanation."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from .terms import Term, format_term

if TYPE_CHECKING:
    from .explain import Explanation


@dataclass(frozen=True, slots=True)
class Step:
    """One operator application: ``Step("!move-to", ("amigo-robot1", "start-region", "x"), 1.0)``.

    Arguments are symbols (``str``, lower case) or numbers; an operator whose argument is itself a
    list, like logistics' ``(!add-protection (truck-at t1 l1))``, gets a tuple there."""

    name: str
    args: tuple[Term, ...]
    cost: float = 1.0

    @property
    def internal(self) -> bool:
        """``!!name`` operators are bookkeeping, not actions."""
        return self.name.startswith("!!")

    def call(self) -> tuple[Term, ...]:
        return (self.name,) + tuple(self.args)

    def to_text(self) -> str:
        return format_term(self.call())

    def to_list(self) -> list[Any]:
        return [self.name] + [_jsonable(a) for a in self.args]


def _jsonable(term: Term) -> Any:
    if isinstance(term, tuple):
        return [_jsonable(t) for t in term]
    if isinstance(term, (int, float, str)):
        return term
    return format_term(term)


@dataclass(frozen=True, slots=True)
class TreeNode:
    """A task in the decomposition tree: reduced by ``method`` (its ``branch``) into ``children``,
    or, for a primitive task, carried out by the plan step ``step`` (an index into ``plan.steps``)."""

    task: tuple[Term, ...]
    method: str | None = None
    branch: str | None = None
    children: tuple[TreeNode, ...] = ()
    step: int | None = None

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"task": _jsonable(self.task)}
        if self.step is not None:
            d["step"] = self.step
        else:
            d["method"] = self.method
            d["branch"] = self.branch
            d["children"] = [c.to_dict() for c in self.children]
        return d

    def to_text(self, indent: int = 0) -> str:
        pad = "  " * indent
        head = pad + format_term(self.task)
        if self.step is not None:
            lines = [head + f"  [step {self.step}]"]
        else:
            label = (self.method or "?") + (f" / {self.branch}" if self.branch else "")
            lines = [head + f"  <- {label}"]
            lines += [c.to_text(indent + 1) for c in self.children]
        return "\n".join(lines)


@dataclass(frozen=True, slots=True)
class PlanTree:
    roots: tuple[TreeNode, ...]

    def to_dict(self) -> dict[str, Any]:
        return {"roots": [r.to_dict() for r in self.roots]}

    def to_text(self) -> str:
        return "\n".join(r.to_text() for r in self.roots)


@dataclass(frozen=True, slots=True)
class Plan:
    """Steps in order (internal ``!!`` operators included; ``actions`` leaves them out), the total
    cost, and the decomposition tree that produced it (not part of equality)."""

    steps: tuple[Step, ...]
    cost: float = 0.0
    tree: PlanTree | None = field(default=None, compare=False)

    @property
    def actions(self) -> tuple[Step, ...]:
        """Steps that are real actions (not ``!!internal`` bookkeeping)."""
        return tuple(s for s in self.steps if not s.internal)

    def __len__(self) -> int:
        return len(self.steps)

    def to_text(self) -> str:
        """One operator call per line with its cost, as SHOP prints plans."""
        return "\n".join(f"{s.to_text()} {_cost_text(s.cost)}" for s in self.steps)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "steps": [s.to_list() for s in self.steps],
            "costs": [s.cost for s in self.steps],
            "cost": self.cost,
        }
        if self.tree is not None:
            d["tree"] = self.tree.to_dict()
        return d


def _cost_text(cost: object) -> str:
    return repr(float(cost)) if isinstance(cost, (int, float)) else str(cost)


@dataclass(frozen=True, slots=True)
class Stats:
    """Search statistics: nodes generated, generators exhausted (backtracks), wall seconds, plans
    found, and axiom calls (``inferences``)."""

    nodes_expanded: int = 0
    backtracks: int = 0
    seconds: float = 0.0
    plans_found: int = 0
    inferences: int = 0

    def to_dict(self) -> dict[str, Any]:
        return {
            "nodes_expanded": self.nodes_expanded,
            "backtracks": self.backtracks,
            "seconds": round(self.seconds, 6),
            "plans_found": self.plans_found,
            "inferences": self.inferences,
        }


@dataclass(frozen=True, slots=True)
class SearchResult:
    """``plans`` (for shortest/cheapest: the best one), ``limit`` (None, "time", "nodes" or "depth":
    what stopped the search early; the plans are then the best found so far), ``stats``, and, when no
    plan was found, an ``explanation`` (:class:`planner.shop.explain.Explanation`)."""

    plans: tuple[Plan, ...]
    stats: Stats
    limit: str | None = None
    explanation: Explanation | None = None
    warnings: tuple[str, ...] = ()  # e.g. a task a method names that the domain does not define

    @property
    def found(self) -> bool:
        return bool(self.plans)

    def to_dict(self, tree: bool = False) -> dict[str, Any]:
        plans = []
        for p in self.plans:
            d: dict[str, Any] = {"steps": [s.to_list() for s in p.steps], "cost": p.cost}
            if tree and p.tree is not None:
                d["tree"] = p.tree.to_dict()
            plans.append(d)
        out: dict[str, Any] = {"plans": plans, "stats": self.stats.to_dict(), "limit": self.limit}
        if self.warnings:
            out["warnings"] = list(self.warnings)
        if self.explanation is not None:
            out["explanation"] = self.explanation.to_dict()
        return out
