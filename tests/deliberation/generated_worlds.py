"""Generated worlds for the deliberation tests and the scale benchmark (``bench/deliberation.py`` puts
this folder on ``sys.path``): KnowRob-style semantic maps written as RDF/XML the way the paper's world
fixture (``fixtures/environment/paper-world.owl``) and the real KnowRob maps are written
(``SemanticMapPerception`` individuals whose ``eventOccursAt`` is a ``RotationMatrix3D`` with
``m00`` .. ``m33``; sizes as ``widthOfObject``/``depthOfObject``/``heightOfObject`` in metres).

`generated_world` builds a corridor of rooms separated by doors with buttons, with the drink in the
first room and the bed in the last: the paper's problem, scaled.  Not part of the library: nothing
but tests and benchmarks writes maps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from xml.sax.saxutils import escape

from planner.deliberation.namespaces import CORE, KNOWROB

ENTITIES = {
    "owl": "http://www.w3.org/2002/07/owl#",
    "xsd": "http://www.w3.org/2001/XMLSchema#",
    "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
    "rdf": "http://www.w3.org/1999/02/22-rdf-syntax-ns#",
    "knowrob": str(KNOWROB),
    "core": str(CORE),
}


@dataclass(frozen=True)
class MapThing:
    """An individual of the map: its local name, its types (``prefix:Name``), and facts as
    (``prefix:property``, value) where a value is ``"&prefix;name"``-able text (``"world:x"``) for
    an object property or a float/str literal."""

    name: str
    types: tuple[str, ...]
    facts: tuple[tuple[str, object], ...] = ()
    centre: tuple[float, float, float] | None = None
    yaw: float = 0.0
    size: tuple[float, float, float] | None = None


@dataclass(frozen=True)
class MapDocument:
    """A semantic map to be written: its namespace and prefix, the map individual's name, its things."""

    namespace: str
    prefix: str
    map_name: str
    things: tuple[MapThing, ...] = field(default_factory=tuple)
    label: str = ""


def _ref(value: str, prefix: str) -> str:
    p, _, rest = value.partition(":")
    if rest and (p in ENTITIES or p == prefix):
        return f"&{p};{rest}"
    return f"&{prefix};{value}"


def _literal(prop: str, value) -> str:
    if isinstance(value, bool):
        return f'        <{prop} rdf:datatype="&xsd;boolean">{str(value).lower()}</{prop}>\n'
    if isinstance(value, (int, float)):
        return f'        <{prop} rdf:datatype="&xsd;double">{float(value)!r}</{prop}>\n'
    return f'        <{prop} rdf:datatype="&xsd;string">{escape(str(value))}</{prop}>\n'


def write_semantic_map(smap: MapDocument) -> str:
    """The map as RDF/XML text, with the usual ``<!ENTITY>`` shortcuts of KnowRob files."""
    ent = dict(ENTITIES)
    ent[smap.prefix] = smap.namespace
    out = ['<?xml version="1.0"?>\n\n<!DOCTYPE rdf:RDF [\n']
    out += [f'    <!ENTITY {k} "{v}" >\n' for k, v in ent.items()]
    out.append("]>\n\n")
    out.append(f'<rdf:RDF xmlns="{smap.namespace}"\n     xml:base="{smap.namespace.rstrip("#")}"\n')
    out += [f'     xmlns:{k}="{v}"\n' for k, v in ent.items()]
    out[-1] = out[-1].rstrip("\n") + ">\n\n"
    base = smap.namespace.rstrip("#")
    out.append(f'    <owl:Ontology rdf:about="{base}">\n')
    if smap.label:
        out.append(f"        <rdfs:comment>{escape(smap.label)}</rdfs:comment>\n")
    out.append(f'        <owl:imports rdf:resource="{str(CORE).rstrip("#")}"/>\n    </owl:Ontology>\n\n')
    if all(t.name != smap.map_name for t in smap.things):
        out.append(
            f'    <owl:NamedIndividual rdf:about="&{smap.prefix};{smap.map_name}">\n'
            f'        <rdf:type rdf:resource="&knowrob;SemanticEnvironmentMap"/>\n'
            f"    </owl:NamedIndividual>\n\n"
        )
    for thing in smap.things:
        out.append(f"    <!-- {smap.namespace}{thing.name} -->\n\n")
        out.append(f'    <owl:NamedIndividual rdf:about="&{smap.prefix};{thing.name}">\n')
        for t in thing.types:
            out.append(f'        <rdf:type rdf:resource="{_ref(t, smap.prefix)}"/>\n')
        if thing.name != smap.map_name:
            out.append(f'        <knowrob:describedInMap rdf:resource="&{smap.prefix};{smap.map_name}"/>\n')
        if thing.size is not None:
            for prop, v in zip(
                ("knowrob:widthOfObject", "knowrob:depthOfObject", "knowrob:heightOfObject"), thing.size
            ):
                out.append(_literal(prop, v))
        for prop, value in thing.facts:
            if isinstance(value, str) and not value.startswith('"'):
                out.append(f'        <{prop} rdf:resource="{_ref(value, smap.prefix)}"/>\n')
            else:
                out.append(_literal(prop, value.strip('"') if isinstance(value, str) else value))
        out.append("    </owl:NamedIndividual>\n\n")
        if thing.centre is not None:
            out.append(_pose(smap.prefix, thing))
    out.append("</rdf:RDF>\n")
    return "".join(out)


def _pose(prefix: str, thing: MapThing) -> str:
    x, y, z = thing.centre
    c, s = math.cos(thing.yaw), math.sin(thing.yaw)
    c = 0.0 if abs(c) < 1e-12 else c
    s = 0.0 if abs(s) < 1e-12 else s
    m = [[c, -s, 0.0, x], [s, c, 0.0, y], [0.0, 0.0, 1.0, z], [0.0, 0.0, 0.0, 1.0]]
    rows = [
        f'    <owl:NamedIndividual rdf:about="&{prefix};{thing.name}-perception">\n'
        f'        <rdf:type rdf:resource="&knowrob;SemanticMapPerception"/>\n'
        f'        <knowrob:objectActedOn rdf:resource="&{prefix};{thing.name}"/>\n'
        f'        <knowrob:eventOccursAt rdf:resource="&{prefix};{thing.name}-rotation-matrix"/>\n'
        f"    </owl:NamedIndividual>\n\n"
        f'    <owl:NamedIndividual rdf:about="&{prefix};{thing.name}-rotation-matrix">\n'
        f'        <rdf:type rdf:resource="&knowrob;RotationMatrix3D"/>\n'
    ]
    for i in range(4):
        for j in range(4):
            rows.append(_literal(f"knowrob:m{i}{j}", round(m[i][j], 6) + 0.0))
    rows.append("    </owl:NamedIndividual>\n\n")
    return "".join(rows)


def generated_world(regions: int, *, namespace: str | None = None) -> MapDocument:
    """A corridor of rooms, four regions per room, consecutive rooms joined by a door that a button
    beside it opens; ``drink1`` on ``cabinet1`` in the first room, ``bed1`` in the last. ``regions``
    is the total number of regions (at least 8: two rooms)."""
    rooms = max(2, regions // 4)
    ns = namespace or f"http://roboearth-deliberation.org/kb/generated-world-{regions}.owl#"
    things: list[MapThing] = []
    start = "room1-hub"
    for r in range(1, rooms + 1):
        x0 = (r - 1) * 7.0
        things.append(MapThing(f"area{r}", ("core:Area",), (), (x0 + 3.0, 3.0, 0.0), 0.0, (6.0, 6.0, 0.0)))
        hub, west, east, north = (f"room{r}-hub", f"room{r}-west", f"room{r}-east", f"room{r}-north")
        names = [hub, west, east, north]
        coords = [(x0 + 3, 3), (x0 + 1, 3), (x0 + 5.6, 3.6), (x0 + 3, 5)]
        for name, (x, y) in zip(names, coords):
            facts = [("core:inArea", f"area{r}")]
            if name != hub:
                facts.append(("core:adjacentTo", hub))
            else:
                facts += [("core:adjacentTo", n) for n in names[1:]]
            things.append(MapThing(name, ("core:Region",), tuple(facts), (x, y, 0.0), 0.0))
        if r < rooms:
            door, button = f"door{r}", f"button{r}"
            things.append(
                MapThing(
                    door,
                    ("knowrob:Door",),
                    (
                        ("core:openedBy", button),
                        ("core:staysOpenFor", 45.0),
                        ("core:doorState", "core:object-state-closed"),
                        ("core:connects", f"area{r}"),
                        ("core:connects", f"area{r + 1}"),
                    ),
                    (x0 + 6.5, 4.25, 1.0),
                    0.0,
                    (0.1, 1.5, 2.0),
                )
            )
            things.append(MapThing(button, ("core:DoorButton",), (), (x0 + 6.35, 3.2, 1.1), 0.0, (0.05, 0.08, 0.08)))
            things.append(
                MapThing(
                    f"{door}-passage-we",
                    ("core:DoorPassage",),
                    (("core:passageFrom", east), ("core:passageTo", f"room{r + 1}-west"), ("core:throughDoor", door)),
                )
            )
            things.append(
                MapThing(
                    f"{door}-passage-ew",
                    ("core:DoorPassage",),
                    (("core:passageFrom", f"room{r + 1}-west"), ("core:passageTo", east), ("core:throughDoor", door)),
                )
            )
    # what the robot reaches from where
    reach = {"room1-west": "cabinet1", f"room{rooms}-east": "bed1"}
    reach.update({f"room{r}-east": f"button{r}" for r in range(1, rooms)})
    passages = [t for t in things if "core:DoorPassage" in t.types]
    updated = []
    for t in things:
        facts = list(t.facts)
        if t.name in reach:
            facts.append(("core:inReachOf", reach[t.name]))
        facts += [("core:connectedThrough", p.name) for p in passages if ("core:passageFrom", t.name) in p.facts]
        updated.append(MapThing(t.name, t.types, tuple(facts), t.centre, t.yaw, t.size))
    things = updated
    xl = (rooms - 1) * 7.0
    things += [
        MapThing(
            "cabinet1", ("knowrob:Cupboard",), (("core:inArea", "area1"),), (1.0, 1.0, 0.45), 0.0, (0.6, 0.5, 0.9)
        ),
        MapThing(
            "drink1",
            ("knowrob:Drink",),
            (("knowrob:on-Physical", "cabinet1"),),
            (1.0, 1.0, 0.96),
            0.0,
            (0.066, 0.066, 0.12),
        ),
        MapThing("drink1-pose", ("core:SymbolicPose",), (("core:inCenterOf", "drink1"),)),
        MapThing(
            "bed1",
            ("knowrob:Bed-PieceOfFurniture",),
            (("core:inArea", f"area{rooms}"),),
            (xl + 4.0, 1.5, 0.3),
            0.0,
            (1.0, 2.0, 0.6),
        ),
        MapThing("bed1-top", ("core:SymbolicPose",), (("core:onTopOf", "bed1"),), (xl + 4.0, 1.5, 0.65), 0.0),
        MapThing("world-map", ("knowrob:SemanticEnvironmentMap",), (("core:robotStartRegion", start),)),
    ]
    return MapDocument(
        ns, "world", "world-map", tuple(things), f"generated corridor of {rooms} rooms, {rooms * 4} regions"
    )
