"""``{% load verdict_table %}``: ``{% verdict_matrix rows as matrix %}`` turns a recipe's capability verdicts
(one ``RobotFeasibility`` per robot) into a robots x capabilities table. The columns are everything any
robot's reading of the recipe requires: what some robot misses first, then capabilities before component
types. Each cell says whether that robot has it, misses it, or was not asked for it. Presentation only:
the verdicts are the selectors'."""

from __future__ import annotations

from dataclasses import dataclass

from django import template

from roboearth_web.pages.templatetags.names import labels_for

register = template.Library()


@dataclass(frozen=True)
class Column:
    iri: str
    kind: str  # "capability" or "component"


@dataclass(frozen=True)
class Cell:
    state: str  # "has", "lacks", "na"


@dataclass(frozen=True)
class Matrix:
    columns: list[Column]
    rows: list[tuple[object, list[Cell]]]  # (the RobotFeasibility row, its cells)


_PLURAL = {"capability": "capabilities", "component": "components"}


def _required(report, kind: str) -> tuple[str, ...]:
    return tuple(getattr(report, f"required_{_PLURAL[kind]}", ()) or ())


def _missing(report, kind: str) -> tuple[str, ...]:
    return tuple(getattr(report, f"missing_{_PLURAL[kind]}", ()) or ())


@register.simple_tag(takes_context=True)
def verdict_matrix(context, rows) -> Matrix:
    columns: list[Column] = []
    seen: set[tuple[str, str]] = set()
    for kind in ("capability", "component"):
        for row in rows:
            for iri in (*_required(row.report, kind), *_missing(row.report, kind)):
                if (iri, kind) not in seen:
                    seen.add((iri, kind))
                    columns.append(Column(str(iri), kind))
    # what some robot misses first, so the table's left part shows why a robot cannot
    lacked = {(iri, kind) for row in rows for kind in _PLURAL for iri in _missing(row.report, kind)}
    columns.sort(key=lambda c: (c.iri, c.kind) not in lacked)
    table = []
    for row in rows:
        cells = []
        for column in columns:
            if column.iri in _missing(row.report, column.kind):
                cells.append(Cell("lacks"))
            elif column.iri in _required(row.report, column.kind):
                cells.append(Cell("has"))
            else:
                cells.append(Cell("na"))
        table.append((row, cells))
    # the names the table shows, looked up in one query (``{% iri_label %}`` then finds them)
    labels_for(context, [c.iri for c in columns] + [row.robot_iri for row in rows])
    return Matrix(columns, table)
