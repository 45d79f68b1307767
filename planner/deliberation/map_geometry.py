"""A real KnowRob semantic map made plannable: the topological facts the HTN annotations read, derived
from the map's geometry (poses and sizes) where the map does not state them.

Real maps (KnowRob's ``ias_semantic_map.owl``, RoboEarth's hospital rooms) give objects, their poses
(``knowrob:SemanticMapPerception`` ``eventOccursAt`` a ``RotationMatrix3D``, translation m03/m13/m23) and
sizes (``depthOfObject`` along the object's x axis, the side its doors are on; ``widthOfObject`` along y;
``heightOfObject`` along z, as KnowRob's maps use them), but no regions, adjacency, reach or symbolic
poses. This module computes them in the project's own map vocabulary (fixtures/README.md), so the
shipped annotations interpret them unchanged:

- a ``core:Region`` in front of each piece of furniture (the free floor nearest its front, else another
  side), ``core:inReachOf`` it; regions that fall together are merged (one region in reach of a stack of
  cupboards); two regions on either side of each door of the map with ``core:DoorPassage`` individuals;
- ``core:adjacentTo`` from the free space: the floor is a grid, obstacles grown by the robot's radius;
  a multi-source breadth-first search from every region finds the regions whose free-space cells touch
  (a Voronoi neighbourhood, linear in the cells), and the shortest of those edges that connect them all
  (a minimum spanning tree) become the adjacency, so the planner sees one way between two regions;
- ``knowrob:on-Physical`` (and ``knowrob:in-ContGeneric`` for an object inside a container, which then
  also rests ``on-Physical`` it) for small objects, from boxes;
- ``core:SymbolicPose`` individuals: ``<object>-pose`` ``core:inCenterOf`` each small object, and
  ``<furniture>-top`` ``core:onTopOf`` each free furniture top an arm can reach;
- the start region: ``core:robotStartRegion`` from the ``start`` parameter, else a ``start-region`` on the
  free floor nearest the map's centre (with a warning).

What the map (or a saved overlay of it) states is kept: derived facts only fill what is missing. A map
with its own ``core:Region`` individuals (the paper's world, a map whose derived facts were saved to its
overlay) keeps its places entirely: no region, adjacency, reach or furniture top is derived, only the
supports and centre poses of objects that lack them. A derived door without ``core:doorState`` is
assumed open (a warning says so; correct it in the overlay). Problems of the geometry
(zero-thickness walls, no floor, objects without size or pose) are named warnings, not failures; a map
with no pose at all is one :class:`MapGeometryError`. Cost: the grid is capped at ``MAX_CELLS`` cells,
every other step is linear in the objects (spatial hashing) but the spanning tree (n log n).
"""

from __future__ import annotations

import argparse
import heapq
import json
import math
import sys
from collections import defaultdict
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from rdflib import Graph, Literal, URIRef
from rdflib.graph import ReadOnlyGraphAggregate
from rdflib.namespace import OWL, RDF, RDFS, XSD
from rdflib.term import Node

from planner.owl.names import local_name, symbol

from .errors import DeliberationError, MapGeometryError, ParameterError, UnknownIdentifierError
from .knowledge import Knowledge
from .namespaces import CORE, KNOWROB, expand
from .sources import GraphCache, sources_from_paths
from .world_state import Pose, map_members, map_poses

ROBOT_RADIUS = 0.30  # m: obstacles grow by this much on the grid
STANDOFF = 0.45  # m: a region's distance from the face of what it is in front of
DOOR_STANDOFF = 0.60  # m: a door region's distance from the door leaf
MERGE_RADIUS = 0.35  # m: regions closer than this become one
MIN_WALL = 0.10  # m: the thickness given to a zero-thickness wall
SMALL = 0.50  # m: an object no larger than this in every dimension can be picked up
OBSTACLE_BELOW = 1.0  # m: furniture whose bottom is lower than this blocks the base
MAX_TOP = 1.60  # m: a furniture top higher than this gets no symbolic pose (out of an arm's reach)
SUPPORT_TOLERANCE = 0.05  # m: gap between an object's bottom and a top it stands on
POINT_ABOVE = 0.35  # m: an object without size stands on a top at most this far below its pose
MIN_RESOLUTION = 0.10  # m: grid cell
MAX_CELLS = 150_000  # the grid's cells at most: coarser cells for larger maps
NO_FLOOR_MARGIN = 1.0  # m: the objects' bounding box grows by this when the map has no floor or walls

START_PROPERTIES = (str(CORE.robotStartRegion), str(KNOWROB.robotStartRegion))
START_PARAM = "core:robotStartRegion"  # the start region among the task parameters (``--start``)
DERIVED_COMMENT = "derived from the map's geometry (planner.deliberation.map_geometry)"

_ROOM_WORDS = ("Room", "Floor", "Kitchen", "Area", "Corridor", "Level", "Building", "Street", "City")
_FIXTURE_WORDS = ("Handle", "Knob", "Button", "Hinge", "Joint", "Switch")


@dataclass(frozen=True)
class MapWarning:
    """A problem of the map's geometry that derivation worked around; ``code`` names the kind
    (``zero-thickness-wall``, ``no-floor``, ``no-size``, ``no-pose``, ``no-free-space``, ``unreachable``,
    ``door-state-assumed``, ``start-assumed``), ``subject`` the IRI it is about."""

    code: str
    subject: str
    message: str

    def text(self) -> str:
        return f"[{self.code}] {local_name(self.subject)}: {self.message}"

    def to_dict(self) -> dict[str, str]:
        return {"code": self.code, "subject": self.subject, "message": self.message}


@dataclass
class _Box:
    """An object of the map as an upright box: centre, yaw (cos, sin), half extents along its own x
    (depth), y (width) and z (height); ``sized`` is False for an object without sizes (a point)."""

    node: URIRef
    kind: str  # furniture, small, wall, room, door, fixture
    x: float
    y: float
    z: float
    c: float
    s: float
    hx: float
    hy: float
    hz: float
    sized: bool

    @property
    def bottom(self) -> float:
        return self.z - self.hz

    @property
    def top(self) -> float:
        return self.z + self.hz

    def local(self, px: float, py: float) -> tuple[float, float]:
        dx, dy = px - self.x, py - self.y
        return self.c * dx + self.s * dy, -self.s * dx + self.c * dy

    def contains_xy(self, px: float, py: float, grow: float = 0.0) -> bool:
        lx, ly = self.local(px, py)
        return abs(lx) <= self.hx + grow and abs(ly) <= self.hy + grow

    def aabb(self, grow: float = 0.0) -> tuple[float, float, float, float]:
        ex = abs(self.c) * self.hx + abs(self.s) * self.hy + grow
        ey = abs(self.s) * self.hx + abs(self.c) * self.hy + grow
        return self.x - ex, self.y - ey, self.x + ex, self.y + ey

    def world(self, lx: float, ly: float) -> tuple[float, float]:
        return self.x + self.c * lx - self.s * ly, self.y + self.s * lx + self.c * ly


@dataclass
class DerivedRegion:
    name: str
    iri: URIRef
    x: float
    y: float
    yaw: float
    in_reach_of: list[URIRef] = field(default_factory=list)
    why: str = ""


@dataclass
class MapDerivation:
    """The facts derived for one map: ``graph`` holds exactly the derived triples (Turtle for an
    overlay), the other fields say the same for people."""

    environment: URIRef
    graph: Graph
    warnings: tuple[MapWarning, ...]
    kept: tuple[str, ...]
    regions: tuple[DerivedRegion, ...]
    adjacency: tuple[tuple[str, str], ...]
    passages: tuple[tuple[str, str, str], ...]
    supports: tuple[tuple[str, str, str], ...]  # (object, relation, support)
    poses: tuple[tuple[str, str, str, tuple[float, float, float]], ...]  # (pose, relation, of, xyz)
    start: str | None
    start_why: str

    @property
    def empty(self) -> bool:
        return len(self.graph) == 0

    def to_turtle(self) -> str:
        return self.graph.serialize(format="turtle")

    def to_dict(self) -> dict[str, Any]:
        return {
            "environment": str(self.environment),
            "triples": len(self.graph),
            "start": self.start,
            "start_why": self.start_why,
            "regions": [
                {
                    "name": r.name,
                    "iri": str(r.iri),
                    "x": round(r.x, 3),
                    "y": round(r.y, 3),
                    "yaw": round(r.yaw, 4),
                    "in_reach_of": [str(t) for t in r.in_reach_of],
                }
                for r in self.regions
            ],
            "adjacency": [list(e) for e in self.adjacency],
            "passages": [list(p) for p in self.passages],
            "supports": [list(s) for s in self.supports],
            "poses": [[p, rel, of, list(xyz)] for p, rel, of, xyz in self.poses],
            "kept": list(self.kept),
            "warnings": [w.to_dict() for w in self.warnings],
        }

    def to_text(self) -> str:
        name = local_name(self.environment)
        lines = [
            f"derived facts for {name} <{self.environment}>: {len(self.regions)} regions, "
            f"{len(self.adjacency)} adjacencies, {len(self.passages)} door passages, "
            f"{len(self.supports)} supports, {len(self.poses)} symbolic poses ({len(self.graph)} triples)"
        ]
        if self.start:
            lines.append(f"start: {self.start} ({self.start_why})")
        if self.regions:
            lines.append("regions (base pose x, y, yaw in degrees; in reach of):")
            for r in self.regions:
                reach = ", ".join(local_name(t) for t in r.in_reach_of) or "-"
                lines.append(f"  {r.name} ({r.x:.2f}, {r.y:.2f}, {math.degrees(r.yaw):.0f}): {reach}")
        if self.adjacency:
            lines.append("adjacency (core:adjacentTo, both ways):")
            lines += [f"  {a} -- {b}" for a, b in self.adjacency]
        if self.passages:
            lines.append("door passages (core:DoorPassage: from, to, through door):")
            lines += [f"  {p}: {a} -> {b}" for p, a, b in self.passages]
        if self.supports:
            lines.append("supports:")
            lines += [f"  {o} {rel} {s}" for o, rel, s in self.supports]
        if self.poses:
            lines.append("symbolic poses:")
            lines += [f"  {p} {rel} {of} ({x:.2f}, {y:.2f}, {z:.2f})" for p, rel, of, (x, y, z) in self.poses]
        if self.kept:
            lines.append("kept from the map:")
            lines += [f"  {k}" for k in self.kept]
        if self.warnings:
            lines.append(f"warnings ({len(self.warnings)}):")
            lines += [f"  {w.text()}" for w in self.warnings]
        if self.empty:
            lines.append("nothing to derive: the map states every fact the planner needs")
        return "\n".join(lines) + "\n"


# ---------------------------------------------------------------------------------------- reading


def _type_names(kb: Knowledge, node: Node) -> list[str]:
    return [local_name(t) for t in kb.types(node) if isinstance(t, URIRef)]


def _kind(kb: Knowledge, node: Node) -> str:
    if kb.is_instance(node, CORE.Region) or kb.is_instance(node, CORE.SymbolicPose):
        return "place"
    if kb.is_instance(node, CORE.DoorPassage):
        return "place"
    names = _type_names(kb, node)
    if any("Wall" in n for n in names):
        return "wall"
    if any(w in n for n in names for w in _FIXTURE_WORDS):
        return "fixture"
    if kb.is_instance(node, CORE.Area) or any(w in n for n in names for w in _ROOM_WORDS):
        return "room"
    if any(n == "Door" or n.endswith("Door") for n in names):
        return "door"
    return "object"


def _size(kb: Knowledge, node: Node) -> tuple[float | None, float | None, float | None]:
    out: list[float | None] = []
    for prop in (KNOWROB.depthOfObject, KNOWROB.widthOfObject, KNOWROB.heightOfObject):
        v = kb.graph.value(node, prop)
        number: float | None = None
        if isinstance(v, Literal):
            try:
                number = float(str(v))
            except ValueError:
                number = None
            if number is not None and (not math.isfinite(number) or number < 0):
                number = None
        out.append(number)
    return out[0], out[1], out[2]


def _yaw(pose: Pose) -> tuple[float, float]:
    _, _, _, qx, qy, qz, qw = pose
    yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
    return math.cos(yaw), math.sin(yaw)


# ---------------------------------------------------------------------------------------- the grid


class _Grid:
    """Free floor cells: inside the floor, outside every obstacle grown by the robot's radius."""

    def __init__(self, x0: float, y0: float, x1: float, y1: float) -> None:
        area = max((x1 - x0) * (y1 - y0), 1e-6)
        self.res = max(MIN_RESOLUTION, math.sqrt(area / MAX_CELLS))
        self.x0, self.y0 = x0, y0
        self.nx = max(1, math.ceil((x1 - x0) / self.res))
        self.ny = max(1, math.ceil((y1 - y0) / self.res))
        self.free = bytearray(self.nx * self.ny)  # 0 blocked, 1 free

    def cell(self, x: float, y: float) -> int | None:
        i = math.floor((x - self.x0) / self.res)
        j = math.floor((y - self.y0) / self.res)
        if 0 <= i < self.nx and 0 <= j < self.ny:
            return j * self.nx + i
        return None

    def centre(self, k: int) -> tuple[float, float]:
        return self.x0 + (k % self.nx + 0.5) * self.res, self.y0 + (k // self.nx + 0.5) * self.res

    def _cells_of(self, box: _Box, grow: float) -> Iterator[int]:
        ax, ay, bx, by = box.aabb(grow)
        i0 = max(0, math.floor((ax - self.x0) / self.res))
        i1 = min(self.nx - 1, math.floor((bx - self.x0) / self.res))
        j0 = max(0, math.floor((ay - self.y0) / self.res))
        j1 = min(self.ny - 1, math.floor((by - self.y0) / self.res))
        for j in range(j0, j1 + 1):
            cy = self.y0 + (j + 0.5) * self.res
            for i in range(i0, i1 + 1):
                if box.contains_xy(self.x0 + (i + 0.5) * self.res, cy, grow):  # the cell's centre
                    yield j * self.nx + i

    def mark(self, box: _Box, value: int, grow: float) -> None:
        for k in self._cells_of(box, grow):
            self.free[k] = value

    def is_free(self, x: float, y: float) -> bool:
        k = self.cell(x, y)
        return k is not None and self.free[k] == 1

    def neighbours(self, k: int) -> Iterator[int]:
        i, j = k % self.nx, k // self.nx
        if i > 0:
            yield k - 1
        if i < self.nx - 1:
            yield k + 1
        if j > 0:
            yield k - self.nx
        if j < self.ny - 1:
            yield k + self.nx


def _spatial_hash(boxes: Iterable[_Box], cell: float) -> dict[tuple[int, int], list[_Box]]:
    table: dict[tuple[int, int], list[_Box]] = defaultdict(list)
    for b in boxes:
        ax, ay, bx, by = b.aabb()
        for i in range(math.floor(ax / cell), math.floor(bx / cell) + 1):
            for j in range(math.floor(ay / cell), math.floor(by / cell) + 1):
                table[(i, j)].append(b)
    return table


# ---------------------------------------------------------------------------------------- deriving


class _Emitter:
    """The derived triples, with fresh IRIs in the map's namespace that clash with no existing symbol."""

    def __init__(self, kb: Knowledge, environment: URIRef, taken: set[str], namespace: str | None) -> None:
        self.kb = kb
        self.env = environment
        text = str(environment)
        self.ns = namespace or (text.rsplit("#", 1)[0] + "#" if "#" in text else text.rsplit("/", 1)[0] + "/")
        self.g = Graph()
        self.g.bind("core", CORE)
        self.g.bind("knowrob", KNOWROB)
        self.g.bind("map", self.ns)
        self.taken = taken

    def fresh(self, name: str) -> URIRef:
        base, n = name, 2
        while name.lower() in self.taken:
            name = f"{base}-{n}"
            n += 1
        self.taken.add(name.lower())
        return URIRef(self.ns + name)

    def individual(self, iri: URIRef, cls: URIRef) -> None:
        self.g.add((iri, RDF.type, OWL.NamedIndividual))
        self.g.add((iri, RDF.type, cls))
        self.g.add((iri, KNOWROB.describedInMap, self.env))
        self.g.add((iri, RDFS.comment, Literal(DERIVED_COMMENT)))

    def pose(self, iri: URIRef, x: float, y: float, z: float, yaw: float) -> None:
        """A pose the way the project's map writes one: a perception and its rotation matrix."""
        perception = URIRef(str(iri) + "-perception")
        matrix = URIRef(str(iri) + "-rotation-matrix")
        self.g.add((perception, RDF.type, KNOWROB.SemanticMapPerception))
        self.g.add((perception, KNOWROB.objectActedOn, iri))
        self.g.add((perception, KNOWROB.eventOccursAt, matrix))
        self.g.add((matrix, RDF.type, KNOWROB.RotationMatrix3D))
        c, s = math.cos(yaw), math.sin(yaw)
        rows = ((c, -s, 0.0, x), (s, c, 0.0, y), (0.0, 0.0, 1.0, z), (0.0, 0.0, 0.0, 1.0))
        for i, row in enumerate(rows):
            for j, v in enumerate(row):
                value = round(v, 6) + 0.0  # no "-0.0"
                self.g.add((matrix, KNOWROB[f"m{i}{j}"], Literal(value, datatype=XSD.double)))

    def add(self, s: Node, p: URIRef, o: Node) -> None:
        self.g.add((s, p, o))


FARTHER = (0.0, 0.25, 0.5)  # m: a region also tried this much farther out (a wall cupboard above a counter)


def _face_candidates(b: _Box, standoff: float) -> list[tuple[float, float, float, str]]:
    """Base poses in front of each side of ``b``: the front (its +x, where KnowRob's maps put the doors)
    first, then its sides and its back, each also a little farther out; each (x, y, yaw facing the box,
    side)."""
    out = []
    for lx, ly, side in ((1.0, 0.0, "front"), (0.0, 1.0, "left side"), (0.0, -1.0, "right side"), (-1.0, 0.0, "back")):
        for extra in FARTHER:
            d = (b.hx if lx else b.hy) + standoff + extra
            x, y = b.world(lx * d, ly * d)
            out.append((x, y, math.atan2(b.y - y, b.x - x), side))
    return out


def derive_map_facts(
    kb: Knowledge, environment: URIRef, start: str | None = None, *, namespace: str | None = None
) -> MapDerivation:
    """The facts ``environment`` lacks for planning, derived from its geometry (see the module's text);
    ``start`` names the start region (a region's or a map object's IRI or local name) when the map
    names none; new individuals (regions, poses, passages) get IRIs in ``namespace`` (default: the
    map's own; an overlay's when the facts are saved to one)."""
    g = kb.graph
    members = [m for m in map_members(kb, environment) if isinstance(m, URIRef)]
    warnings: list[MapWarning] = []
    kept: list[str] = []
    taken = {symbol(m) for m in members}
    em = _Emitter(kb, environment, taken, namespace)
    stated_regions = [m for m in members if kb.is_instance(m, CORE.Region)]
    stated_start = g.value(environment, CORE.robotStartRegion)
    poses = map_poses(kb, set(members))

    def result(
        regions: list[DerivedRegion],
        adjacency: list[tuple[str, str]],
        passages: list[tuple[str, str, str]],
        start_name: str | None,
        start_why: str,
    ) -> MapDerivation:
        return MapDerivation(
            environment,
            em.g,
            tuple(warnings),
            tuple(kept),
            tuple(regions),
            tuple(adjacency),
            tuple(passages),
            tuple(supports),
            tuple(pose_lines),
            start_name,
            start_why,
        )

    supports: list[tuple[str, str, str]] = []
    pose_lines: list[tuple[str, str, str, tuple[float, float, float]]] = []
    if not members:
        return result([], [], [], None, "")

    # -- the objects as boxes
    boxes: list[_Box] = []
    for m in sorted(members, key=str):
        kind = _kind(kb, m)
        if kind == "place":
            continue
        pose = poses.get(m)
        depth, width, height = _size(kb, m)
        if pose is None:
            if kind not in ("room",) or depth is not None:
                warnings.append(
                    MapWarning("no-pose", str(m), "no pose (SemanticMapPerception): left out of the geometry")
                )
            continue
        cos_yaw, sin_yaw = _yaw(pose)
        sized = depth is not None and width is not None and height is not None
        hx, hy, hz = ((depth or 0.0) / 2, (width or 0.0) / 2, (height or 0.0) / 2)
        if kind == "object":
            kind = "small" if (not sized or max(hx, hy, hz) * 2 <= SMALL) else "furniture"
        if not sized and kind != "room":
            missing = [
                n
                for n, v in (("depthOfObject", depth), ("widthOfObject", width), ("heightOfObject", height))
                if v is None
            ]
            warnings.append(MapWarning("no-size", str(m), f"no {', '.join(missing)}: treated as a point at its pose"))
        if kind == "wall" and sized and min(hx, hy) * 2 < MIN_WALL:
            thin = "depthOfObject" if hx <= hy else "widthOfObject"
            warnings.append(
                MapWarning(
                    "zero-thickness-wall",
                    str(m),
                    f"{thin} {min(hx, hy) * 2:g} m: treated as {MIN_WALL:g} m thick",
                )
            )
            if hx <= hy:
                hx = MIN_WALL / 2
            else:
                hy = MIN_WALL / 2
        boxes.append(_Box(m, kind, pose[0], pose[1], pose[2], cos_yaw, sin_yaw, hx, hy, hz, sized))

    furniture = [b for b in boxes if b.kind == "furniture"]
    small = [b for b in boxes if b.kind == "small"]
    has_topology = bool(stated_regions)
    if not has_topology and not any(b.kind in ("furniture", "small", "door") for b in boxes):
        described = ", ".join(local_name(m) for m in sorted(members, key=str)[:8])
        raise MapGeometryError(
            f"environment {environment} cannot be planned in: it states no topology (no core:Region) and "
            f"none of its {len(members)} objects ({described}{' ...' if len(members) > 8 else ''}) has a pose "
            f"(a knowrob:SemanticMapPerception objectActedOn it, eventOccursAt a knowrob:RotationMatrix3D with "
            f"m03/m13/m23) to derive regions from; add poses and sizes (widthOfObject, depthOfObject, "
            f"heightOfObject), or state the regions (core:Region, core:adjacentTo, core:inReachOf)"
        )

    # -- supports: on-Physical / in-ContGeneric for small objects that have neither
    supported_by: dict[URIRef, _Box] = {}
    table = _spatial_hash([b for b in boxes if b.kind in ("furniture", "small") and b.sized], 1.0)
    for o in small:
        if (o.node, KNOWROB["on-Physical"], None) in g or (o.node, KNOWROB["in-ContGeneric"], None) in g:
            stated = g.value(o.node, KNOWROB["on-Physical"]) or g.value(o.node, KNOWROB["in-ContGeneric"])
            if isinstance(stated, URIRef):
                for b in boxes:
                    if b.node == stated:
                        supported_by[o.node] = b
            kept.append(f"{symbol(o.node)}: its own on-Physical / in-ContGeneric")
            continue
        best: tuple[float, _Box, str] | None = None
        for s in table.get((math.floor(o.x), math.floor(o.y)), ()):
            if s is o or not s.contains_xy(o.x, o.y, 0.02):
                continue
            if s.hx * s.hy * s.hz <= o.hx * o.hy * o.hz:
                continue
            if s.bottom - 0.01 <= o.z <= s.top + 0.01:
                rel = "in-ContGeneric"
            elif (o.sized and abs(o.bottom - s.top) <= SUPPORT_TOLERANCE) or (
                not o.sized and s.top - 0.01 <= o.z <= s.top + POINT_ABOVE
            ):
                rel = "on-Physical"
            else:
                continue
            key = -s.top if rel == "on-Physical" else -(1.0 / max(s.hx * s.hy * s.hz, 1e-9))
            if (
                best is None
                or (rel == "in-ContGeneric" and best[2] == "on-Physical")
                or (rel == best[2] and key < best[0])
            ):
                best = (key, s, rel)
        if best is None:
            continue
        _, s, rel = best
        supported_by[o.node] = s
        em.add(o.node, KNOWROB["on-Physical"], s.node)
        supports.append((symbol(o.node), "on-Physical", symbol(s.node)))
        if rel == "in-ContGeneric":  # inside it: it also rests on it (one of its shelves)
            em.add(o.node, KNOWROB["in-ContGeneric"], s.node)
            supports.append((symbol(o.node), "in-ContGeneric", symbol(s.node)))

    # -- symbolic poses: in the centre of each small object, on top of each free furniture top
    centred = {o for p, o in g.subject_objects(CORE.inCenterOf)}
    topped = {o for p, o in g.subject_objects(CORE.onTopOf)}
    for o in small:
        if o.node in centred:
            kept.append(f"{symbol(o.node)}: its own core:inCenterOf pose")
            continue
        p = em.fresh(f"{local_name(o.node)}-pose")
        em.individual(p, CORE.SymbolicPose)
        em.add(p, CORE.inCenterOf, o.node)
        em.pose(p, o.x, o.y, o.z, math.atan2(o.s, o.c))
        pose_lines.append((symbol(p), "inCenterOf", symbol(o.node), (o.x, o.y, o.z)))
    covering = _spatial_hash(furniture, 1.0)
    for f in furniture if not has_topology else ():  # a map with its own places keeps them
        if f.node in topped:
            kept.append(f"{symbol(f.node)}: its own core:onTopOf pose")
            continue
        if f.top > MAX_TOP:
            continue
        ax, ay, bx, by = f.aabb()
        near = {
            id(u): u
            for i in range(math.floor(ax), math.floor(bx) + 1)
            for j in range(math.floor(ay), math.floor(by) + 1)
            for u in covering.get((i, j), ())
        }
        covered = any(
            u is not f and abs(u.bottom - f.top) <= SUPPORT_TOLERANCE and f.contains_xy(u.x, u.y) for u in near.values()
        )
        if covered:
            continue
        p = em.fresh(f"{local_name(f.node)}-top")
        em.individual(p, CORE.SymbolicPose)
        em.add(p, CORE.onTopOf, f.node)
        em.pose(p, f.x, f.y, f.top, math.atan2(f.s, f.c))
        pose_lines.append((symbol(p), "onTopOf", symbol(f.node), (f.x, f.y, f.top)))

    if has_topology:
        warnings[:] = [w for w in warnings if w.code != "zero-thickness-wall"]  # walls matter for free space only
        kept.append(
            f"the map's own topology: {len(stated_regions)} core:Region individuals "
            "(no regions, adjacency or reach derived)"
        )
        start_name, start_why, emit = _stated_start(environment, stated_start, start, stated_regions, kept)
        if emit is not None:
            em.add(environment, CORE.robotStartRegion, emit)
        return result([], [], [], start_name, start_why)

    # -- the floor and the obstacles
    regions, adjacency, passages, start_name, start_why = _topology(
        kb, environment, boxes, furniture, small, supported_by, em, warnings, start
    )
    if stated_start is not None:
        kept.append(f"the map's own start region: {symbol(stated_start)}")
    return result(regions, adjacency, passages, start_name, start_why)


def _stated_start(
    environment: URIRef,
    stated: Node | None,
    start: str | None,
    regions: list[URIRef],
    kept: list[str],
) -> tuple[str | None, str, URIRef | None]:
    """The start in a map with its own topology: its ``core:robotStartRegion``, else the parameter's
    region (then also the triple to add)."""
    if start is None:
        if stated is not None:
            kept.append(f"the map's own start region: {symbol(stated)}")
            return symbol(stated), "the map's core:robotStartRegion", None
        return None, "", None
    chosen = _match(start, regions)
    names = ", ".join(sorted(symbol(r) for r in regions))
    if chosen is None:
        raise ParameterError.of(
            [f"start region {start!r} is not a region of {local_name(environment)}; candidates: {names}"]
        )
    if stated is not None and chosen != stated:
        raise ParameterError.of(
            [
                f"start region {local_name(chosen)}: the map says the robot starts at {symbol(stated)} "
                f"(core:robotStartRegion), and a start is taken only for maps that name none; "
                "drop it or correct the map"
            ]
        )
    if stated is not None:
        kept.append(f"the map's own start region: {symbol(stated)}")
        return symbol(chosen), "the map's core:robotStartRegion (the start parameter names it too)", None
    return symbol(chosen), "the start parameter", chosen


def _match(value: str, nodes: Iterable[URIRef]) -> URIRef | None:
    nodes = list(nodes)
    for n in nodes:
        if str(n) == value:
            return n
    wanted = symbol(value)
    for n in nodes:
        if symbol(n) == wanted:
            return n
    return None


def _floor(
    boxes: list[_Box], warnings: list[MapWarning], environment: URIRef
) -> tuple[list[_Box], tuple[float, float, float, float]]:
    rooms = [b for b in boxes if b.kind == "room" and b.sized and b.hx > 0 and b.hy > 0]
    if rooms:
        xs = [c for r in rooms for c in (r.aabb()[0], r.aabb()[2])]
        ys = [c for r in rooms for c in (r.aabb()[1], r.aabb()[3])]
        return rooms, (min(xs), min(ys), max(xs), max(ys))
    walls = [b for b in boxes if b.kind == "wall"]
    if len(walls) >= 2:
        xs = [c for w in walls for c in (w.aabb()[0], w.aabb()[2])]
        ys = [c for w in walls for c in (w.aabb()[1], w.aabb()[3])]
        warnings.append(
            MapWarning(
                "no-floor",
                str(environment),
                "no room or floor with a pose and size: the floor is taken as the walls' bounding box",
            )
        )
        return [], (min(xs), min(ys), max(xs), max(ys))
    things = [b for b in boxes if b.kind != "room"]
    xs = [c for b in things for c in (b.aabb()[0], b.aabb()[2])]
    ys = [c for b in things for c in (b.aabb()[1], b.aabb()[3])]
    m = NO_FLOOR_MARGIN
    warnings.append(
        MapWarning(
            "no-floor",
            str(environment),
            f"no room, floor or walls with a pose and size: the floor is taken as the objects' bounding box "
            f"grown by {m:g} m",
        )
    )
    return [], (min(xs) - m, min(ys) - m, max(xs) + m, max(ys) + m)


def _topology(
    kb: Knowledge,
    environment: URIRef,
    boxes: list[_Box],
    furniture: list[_Box],
    small: list[_Box],
    supported_by: Mapping[URIRef, _Box],
    em: _Emitter,
    warnings: list[MapWarning],
    start: str | None,
) -> tuple[list[DerivedRegion], list[tuple[str, str]], list[tuple[str, str, str]], str | None, str]:
    g = kb.graph
    rooms, (x0, y0, x1, y1) = _floor(boxes, warnings, environment)
    grid = _Grid(x0, y0, x1, y1)
    if rooms:
        for room in rooms:
            grid.mark(room, 1, 0.0)
    else:
        grid.free[:] = b"\x01" * len(grid.free)
    doors = [b for b in boxes if b.kind == "door"]
    for box in boxes:
        blocking = box.kind in ("wall", "door") or (box.kind == "furniture" and box.bottom < OBSTACLE_BELOW)
        if blocking:
            grid.mark(box, 0, ROBOT_RADIUS)

    # -- regions in front of furniture (and of small objects standing on nothing)
    candidates: list[DerivedRegion] = []
    targets = list(furniture) + [o for o in small if o.node not in supported_by]
    for b in targets:
        standoff = STANDOFF if b.sized else STANDOFF + ROBOT_RADIUS
        spot = next(
            ((x, y, yaw, side) for x, y, yaw, side in _face_candidates(b, standoff) if grid.is_free(x, y)), None
        )
        if spot is None:
            warnings.append(
                MapWarning(
                    "no-free-space",
                    str(b.node),
                    f"no free floor {standoff:g} m in front of any side: no region in reach of it",
                )
            )
            continue
        x, y, yaw, side = spot
        candidates.append(DerivedRegion(f"{local_name(b.node)}-reachable-space", URIRef(""), x, y, yaw, [b.node], side))
    # merge regions that fall together (a stack of cupboards): the first, by name, keeps its place
    merged: list[DerivedRegion] = []
    cells: dict[tuple[int, int], list[DerivedRegion]] = defaultdict(list)
    for r in sorted(candidates, key=lambda r: r.name):
        i, j = math.floor(r.x / MERGE_RADIUS), math.floor(r.y / MERGE_RADIUS)
        near = [
            q
            for di in (-1, 0, 1)
            for dj in (-1, 0, 1)
            for q in cells.get((i + di, j + dj), ())
            if math.hypot(q.x - r.x, q.y - r.y) < MERGE_RADIUS
        ]
        if near:
            near[0].in_reach_of.extend(r.in_reach_of)
            continue
        cells[(i, j)].append(r)
        merged.append(r)
    regions: list[DerivedRegion] = []
    for r in merged:
        r.iri = em.fresh(r.name)
        r.name = symbol(r.iri)
        regions.append(r)

    # -- doors: a region on either side, a passage each way
    passages: list[tuple[str, str, str]] = []
    door_pairs: list[tuple[DerivedRegion, DerivedRegion, URIRef]] = []
    for d in doors:
        along_x = d.hx <= d.hy  # the leaf is thin along its x: the sides are +x and -x
        sides = []
        for sign, tag in ((1.0, "a"), (-1.0, "b")):
            lx, ly = (sign * (d.hx + DOOR_STANDOFF), 0.0) if along_x else (0.0, sign * (d.hy + DOOR_STANDOFF))
            x, y = d.world(lx, ly)
            if not grid.is_free(x, y):
                warnings.append(
                    MapWarning("no-free-space", str(d.node), f"no free floor on its side {tag}: no passage through it")
                )
                break
            region = DerivedRegion(
                f"{local_name(d.node)}-side-{tag}-space",
                URIRef(""),
                x,
                y,
                math.atan2(d.y - y, d.x - x),
                [d.node],
                "door",
            )
            region.iri = em.fresh(region.name)
            region.name = symbol(region.iri)
            sides.append(region)
        if len(sides) == 2:
            regions += sides
            door_pairs.append((sides[0], sides[1], d.node))
            if g.value(d.node, CORE.doorState) is None:
                em.add(d.node, CORE.doorState, CORE["object-state-open"])
                warnings.append(
                    MapWarning(
                        "door-state-assumed",
                        str(d.node),
                        "no core:doorState: assumed open "
                        "(correct it in the overlay: closed, with core:openedBy a button)",
                    )
                )

    # -- the start
    start_name, start_why = None, ""
    start_region: DerivedRegion | None = None
    stated = g.value(environment, CORE.robotStartRegion)
    if stated is not None and start is None:
        start_name, start_why = symbol(stated), "the map's core:robotStartRegion"
    elif start is not None:
        named = {r.iri: r for r in regions}
        chosen = _match(start, named)
        if chosen is None:  # a map object: the region in reach of it
            for r in regions:
                if any(str(t) == start or symbol(t) == symbol(start) for t in r.in_reach_of):
                    chosen = r.iri
                    break
        if chosen is None:
            raise ParameterError.of(
                [
                    f"start region {start!r} is neither a derived region of {local_name(environment)} nor an object "
                    f"one is in reach of; candidates: {', '.join(r.name for r in regions) or 'none'}"
                ]
            )
        if stated is not None and symbol(stated) != symbol(chosen):
            raise ParameterError.of(
                [
                    f"start region {local_name(chosen)}: the map says the robot starts at {symbol(stated)} "
                    f"(core:robotStartRegion), and a start is taken only for maps that name none; "
                    "drop it or correct the map"
                ]
            )
        start_region = named[chosen]
        start_name, start_why = start_region.name, "the start parameter"
    else:
        free = [k for k in range(len(grid.free)) if grid.free[k]]
        if not free:
            raise MapGeometryError(
                f"environment {environment}: no free floor at all (every cell of the floor is inside an obstacle "
                f"grown by the robot's radius, {ROBOT_RADIUS:g} m); the map's sizes are probably wrong"
            )
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        best = min(free, key=lambda k: (math.hypot(grid.centre(k)[0] - cx, grid.centre(k)[1] - cy), k))
        sx, sy = grid.centre(best)
        start_region = DerivedRegion("start-region", em.fresh("start-region"), sx, sy, 0.0, [], "start")
        start_region.name = symbol(start_region.iri)
        regions.insert(0, start_region)
        start_name = start_region.name
        start_why = (
            f"the map names none (core:robotStartRegion) and no start was given: the free floor nearest the "
            f"map's centre, ({sx:.2f}, {sy:.2f})"
        )
        warnings.append(MapWarning("start-assumed", str(environment), start_why + "; pass a start to choose"))

    # -- adjacency: regions whose free-space cells touch, then the minimum spanning tree of those edges
    home = start_region or next((r for r in regions if r.name == start_name), None)
    links = [(regions.index(pa), regions.index(pb)) for pa, pb, _ in door_pairs]
    adjacency = _adjacency(grid, regions, warnings, home, links)
    for side_a, side_b, _door in door_pairs:
        for frm, to, tag in ((side_a, side_b, "ab"), (side_b, side_a, "ba")):
            p = em.fresh(f"{local_name(frm.in_reach_of[0])}-passage-{tag}")
            em.individual(p, CORE.DoorPassage)
            em.add(p, CORE.passageFrom, frm.iri)
            em.add(p, CORE.passageTo, to.iri)
            em.add(p, CORE.throughDoor, frm.in_reach_of[0])
            em.add(frm.iri, CORE.connectedThrough, p)
            passages.append((symbol(p), frm.name, to.name))

    for r in regions:
        em.individual(r.iri, CORE.Region)
        em.pose(r.iri, r.x, r.y, 0.0, r.yaw)
        for t in r.in_reach_of:
            em.add(r.iri, CORE.inReachOf, t)
    by_name = {r.name: r for r in regions}
    for name_a, name_b in adjacency:
        em.add(by_name[name_a].iri, CORE.adjacentTo, by_name[name_b].iri)
        em.add(by_name[name_b].iri, CORE.adjacentTo, by_name[name_a].iri)
    if start_region is not None:
        em.add(environment, CORE.robotStartRegion, start_region.iri)
    return regions, adjacency, passages, start_name, start_why


def _adjacency(
    grid: _Grid,
    regions: list[DerivedRegion],
    warnings: list[MapWarning],
    start: DerivedRegion | None,
    links: list[tuple[int, int]],
) -> list[tuple[str, str]]:
    """Edges of the minimum spanning forest of the regions' free-space neighbourhood (multi-source BFS
    on the grid: two regions are neighbours where their waves meet; the weight is the path length)."""
    n = len(regions)
    label = [-1] * len(grid.free)
    dist = [0] * len(grid.free)
    frontier: list[int] = []
    for idx, r in enumerate(regions):
        k = grid.cell(r.x, r.y)
        if k is None or not grid.free[k]:
            continue
        if label[k] == -1:
            label[k] = idx
            frontier.append(k)
    best: dict[tuple[int, int], int] = {}
    head = 0
    while head < len(frontier):
        k = frontier[head]
        head += 1
        a = label[k]
        for nk in grid.neighbours(k):
            if not grid.free[nk]:
                continue
            b = label[nk]
            if b == -1:
                label[nk] = a
                dist[nk] = dist[k] + 1
                frontier.append(nk)
            elif b != a:
                key = (min(a, b), max(a, b))
                w = dist[k] + dist[nk] + 1
                if w < best.get(key, 1 << 60):
                    best[key] = w
    # regions sharing a cell (merged ones are apart by MERGE_RADIUS; two at one cell): neighbours at weight 0
    owner: dict[int, int] = {}
    for idx, r in enumerate(regions):
        k = grid.cell(r.x, r.y)
        if k is None or not grid.free[k]:
            continue
        if k in owner and owner[k] != idx:
            best[(min(owner[k], idx), max(owner[k], idx))] = 0
        owner.setdefault(k, idx)
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    edges: list[tuple[str, str]] = []
    heap = [(w, regions[ia].name, regions[ib].name, ia, ib) for (ia, ib), w in best.items()]
    heapq.heapify(heap)
    while heap:
        _, na, nb, ia, ib = heapq.heappop(heap)
        ra, rb = find(ia), find(ib)
        if ra != rb:
            parent[ra] = rb
            edges.append((na, nb) if na < nb else (nb, na))
    for ia, ib in links:  # door passages join the free space on either side (not an adjacency)
        ra, rb = find(ia), find(ib)
        if ra != rb:
            parent[ra] = rb
    if start is not None:
        home = find(regions.index(start))
        for idx, r in enumerate(regions):
            if find(idx) != home:
                warnings.append(
                    MapWarning(
                        "unreachable",
                        str(r.iri),
                        f"not connected to the start region {start.name} through free floor (or a door)",
                    )
                )
    return sorted(edges)


# ---------------------------------------------------------------------------------------- planning


def start_parameter(params: Mapping[str, URIRef]) -> tuple[str | None, dict[str, URIRef]]:
    """The start region given among the task parameters (``core:robotStartRegion``, or the bare
    ``robotStartRegion``), and the parameters without it."""
    rest = dict(params)
    start = None
    for key in START_PROPERTIES:
        if key in rest:
            start = str(rest.pop(key))
    return start, rest


def knowledge_with(kb: Knowledge, derived: Graph) -> Knowledge:
    """``kb`` and the ``derived`` triples as one knowledge, without copying ``kb``'s graph: a read-only
    union whose class indexes are ``kb``'s (derived facts add individuals, never classes)."""
    if len(derived) == 0:
        return kb
    union = ReadOnlyGraphAggregate([kb.graph, derived])
    out = Knowledge(union, (*kb.names, "derived map facts"))
    for name in ("_direct_supers", "_super_cache", "_restrictions", "_direct_subs"):
        out.__dict__[name] = getattr(kb, name)
    types: dict[Node, set[Node]] = defaultdict(set, kb._asserted_types)
    for s, o in derived.subject_objects(RDF.type):
        types[s] = set(types.get(s, ())) | {o}
    out.__dict__["_asserted_types"] = types
    return out


def with_map_facts(
    kb: Knowledge, environment: URIRef, params: Mapping[str, URIRef]
) -> tuple[Knowledge, dict[str, URIRef]]:
    """The pipeline's hook: ``kb`` with the facts derived for ``environment`` (nothing when the map
    states them all), and ``params`` without the start region they may carry."""
    start, rest = start_parameter(params)
    derivation = derive_map_facts(kb, environment, start)
    return knowledge_with(kb, derivation.graph), rest


def explain_map(kb: Knowledge, environment_iri: str, start: str | None = None) -> MapDerivation:
    """``python -m planner instantiate --explain-map``: what would be derived for the map."""
    environment = expand(environment_iri)
    kb.require(environment, "environment")
    if not map_members(kb, environment):
        raise UnknownIdentifierError(
            f"environment {environment} has no objects (nothing is knowrob:describedInMap it); "
            f"pass the IRI of a knowrob:SemanticEnvironmentMap individual"
        )
    return derive_map_facts(kb, environment, start)


def explain_map_command(args: argparse.Namespace) -> int:
    """The ``--explain-map`` command line: text, ``--turtle`` or ``--json``; exit 0, 3 on bad input."""
    if not args.environment:
        print("error: --explain-map needs --environment (the IRI of the semantic map)", file=sys.stderr)
        return 3
    try:
        sources = sources_from_paths(args.kb)
        cache = GraphCache()
        kb = Knowledge.merge([cache.graph(s) for s in sources], [s.name for s in sources])
        derivation = explain_map(kb, args.environment, args.start)
    except DeliberationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 3
    if args.turtle:
        print(derivation.to_turtle(), end="")
    elif args.json:
        print(json.dumps(derivation.to_dict(), indent=2))
    else:
        print(derivation.to_text(), end="")
    return 0
