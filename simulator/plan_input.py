"""Reads a plan to execute: the planner's JSON (``{"plans": [{"steps": ..., "cost": n}], "chosen": i}``),
a bare list of steps, or a SHOP plan file (``((!op a b) 1.0 (!op2 c) 1.0 ...)``, read by the planner's
own reader, :func:`planner.shop.parse_plan`). A step is a tuple of lower-cased symbols, operator first."""

from __future__ import annotations

import json
import reprlib
from pathlib import Path

from planner.owl.names import symbol
from planner.shop import ShopError, parse_plan

from .errors import PlanFormatError

Step = tuple[str, ...]


def _short(value: object) -> str:
    """A bounded repr for messages: a hostile step nested a thousand deep prints as ``[[[...]]]``."""
    r = reprlib.Repr()
    r.maxlevel, r.maxlist, r.maxdict, r.maxstring, r.maxother = 3, 6, 4, 60, 60
    return r.repr(value)


def steps_from_data(data: object, where: str = "<plan>") -> list[Step]:
    """Steps from decoded JSON: the planner's ``--json`` output, one plan with ``steps``, or a list of
    steps, each ``["!op", "arg", ...]``, ``"(!op arg ...)"`` or ``{"name": "!op", "args": [...]}``."""
    if isinstance(data, dict):
        if "plans" in data:
            plans = data["plans"]
            if not isinstance(plans, list):
                raise PlanFormatError(f'{where}: "plans" is {_short(plans)}; expected a list of plans')
            if not plans:
                raise PlanFormatError(f'{where}: the planner found no plan ("plans" is empty); nothing to run')
            chosen = data.get("chosen", 0) or 0
            if not isinstance(chosen, int) or not 0 <= chosen < len(plans):
                raise PlanFormatError(f'{where}: "chosen" is {_short(chosen)} but there are {len(plans)} plans')
            data = plans[chosen]
        if not isinstance(data, dict) or "steps" not in data:
            raise PlanFormatError(f'{where}: expected planner JSON with "plans" or a plan with "steps"')
        data = data["steps"]
    if not isinstance(data, list):
        raise PlanFormatError(f"{where}: a plan is a list of steps, found {type(data).__name__}")
    return [_step(raw, k, where) for k, raw in enumerate(data, 1)]


def _step(raw: object, k: int, where: str) -> Step:
    terms: object = raw
    if isinstance(raw, dict):
        args = raw.get("args", [])
        terms = [raw.get("name") or raw.get("operator"), *args] if isinstance(args, list) else None
    elif isinstance(raw, str):
        terms = raw.strip("() ").split()
    if (
        not isinstance(terms, (list, tuple))
        or not terms
        or not all(isinstance(x, (str, int, float)) and not isinstance(x, bool) for x in terms)
    ):
        raise PlanFormatError(f'{where}: step {k} is {_short(raw)}; write it as ["!op", "arg", ...]')
    return tuple(plan_symbol(x) for x in terms)


def plan_symbol(term: str | int | float) -> str:
    """A plan argument as the planner's symbol: an IRI becomes its local name; all lower case."""
    text = str(term)
    if "#" in text or "://" in text:
        return symbol(text)
    return text.lower()


def steps_from_text(text: str, where: str = "<plan>") -> list[Step]:
    """Steps from a plan file's text: JSON when it starts with ``{`` or ``[``, else SHOP's notation."""
    stripped = text.lstrip()
    if not stripped:
        raise PlanFormatError(f"{where}: the plan file is empty")
    if stripped.startswith(("{", "[")):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise PlanFormatError(f"{where}, line {exc.lineno}: invalid JSON ({exc.msg})") from None
        except RecursionError:
            raise PlanFormatError(f"{where}: the JSON nests lists or objects too deeply to be a plan") from None
        return steps_from_data(data, where)
    return steps_from_shop(text, where)


def steps_from_shop(text: str, where: str = "<plan>") -> list[Step]:
    """Steps from SHOP's plan notation (operator instances, each optionally followed by its cost)."""
    try:
        plan = parse_plan(text, where)
    except ShopError as exc:
        where_exactly = exc.where() if exc.source else where
        raise PlanFormatError(f"{where_exactly}: not a plan (JSON or SHOP's notation): {exc.message}") from None
    except RecursionError:
        raise PlanFormatError(f"{where}: the plan nests lists too deeply to be read as a SHOP plan") from None
    return [tuple(plan_symbol(x) for x in (s.name, *s.args)) for s in plan.steps]


def read_plan(path: str | Path) -> list[Step]:
    """The steps of the plan file at ``path`` (UTF-8, or UTF-16 with a byte-order mark)."""
    p = Path(path)
    if not p.is_file():
        raise PlanFormatError(f"{p}: plan file not found (give the planner's --json output or a SHOP plan file)")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise PlanFormatError(f"{p}: cannot read the plan file: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-16") if raw.startswith((b"\xff\xfe", b"\xfe\xff")) else raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise PlanFormatError(
            f"{p}: not a text file (byte {exc.start} is not UTF-8); give the planner's --json output "
            "or a SHOP plan file"
        ) from None
    return steps_from_text(text, str(p))
