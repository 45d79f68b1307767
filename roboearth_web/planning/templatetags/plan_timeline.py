"""``{% load plan_timeline %}``: ``plan|timeline`` lays out a plan's expected step times and door windows
(the planner's ``times`` and ``doors``, planner/deliberation/timing.py) for ``planning/_timeline.html``, a
server-rendered SVG bar chart: one bar per action from its expected start to its end, one per door
opening from the press to the end of its window. Geometry only; the template writes the markup."""

from __future__ import annotations

import math
from typing import Any

from django import template

register = template.Library()

LABEL = 330  # px of the SVG given to the step labels
CHART = 640  # px of the time axis
ROW = 18  # px per row


def _tick_step(span: float) -> float:
    for step in (5, 10, 15, 20, 30, 60, 120, 300, 600, 1200, 3600):
        if span / step <= 10:
            return float(step)
    return float(math.ceil(span / 10))


def chosen_plan(run: Any) -> dict[str, Any] | None:
    plans, chosen = getattr(run, "plans", None), getattr(run, "chosen", None)
    if not isinstance(plans, list) or not isinstance(chosen, int) or not 0 <= chosen < len(plans):
        return None
    plan = plans[chosen]
    return plan if isinstance(plan, dict) else None


@register.filter
def timeline(run_or_plan: Any) -> dict[str, Any] | None:
    """The chart of a run's chosen plan (or of a plan of a run's result), or None when it has no times
    (planned without time)."""
    plan = run_or_plan if isinstance(run_or_plan, dict) else chosen_plan(run_or_plan)
    if plan is None:
        return None
    steps, times = plan.get("steps") or [], plan.get("times") or []
    if not times or len(times) != len(steps):
        return None
    doors = [d for d in plan.get("doors") or [] if isinstance(d, dict)]
    duration = float(plan.get("duration") or times[-1][1])
    span = max([duration, *(float(d.get("open_until", 0)) for d in doors), 1e-9])

    def x(t: float) -> float:
        return round(LABEL + CHART * max(0.0, min(t, span)) / span, 1)

    rows, number = [], 0
    for step, (start, end) in zip(steps, times):
        if str(step[0]).startswith("!!"):
            continue  # bookkeeping: no time, no bar
        number += 1
        y = ROW * len(rows)
        rows.append(
            {
                "number": number,
                "text": "(" + " ".join(str(s) for s in step) + ")",
                "operator": str(step[0]),
                "start": start,
                "end": end,
                "x": x(start),
                "w": max(1.0, round(x(end) - x(start), 1)),
                "y": y,
                "text_y": y + ROW - 5,
                "kind": "drive" if str(step[0]) == "!move-to" else "arm",
            }
        )
    windows = []
    for d in doors:
        y = ROW * (len(rows) + len(windows)) + ROW // 2
        start, end = float(d.get("pressed_at", 0)), float(d.get("open_until", 0))
        windows.append(
            {
                "door": d.get("door", ""),
                "button": d.get("button", ""),
                "start": start,
                "end": end,
                "window": d.get("window"),
                "x": x(start),
                "w": max(1.0, round(x(end) - x(start), 1)),
                "y": y,
                "text_y": y + ROW - 5,
            }
        )
    body = ROW * len(rows) + (ROW * len(windows) + ROW // 2 if windows else 0)
    step = _tick_step(span)
    ticks = [{"t": int(k * step), "x": x(k * step)} for k in range(int(span // step) + 1)]
    return {
        "duration": duration,
        "rows": rows,
        "windows": windows,
        "ticks": ticks,
        "width": LABEL + CHART + 20,
        "height": body + 24,
        "axis_y": body + 4,
        "tick_label_y": body + 18,
        "label_width": LABEL,
        "chart_end": LABEL + CHART,
    }
