"""A semantic map with ``n`` more static boxes: the worlds of the scale series (``bench/simulate.py``)
and of the tests that pin that a step's cost does not grow with the number of static bodies.

The boxes (0.3 m cubes, 0.5 m apart, 26 to a row) stand in a field that starts 0.3 m south of the map's
southernmost object and runs south, beside the rooms: near enough that the broad phase sees them, out of
the paper plans' way."""

from __future__ import annotations

import dataclasses

from .geometry import Pose
from .semantic_map import MapObject, SemanticMap

BOX = 0.3  # m, edge
SPACING = 0.5  # m, centre to centre
PER_ROW = 26


def with_boxes(semantic_map: SemanticMap, n: int) -> SemanticMap:
    """``semantic_map`` plus ``n`` static boxes named ``clutter0`` .. ``clutter{n-1}``."""
    objects = dict(semantic_map.objects)
    placed = [o for o in objects.values() if o.pose is not None and o.size is not None]
    south = min((o.pose.position[1] - o.size[1] / 2 for o in placed if o.pose and o.size), default=0.0)
    west = min((o.pose.position[0] - o.size[0] / 2 for o in placed if o.pose and o.size), default=0.0)
    for k in range(n):
        row, column = divmod(k, PER_ROW)
        name = f"clutter{k}"
        position = (west + BOX / 2 + SPACING * column, south - 0.3 - BOX / 2 - SPACING * row, BOX / 2)
        objects[name] = MapObject(name, f"urn:simulator:clutter:{k}", ("Box",), Pose(position), (BOX, BOX, BOX))
    return dataclasses.replace(semantic_map, objects=objects, source=f"{semantic_map.source} + {n} boxes")
