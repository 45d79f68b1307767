"""Reads a plan to execute: the planner's JSON (``{"plans": [{"steps": ..., "cost": n}], "chosen": i}``),
a bare list of steps, or a SHOP plan file (``((!op a b) 1.0 (!op2 c) 1.0 ...)``). A step is a tuple of
lower-cased symbols, operator first."""

from __future__ import annotations

import json
from pathlib import Path

from .errors import PlanFormatError

Step = tuple[str, ...]


def steps_from_data(data, where: str = "<plan>") -> list[Step]:
    if isinstance(data, dict):
        if "plans" in data:
            plans = data["plans"]
            if not plans:
                raise PlanFormatError(f'{where}: the planner found no plan ("plans" is empty); nothing to run')
            chosen = data.get("chosen", 0) or 0
            if not isinstance(chosen, int) or not 0 <= chosen < len(plans):
                raise PlanFormatError(f'{where}: "chosen" is {chosen!r} but there are {len(plans)} plans')
            data = plans[chosen]
        if "steps" not in data:
            raise PlanFormatError(f'{where}: expected planner JSON with "plans" or a plan with "steps"')
        data = data["steps"]
    if not isinstance(data, list):
        raise PlanFormatError(f"{where}: a plan is a list of steps, found {type(data).__name__}")
    steps = []
    for k, raw in enumerate(data, 1):
        if isinstance(raw, dict):
            raw = [raw.get("name") or raw.get("operator"), *raw.get("args", [])]
        if isinstance(raw, str):
            raw = raw.strip("() ").split()
        if not isinstance(raw, (list, tuple)) or not raw or not all(isinstance(x, (str, int, float)) for x in raw):
            raise PlanFormatError(f'{where}: step {k} is {raw!r}; write it as ["!op", "arg", ...]')
        steps.append(tuple(plan_symbol(x) for x in raw))
    return steps


def plan_symbol(term) -> str:
    """A plan argument as the planner's symbol: an IRI becomes its local name; all lower case."""
    text = str(term)
    if "#" in text:
        text = text.rsplit("#", 1)[1]
    return text.lower()


def steps_from_text(text: str, where: str = "<plan>") -> list[Step]:
    stripped = text.lstrip()
    if stripped.startswith(("{", "[")):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise PlanFormatError(f"{where}, line {exc.lineno}: invalid JSON ({exc.msg})") from None
        return steps_from_data(data, where)
    return steps_from_shop(text, where)


def steps_from_shop(text: str, where: str = "<plan>") -> list[Step]:
    try:
        from planner.shop import parse_plan  # the planner's own reader of SHOP plan files
    except ImportError:
        parse_plan = None
    if parse_plan is not None:
        try:
            plan = parse_plan(text)
            return [tuple(plan_symbol(x) for x in (s.name, *s.args)) for s in plan.steps]
        except Exception as exc:  # noqa: BLE001 - fall back to the plain reader below, then report
            first_error = exc
    else:
        first_error = None
    try:
        return _read_shop_plan(text)
    except PlanFormatError as exc:
        raise PlanFormatError(
            f"{where}: {exc}" + (f" (planner.shop said: {first_error})" if first_error else "")
        ) from None


def _read_shop_plan(text: str) -> list[Step]:
    """SHOP's plan notation: a list alternating operator instances and their costs."""
    tokens, line_of = [], []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.split(";", 1)[0]
        for tok in line.replace("(", " ( ").replace(")", " ) ").split():
            tokens.append(tok)
            line_of.append(lineno)
    if not tokens:
        raise PlanFormatError("empty plan file")
    stack: list[list] = []
    top = None
    for tok, lineno in zip(tokens, line_of):
        if tok == "(":
            stack.append([])
        elif tok == ")":
            if not stack:
                raise PlanFormatError(f"line {lineno}: unbalanced ')'")
            done = stack.pop()
            if stack:
                stack[-1].append(done)
            else:
                top = done
                break
        else:
            if not stack:
                raise PlanFormatError(f"line {lineno}: expected '(' before {tok!r}")
            stack[-1].append(tok)
    if top is None:
        raise PlanFormatError("unbalanced '(' : the plan list is not closed")
    if top and isinstance(top[0], list) and top[0] and isinstance(top[0][0], list):
        top = top[0]  # a list of plans: take the first
    steps = []
    for item in top:
        if isinstance(item, list):
            if not item or not all(isinstance(x, str) for x in item):
                raise PlanFormatError(f"a step must be (!op arg ...), found {item!r}")
            steps.append(tuple(plan_symbol(x) for x in item))
    return steps


def read_plan(path: str | Path) -> list[Step]:
    p = Path(path)
    if not p.is_file():
        raise PlanFormatError(f"{p}: plan file not found (give the planner's --json output or a SHOP plan file)")
    return steps_from_text(p.read_text(), str(p))
