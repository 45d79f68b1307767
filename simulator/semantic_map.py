"""Reads a KnowRob-style semantic map (an OWL file in RDF/XML, Turtle, N-Triples or JSON-LD, through the
project's safe parser) into plain data the world builder uses.

Objects are ``knowrob:SemanticMapPerception`` events (``objectActedOn`` the object, ``eventOccursAt`` a
``knowrob:RotationMatrix3D`` with ``m00`` .. ``m33``); the latest perception of an object wins, as
KnowRob's ``current_object_pose`` has it. Sizes are ``widthOfObject`` (x), ``depthOfObject`` (y) and
``heightOfObject`` (z) in maps written with the project's ``core:`` vocabulary, the convention of
``fixtures/README.md``; in KnowRob's own maps (no ``core:`` terms) depth is along x and width along y,
as KnowRob has it. Properties are matched by local name so that the project's ``core:`` vocabulary and
KnowRob's own files (the IAS kitchen) read alike.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import rdflib
from rdflib import RDF, Literal, URIRef
from rdflib.term import Node

from planner.owl.names import local_name, symbol

from .errors import SemanticMapError
from .geometry import FloatArray, Pose
from .owl_files import read_owl_file

# Classes whose instances are things a robot picks up: they become dynamic bodies.
MANIPULABLE_TYPES = frozenset(
    {
        "drink",
        "cup",
        "mug",
        "bottle",
        "can",
        "drinkingglass",
        "foodordrink",
        "foodordrinkoringredient",
        "box-container",
        "plate",
        "bowl",
        "spatula",
        "pancakemaker",
        "food",
    }
)
# Parts too small or too abstract to be worth a collision body in the simulator.
IGNORED_TYPES = frozenset({"hinge", "hingedjoint", "handle", "controlknob", "semanticenvironmentmap"})
FLOOR_TYPES = frozenset({"area", "room", "roominaconstruction", "floor"})


Size = tuple[float, float, float]


@dataclass(frozen=True)
class MapObject:
    name: str
    iri: str
    types: tuple[str, ...]
    pose: Pose | None
    size: Size | None  # width (x), depth (y), height (z) in metres
    on: str | None = None

    def placed(self) -> tuple[Pose, Size]:
        """Pose and size of an object the world has a body for (it has both, or it has no body)."""
        if self.pose is None or self.size is None:
            raise SemanticMapError(f"{self.iri}: the semantic map gives {self.name} no pose and size")
        return self.pose, self.size

    def is_a(self, *type_names: str) -> bool:
        wanted = {t.lower() for t in type_names}
        return any(t.lower() in wanted for t in self.types)

    @property
    def manipulable(self) -> bool:
        return self.on is not None or any(t.lower() in MANIPULABLE_TYPES for t in self.types)


@dataclass(frozen=True)
class Region:
    """A node of the topological map: the base pose of a robot standing there."""

    name: str
    pose: Pose


@dataclass(frozen=True)
class DoorPassage:
    name: str
    source: str
    target: str
    door: str


@dataclass(frozen=True)
class Door:
    name: str
    button: str | None
    stays_open_for: float
    initially_open: bool


@dataclass(frozen=True)
class SymbolicPose:
    """A named place for an end effector: the centre of an object, or the top of a piece of furniture."""

    name: str
    relation: str  # "in-center-of" | "on-top-of"
    of: str
    pose: Pose | None = None


@dataclass(frozen=True)
class SemanticMap:
    source: str
    objects: dict[str, MapObject]
    regions: dict[str, Region] = field(default_factory=dict)
    adjacency: frozenset[tuple[str, str]] = frozenset()
    passages: tuple[DoorPassage, ...] = ()
    doors: dict[str, Door] = field(default_factory=dict)
    symbolic_poses: dict[str, SymbolicPose] = field(default_factory=dict)
    start_region: str | None = None

    def object(self, name: str) -> MapObject:
        try:
            return self.objects[name]
        except KeyError:
            raise SemanticMapError(
                f"{self.source}: no object named {name!r} in the semantic map "
                f"(known: {', '.join(sorted(self.objects)) or 'none'})"
            ) from None

    def passage_between(self, a: str, b: str) -> DoorPassage | None:
        for passage in self.passages:
            if passage.source == a and passage.target == b:
                return passage
        return None

    def connected(self, a: str, b: str) -> bool:
        return (a, b) in self.adjacency or self.passage_between(a, b) is not None


class _Triples:
    """Triples indexed by subject and by the predicate's local name (any namespace)."""

    def __init__(self, graph: rdflib.Graph) -> None:
        self.by_subject: dict[Node, dict[str, list[Node]]] = defaultdict(lambda: defaultdict(list))
        for s, p, o in graph:
            self.by_subject[s][local_name(p)].append(o)
        self.graph = graph

    def values(self, s: Node, prop: str) -> list[Node]:
        props = self.by_subject.get(s)
        return props.get(prop, []) if props is not None else []

    def value(self, s: Node, prop: str) -> Node | None:
        vals = self.values(s, prop)
        return vals[0] if vals else None

    def subjects_with(self, prop: str) -> list[Node]:
        return [s for s, props in self.by_subject.items() if prop in props]

    def types(self, s: Node) -> tuple[str, ...]:
        return tuple(local_name(t) for t in self.graph.objects(s, RDF.type) if local_name(t) != "NamedIndividual")


def _number(term: Node, where: str) -> float:
    if not isinstance(term, Literal):
        raise SemanticMapError(f"{where}: expected a number, found {term!r}")
    try:
        value = float(term)
    except (TypeError, ValueError):
        raise SemanticMapError(f"{where}: {term!r} is not a number") from None
    if not math.isfinite(value):
        raise SemanticMapError(f"{where}: {term} is not a finite number")
    return value


def _matrix(t: _Triples, node: Node, where: str) -> FloatArray:
    m = np.eye(4)
    for i in range(4):
        for j in range(4):
            v = t.value(node, f"m{i}{j}")
            if v is not None:
                m[i, j] = _number(v, f"{where}, m{i}{j}")
    return m


def read_semantic_map(source: str | Path) -> SemanticMap:
    """Read a semantic map file (RDF/XML, Turtle, N-Triples or JSON-LD) with the project's safe parser."""
    path = Path(source)
    if not path.is_file():
        raise SemanticMapError(
            f"{path}: semantic map file not found; pass an OWL file with a KnowRob "
            "semantic map (e.g. fixtures/environment/paper-world.owl)"
        )
    graph = read_owl_file(path, what="semantic map", error=SemanticMapError)
    return semantic_map_from_graph(graph, str(path))


_NOT_OBJECTS = frozenset(
    {
        "rotationmatrix3d",
        "semanticmapperception",
        "timepoint",
        "class",
        "objectproperty",
        "datatypeproperty",
        "ontology",
        "annotationproperty",
    }
)


def semantic_map_from_graph(
    graph: rdflib.Graph, source: str = "<graph>", *, knowrob_axes: bool | None = None
) -> SemanticMap:
    """The semantic map in ``graph``; ``source`` names it in error messages. ``knowrob_axes``: whether
    sizes follow KnowRob (depth along x); by default, whether ``graph`` has no ``core:`` term. Pass it
    when ``graph`` is a KnowRob map plus facts derived for it (``map_geometry``, in ``core:`` terms): the
    map's own document decides (``uses_knowrob_axes``), not the derived facts."""
    t = _Triples(graph)
    if knowrob_axes is None:
        knowrob_axes = uses_knowrob_axes(graph)

    # Latest SemanticMapPerception of each object wins.
    poses: dict[Node, Pose] = {}
    stamps: dict[Node, float] = {}
    for perception in t.subjects_with("objectActedOn"):
        obj = t.values(perception, "objectActedOn")[0]
        at = t.value(perception, "eventOccursAt")
        if at is None:
            continue
        stamp = _stamp(t.value(perception, "startTime"))
        if obj in stamps and stamps[obj] > stamp:
            continue
        stamps[obj] = stamp
        poses[obj] = Pose.from_matrix(_matrix(t, at, f"{source}: pose {at} of {local_name(obj)}"))
    # Everything with a pose or a box size is an object of the map (regions, passages and symbolic poses
    # are taken out again below).
    objects: dict[str, MapObject] = {}
    for s in list(t.by_subject):
        if not isinstance(s, URIRef):
            continue
        types = t.types(s)
        if not types or {x.lower() for x in types} & _NOT_OBJECTS:
            continue
        size = None
        w, d, h = (t.value(s, k) for k in ("widthOfObject", "depthOfObject", "heightOfObject"))
        if w is not None and d is not None and h is not None:
            where = f"{source}: size of {local_name(s)}"
            size = (_number(w, where), _number(d, where), _number(h, where))
            if knowrob_axes:  # KnowRob's own maps: depth along x, width along y
                size = (size[1], size[0], size[2])
        on = t.value(s, "on-Physical")
        if s not in poses and size is None:
            continue
        objects[symbol(s)] = MapObject(
            symbol(s), str(s), types, poses.get(s), size, symbol(on) if on is not None else None
        )

    regions: dict[str, Region] = {}
    region_subjects = {s for s in t.by_subject if "region" in {x.lower() for x in t.types(s)}}
    region_subjects |= set(t.subjects_with("adjacentTo"))
    for s in region_subjects:
        pose = poses.get(s)
        if pose is None:
            raise SemanticMapError(
                f"{source}: region {local_name(s)} ({s}) has no pose; give it a "
                "SemanticMapPerception with a RotationMatrix3D (the robot's base pose)"
            )
        regions[symbol(s)] = Region(symbol(s), pose)
        objects.pop(symbol(s), None)

    adjacency: set[tuple[str, str]] = set()
    for s in t.subjects_with("adjacentTo"):
        for o in t.values(s, "adjacentTo"):
            adjacency.add((symbol(s), symbol(o)))
            adjacency.add((symbol(o), symbol(s)))

    passages = []
    for s in t.subjects_with("passageFrom"):
        src, dst, door = t.values(s, "passageFrom")[0], t.value(s, "passageTo"), t.value(s, "throughDoor")
        if dst is None or door is None:
            raise SemanticMapError(
                f"{source}: door passage {local_name(s)} needs passageFrom, passageTo and throughDoor"
            )
        passages.append(DoorPassage(symbol(s), symbol(src), symbol(dst), symbol(door)))
        objects.pop(symbol(s), None)

    doors = {}
    for s in t.by_subject:
        if "door" not in {x.lower() for x in t.types(s)}:
            continue
        button = t.value(s, "openedBy")
        stay = t.value(s, "staysOpenFor")
        state = t.value(s, "doorState")
        doors[symbol(s)] = Door(
            symbol(s),
            symbol(button) if button is not None else None,
            _number(stay, f"{source}: staysOpenFor of {local_name(s)}") if stay is not None else math.inf,
            state is not None and "open" in symbol(state),
        )

    symbolic = {}
    for prop, relation in (("inCenterOf", "in-center-of"), ("onTopOf", "on-top-of")):
        for s in t.subjects_with(prop):
            symbolic[symbol(s)] = SymbolicPose(symbol(s), relation, symbol(t.values(s, prop)[0]), poses.get(s))
            objects.pop(symbol(s), None)

    start = None
    for s in t.subjects_with("robotStartRegion"):
        start = symbol(t.values(s, "robotStartRegion")[0])

    # Sorted by name: an RDF graph's triples come in no fixed order, and the order bodies are added to the
    # physics world in changes its contact solving; the same map must give the same run every time.
    return SemanticMap(
        source,
        dict(sorted(objects.items())),
        dict(sorted(regions.items())),
        frozenset(adjacency),
        tuple(sorted(passages, key=lambda p: p.name)),
        dict(sorted(doors.items())),
        dict(sorted(symbolic.items())),
        start,
    )


CORE_NAMESPACE = "http://roboearth-deliberation.org/kb/core.owl#"


def uses_knowrob_axes(graph: rdflib.Graph) -> bool:
    """Whether a map document's sizes follow KnowRob (depth along x, width along y): it has no ``core:``
    term (see ``_in_core_vocabulary``)."""
    return not _in_core_vocabulary(graph)


def _in_core_vocabulary(graph: rdflib.Graph) -> bool:
    """Whether the map is written with the project's ``core:`` vocabulary (regions, passages, doors'
    buttons), whose contract (fixtures/README.md) puts ``widthOfObject`` along x and ``depthOfObject``
    along y. KnowRob's own maps (the IAS kitchen) follow KnowRob: depth along x, width along y, as their
    geometry shows (cupboard fronts flush with the walls, walls along the room's edges)."""
    return any(str(p).startswith(CORE_NAMESPACE) for p in graph.predicates()) or any(
        str(o).startswith(CORE_NAMESPACE) for o in graph.objects(None, RDF.type)
    )


def _stamp(term: Node | None) -> float:
    """The time of a perception from its ``startTime`` individual's name (``timepoint_1234.5``); 0 if none."""
    if term is None:
        return 0.0
    try:
        value = float(local_name(term).rsplit("_", 1)[-1])
    except ValueError:
        return 0.0
    return value if math.isfinite(value) else 0.0
