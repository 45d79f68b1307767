"""``{% load plan_tree %}``: ``{% plan_tree run %}`` draws the chosen plan's decomposition tree as SVG
(``roboearth_web/planning/tree_svg.py``); ``highlight`` names the tasks and operators to mark."""

from __future__ import annotations

from django import template
from django.utils.safestring import mark_safe

from roboearth_web.planning.tree_svg import action_numbers, is_internal, tree_list_html, tree_svg

register = template.Library()


def chosen_steps(run) -> list:
    plans, chosen = run.plans, run.chosen
    if not plans or chosen is None or not 0 <= int(chosen) < len(plans):
        return []
    return plans[int(chosen)].get("steps") or []


@register.simple_tag
def plan_tree(run, highlight=(), number=None):
    """``number``: the n-th tree on a page (the compare page) gets the id ``tree-n``, else ``plan-tree``."""
    tree = (run.result or {}).get("tree")
    dom_id = f"tree-{number}" if number is not None else "plan-tree"
    return mark_safe(  # noqa: S308 - tree_svg escapes every text it writes
        tree_svg(tree, chosen_steps(run), highlight=highlight or (), dom_id=dom_id)
    )


@register.filter
def numbered_steps(plan) -> list[dict]:
    """A plan's steps with their action numbers as the plan counts them (``None`` for the internal
    ``!!`` operators, which are bookkeeping): ``{"step", "text", "number", "internal"}``."""
    steps = (plan or {}).get("steps") or []
    numbers = action_numbers(steps)
    return [
        {
            "step": step,
            "text": "(" + " ".join(str(s) for s in step) + ")",
            "number": numbers.get(k),
            "internal": bool(step) and is_internal(str(step[0])),
        }
        for k, step in enumerate(steps)
    ]


@register.simple_tag
def plan_tree_list(run):
    """The chosen plan's tree as nested lists (the picture's text alternative)."""
    return mark_safe(tree_list_html((run.result or {}).get("tree"), chosen_steps(run)))  # noqa: S308 - escaped
