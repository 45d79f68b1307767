"""Reading plans as SHOP prints them, e.g. ``((!op a b) 1.0 (!op2 c) 1.0)``, or one call per line
with or without its cost, or SHOP3's ``(:problem ... :plan (((!op a) 1.0) ...))`` records, or the
list of plans ``find-plans`` returns (the first plan is read)."""

from __future__ import annotations

from typing import Any

from .errors import ShopSyntaxError
from .lisp import strip
from .plan import Plan, Step
from .sexpr import read_all
from .terms import format_term


def _is_call(x: Any) -> bool:
    return isinstance(x, tuple) and bool(x) and isinstance(x[0], str) and x[0].startswith("!")


def _shown(x: Any, limit: int = 80) -> str:
    text = format_term(strip(x))
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _steps_from(items: Any, source: str) -> list[Step]:
    steps: list[Step] = []
    i = 0
    items = list(items)
    while i < len(items):
        x = items[i]
        if _is_call(x):
            cost = 1.0
            if i + 1 < len(items) and isinstance(items[i + 1], (int, float)):
                cost = float(items[i + 1])
                i += 1
            steps.append(Step(x[0], tuple(strip(a) for a in x[1:]), cost))
        elif isinstance(x, tuple) and len(x) == 2 and _is_call(x[0]) and isinstance(x[1], (int, float)):
            steps.append(Step(x[0][0], tuple(strip(a) for a in x[0][1:]), float(x[1])))
        else:
            line = getattr(x, "line", None)
            raise ShopSyntaxError(
                f"expected an operator call such as (!op a b) or a cost, got {_shown(x)}", source=source, line=line
            )
        i += 1
    return steps


def parse_plan(text: str, source: str = "<plan>") -> Plan:
    forms = read_all(text, source)
    for f in forms:  # a SHOP3 result record: (:problem name ... :plan (...))
        if isinstance(f, tuple) and f and f[0] == ":problem":
            for j in range(len(f) - 1):
                if f[j] == ":plan":
                    forms = [f[j + 1]]
                    break
    items: Any = forms
    if len(forms) == 1 and isinstance(forms[0], tuple) and not _is_call(forms[0]):
        items = forms[0]
        # find-plans returns a list of plans, ((plan1...) (plan2...)): read the first one
        if (
            items
            and isinstance(items[0], tuple)
            and not _is_call(items[0])
            and items[0]
            and isinstance(items[0][0], tuple)
            and _is_call(items[0][0])
            and not (len(items[0]) == 2 and isinstance(items[0][1], (int, float)))
        ):
            items = items[0]
    steps = _steps_from(items, source)
    return Plan(steps=tuple(steps), cost=float(sum(s.cost for s in steps)))
