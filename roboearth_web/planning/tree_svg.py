"""The decomposition tree of a plan as an SVG picture, drawn on the server.

One row per node, indented by depth, with elbow lines from each node to its children: compound tasks
name their method and branch, actions carry their number as the plan counts them (internal operators,
``!!name``, are SHOP bookkeeping: dimmed, not numbered, and hidden by a switch). The picture is complete
without script; ``static/js/site.js`` lays the rows out again when a compound task is collapsed or the
internal operators are hidden (each node says its parent and depth in ``data-`` attributes).

No Django here: every text is escaped with ``html.escape``; the template tag marks the result safe."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from html import escape
from typing import Any

ROW = 24  # px per row
INDENT = 22  # px per level
CHAR = 7.6  # px per character of the monospace font at 12.5px (a generous estimate: nothing is cut)
PAD = 8


def is_internal(name: str) -> bool:
    return str(name).startswith("!!")


def action_numbers(steps: Sequence[Sequence[Any]]) -> dict[int, int]:
    """Step index in the plan -> action number (1-based), counting only the actions (not ``!!`` operators),
    as the plan's ``actions`` figure does."""
    numbers: dict[int, int] = {}
    count = 0
    for index, step in enumerate(steps):
        if step and not is_internal(str(step[0])):
            count += 1
            numbers[index] = count
    return numbers


@dataclass
class _Row:
    key: str
    parent: str
    depth: int
    kind: str  # "compound", "action", "internal"
    task: str
    detail: str
    name: str
    number: int | None = None


def _rows(tree: dict[str, Any], numbers: dict[int, int]) -> list[_Row]:
    rows: list[_Row] = []

    def walk(node: dict[str, Any], parent: str, depth: int) -> None:
        key = f"n{len(rows)}"
        task = [str(t) for t in node.get("task") or []]
        name = task[0] if task else "?"
        text = "(" + " ".join(task) + ")"
        if node.get("method") is not None or node.get("children"):
            method, branch = node.get("method"), node.get("branch")
            detail = f"method {method}" + (f", branch {branch}" if branch else "") if method else ""
            rows.append(_Row(key, parent, depth, "compound", text, detail, node_key(node)))
            for child in node.get("children") or []:
                walk(child, key, depth + 1)
            return
        step = node.get("step")
        if is_internal(name):
            rows.append(_Row(key, parent, depth, "internal", text, "internal operator", name))
        else:
            number = numbers.get(int(step)) if step is not None else None
            rows.append(_Row(key, parent, depth, "action", text, "", name, number))

    for root in tree.get("roots") or []:
        walk(root, "", 0)
    return rows


def tree_svg(
    tree: dict[str, Any] | None,
    steps: Sequence[Sequence[Any]] = (),
    *,
    highlight: Iterable[str] = (),
    label: str = "Decomposition tree of the chosen plan",
    dom_id: str = "plan-tree",
) -> str:
    """The SVG markup of ``tree`` (``{"roots": [...]}``, as the plan run stores it); ``steps``: the chosen
    plan's steps (for the action numbers); ``highlight``: node keys (``node_key``: ``method/branch`` or an
    operator's name) to mark (the compare page marks what one robot does and the other does not)."""
    if not tree or not tree.get("roots"):
        return ""
    marked = set(highlight)
    rows = _rows(tree, action_numbers(steps))
    index = {row.key: i for i, row in enumerate(rows)}
    badge = 26  # room for the action number before the task
    width = 0.0
    for row in rows:
        x = PAD + row.depth * INDENT + 14 + badge
        width = max(width, x + CHAR * (len(row.task) + 2 + len(row.detail)) + PAD)
    height = PAD * 2 + ROW * len(rows)
    out = [
        f'<svg class="plan-tree" id="{escape(dom_id)}" xmlns="http://www.w3.org/2000/svg" '
        f'width="{width:.0f}" height="{height}" viewBox="0 0 {width:.0f} {height}" '
        f'role="group" aria-label="{escape(label)}" data-row="{ROW}" data-indent="{INDENT}" data-pad="{PAD}">',
        f"<title>{escape(label)}</title>",
        '<g class="edges">',
    ]
    for i, row in enumerate(rows):
        if not row.parent:
            continue
        p = index[row.parent]
        px = PAD + rows[p].depth * INDENT + 5
        py = PAD + p * ROW + ROW / 2 + 6
        x = PAD + row.depth * INDENT
        y = PAD + i * ROW + ROW / 2
        out.append(f'<path class="edge" data-node="{row.key}" d="M{px} {py:.0f} V{y:.0f} H{x}"/>')
    out.append("</g>")
    for i, row in enumerate(rows):
        x = PAD + row.depth * INDENT
        y = PAD + i * ROW
        classes = ["node", row.kind] + (["differs"] if row.name in marked else [])
        attrs = (
            f'class="{" ".join(classes)}" data-node="{row.key}" data-parent="{row.parent}" '
            f'data-depth="{row.depth}" transform="translate({x} {y})"'
        )
        title = row.task + (f": {row.detail}" if row.detail else "")
        if row.kind == "action" and row.number is not None:
            title = f"action {row.number}: {title}"
        if row.name in marked:
            title += " (only this robot does this)"
        if row.kind == "compound":
            attrs += ' tabindex="0" role="button" aria-expanded="true"'
        out.append(f"<g {attrs}><title>{escape(title)}</title>")
        if row.kind == "compound":
            out.append('<rect class="toggle" x="0" y="5" width="11" height="11" rx="2"/>')
            out.append('<path class="toggle-mark" d="M2.5 10.5 H8.5 M5.5 7.5 V13.5"/>')
        elif row.kind == "action":
            out.append('<circle class="dot" cx="5" cy="10.5" r="3.5"/>')
        else:
            out.append('<circle class="dot" cx="5" cy="10.5" r="2.5"/>')
        tx = 14
        if row.kind == "action" and row.number is not None:
            out.append(f'<rect class="badge" x="{tx}" y="3" width="{badge - 4}" height="16" rx="8"/>')
            out.append(f'<text class="number" x="{tx + (badge - 4) / 2:.0f}" y="15">{row.number}</text>')
        tx += badge
        out.append(f'<text class="task" x="{tx}" y="15">{escape(row.task)}')
        if row.detail:
            out.append(f'<tspan class="detail" dx="{CHAR:.0f}">{escape(row.detail)}</tspan>')
        out.append("</text></g>")
    out.append("</svg>")
    return "".join(out)


def node_key(node: dict[str, Any]) -> str:
    """What a node is, for comparing decompositions: ``method/branch`` for a compound task, the
    operator's name for an action."""
    task = node.get("task") or ["?"]
    if node.get("method") is not None or node.get("children"):
        return f"{node.get('method') or task[0]}/{node.get('branch') or ''}"
    return str(task[0])


def tree_names(tree: dict[str, Any] | None) -> set[str]:
    """The key (``node_key``) of every node in ``tree`` (for comparing two robots' decompositions)."""
    found: set[str] = set()

    def walk(node: dict[str, Any]) -> None:
        found.add(node_key(node))
        for child in node.get("children") or []:
            walk(child)

    for root in (tree or {}).get("roots") or []:
        walk(root)
    return found


def tree_list_html(tree: dict[str, Any] | None, steps: Sequence[Sequence[Any]] = ()) -> str:
    """The same tree as nested lists (the text alternative beside the picture), built here in one pass:
    a recursive template include costs a template render per node."""
    if not tree or not tree.get("roots"):
        return ""
    rows = _rows(tree, action_numbers(steps))
    out: list[str] = ['<ul class="tree">']
    depth = 0
    for i, row in enumerate(rows):
        while depth > row.depth:
            out.append("</ul></li>")
            depth -= 1
        cls = ' class="muted"' if row.kind == "internal" else ""
        number = f'<span class="muted">action {row.number}</span> ' if row.number is not None else ""
        detail = f' <span class="muted">{escape(row.detail)}</span>' if row.detail else ""
        out.append(f"<li{cls}>{number}<code>{escape(row.task)}</code>{detail}")
        has_children = i + 1 < len(rows) and rows[i + 1].depth > row.depth
        if has_children:
            out.append("<ul>")
            depth += 1
        else:
            out.append("</li>")
    while depth > 0:
        out.append("</ul></li>")
        depth -= 1
    out.append("</ul>")
    return "".join(out)
