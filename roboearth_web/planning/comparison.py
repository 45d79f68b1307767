"""Two (or more) plan runs of one recipe side by side: what each robot's chosen plan does that the others'
do not -- in the paper's experiment, the Care-O-bot's tray (``raise-tray``, ``!put-on-tray``,
``!take-from-tray``) against Amigo's two arms. Reads stored plan runs only; no HTTP here."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from .tree_svg import action_numbers, is_internal, tree_names


@dataclass
class RunColumn:
    run: Any  # PlanRun
    simulation: Any = None  # the latest SimulationRun of the run, if any
    job: Any = None  # the job that made the run, if the page was asked for jobs
    steps: list[dict[str, Any]] = field(
        default_factory=list
    )  # the chosen plan: {"text", "number", "internal", "differs"}
    only_here: list[str] = field(default_factory=list)  # node keys no other column's tree has
    only_operators: list[str] = field(default_factory=list)  # operators no other chosen plan uses
    only_branches: list[str] = field(default_factory=list)  # method/branch no other tree uses

    @property
    def chosen_plan(self) -> dict[str, Any] | None:
        plans, chosen = self.run.plans, self.run.chosen
        if not plans or chosen is None or not 0 <= int(chosen) < len(plans):
            return None
        return plans[int(chosen)]


def _operators(plan: dict[str, Any] | None) -> set[str]:
    return {str(step[0]) for step in (plan or {}).get("steps") or [] if step}


def compare_columns(columns: list[RunColumn]) -> list[RunColumn]:
    """Fill in each column's chosen plan and what only it does (given the other columns)."""
    trees = [tree_names((c.run.result or {}).get("tree")) for c in columns]
    operators = [_operators(c.chosen_plan) for c in columns]
    for i, column in enumerate(columns):
        others_tree = set().union(*(t for j, t in enumerate(trees) if j != i)) if len(columns) > 1 else trees[i]
        others_ops = set().union(*(o for j, o in enumerate(operators) if j != i)) if len(columns) > 1 else operators[i]
        only = trees[i] - others_tree
        column.only_here = sorted(only)
        column.only_branches = sorted(k for k in only if "/" in k)
        column.only_operators = sorted(op for op in operators[i] - others_ops if not is_internal(op))
        plan = column.chosen_plan
        steps = (plan or {}).get("steps") or []
        numbers = action_numbers(steps)
        column.steps = [
            {
                "text": "(" + " ".join(str(s) for s in step) + ")",
                "number": numbers.get(k),
                "internal": bool(step) and is_internal(str(step[0])),
                "differs": bool(step) and str(step[0]) in column.only_operators,
            }
            for k, step in enumerate(steps)
        ]
    return columns
