"""Semantic map + SRDL -> the planner's initial state, and the symbol table the CPL writer needs.

The translation is generic on purpose: every object property between individuals of the map becomes
a fact named after the property (``core:inReachOf`` -> ``(in-reach-of region thing)``), every class
of an individual a unary fact (``core:Region`` -> ``(region start-region)``), so that new map
vocabulary reaches the planner without code changes; the HTN annotations' axioms interpret it. Only
the robot's own configuration (which arms and tray it has, where it starts, what it holds) needs
rules, and those follow fixtures/README.md.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from rdflib import Literal, URIRef
from rdflib.namespace import OWL, RDF, RDFS, XSD
from rdflib.term import Node

from planner.owl.names import local_name, symbol
from planner.shop.model import Atom
from planner.shop.terms import Term

from .capabilities import kinematic_successors, sub_components
from .errors import MapGeometryError, UnknownIdentifierError
from .knowledge import Knowledge
from .namespaces import CORE, KNOWROB, PLAN, SRDL_COMP

_SKIP_PROPERTIES = {RDF.type, KNOWROB.describedInMap, OWL.sameAs, RDFS.seeAlso}
_SKIP_TYPES = {KNOWROB.SemanticMapPerception, KNOWROB.RotationMatrix3D}
_META = (str(OWL), str(RDF), str(RDFS))


def name_symbol(iri: str | Node) -> str:
    """A class or property as a predicate name: camelCase split by hyphens, lower case."""
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "-", local_name(iri)).replace("--", "-").lower()


@dataclass(frozen=True)
class SymbolInfo:
    """What a symbol of the state stands for: its IRI, its kind (``object``, ``location``,
    ``robot-part``, ``state``), the type a CPL object designator shows, and its pose in the map when the
    map gives one (x, y, z, then the orientation as a quaternion qx, qy, qz, qw)."""

    symbol: str
    iri: str
    kind: str
    type_name: str
    pose: Pose | None = None


Pose = tuple[float, float, float, float, float, float, float]


@dataclass(frozen=True)
class RobotModel:
    robot: URIRef
    arms: tuple[Node, ...]
    grippers: tuple[Node, ...]
    trays: tuple[Node, ...]


@dataclass(frozen=True)
class InitialState:
    facts: tuple[Atom, ...]  # ground atoms (predicate, arguments...), in the order they are stated
    symbols: dict[str, SymbolInfo]
    robot: RobotModel
    start_region: str


def robot_model(kb: Knowledge, robot: URIRef) -> RobotModel:
    """The robot's arms, grippers and tray the way KnowRob finds a robot's parts: its ``sub_component``s
    (srdl2.pl; ``subComponent`` and the kinematic chain) that are instances of ``core:Arm``, ``core:Gripper``
    and ``core:Tray``. ``core:Arm`` and ``core:Gripper`` are equivalent to ``srdl2-comp:ArmComponent`` and
    ``srdl2-comp:GripperComponent`` (fixtures/ontology/core.owl), so a real SRDL (``Pr2Arm``) needs no
    project vocabulary. An SRDL that links no part falls back to the instances in the robot's namespace."""
    comps = sub_components(kb, robot)
    ns = str(robot).rsplit("#", 1)[0]

    def parts(cls: URIRef) -> tuple[Node, ...]:
        linked = [c for c in comps if kb.is_instance(c, cls)]
        if not linked:
            linked = [c for c in kb.instances(cls) if str(c).rsplit("#", 1)[0] == ns]
        return tuple(sorted(linked, key=str))

    return RobotModel(robot, parts(CORE.Arm), parts(CORE.Gripper), parts(CORE.Tray))


def grippers_of_arm(kb: Knowledge, gripper: Node, arms: tuple[Node, ...]) -> list[Node]:
    """The arms a gripper belongs to: ``core:gripperOfArm`` when stated; else, as the compositions of
    SRDL say it, the arms whose kinematic chain (from their ``baseLinkOfComposition``) reaches the
    gripper's base link, or that share an ``endLinkOfComposition`` with it."""
    g = kb.graph
    stated = list(g.objects(gripper, CORE.gripperOfArm))
    if stated:
        return stated
    g_base = set(g.objects(gripper, SRDL_COMP.baseLinkOfComposition))
    g_end = set(g.objects(gripper, SRDL_COMP.endLinkOfComposition))
    out = []
    for arm in arms:
        reach: set[Node] = set()
        for b in g.objects(arm, SRDL_COMP.baseLinkOfComposition):
            reach |= {b} | kinematic_successors(kb, b)
        if g_base & reach or g_end & set(g.objects(arm, SRDL_COMP.endLinkOfComposition)):
            out.append(arm)
    return out


def _stamp(term: Node | None) -> float:
    """The time of a perception from its ``startTime`` individual's name (``timepoint_1234.5``); 0 if none."""
    if term is None:
        return 0.0
    try:
        value = float(local_name(term).rsplit("_", 1)[-1])
    except ValueError:
        return 0.0
    return value if math.isfinite(value) else 0.0


def _quaternion(m: list[list[float]]) -> tuple[float, float, float, float]:
    """(qx, qy, qz, qw) of the rotation part of a 4x4 matrix (Shepperd's method: the largest of the four
    candidates is divided by, so the result stays accurate for every rotation)."""
    trace = m[0][0] + m[1][1] + m[2][2]
    if trace > 0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = ((m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s, 0.25 * s)
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = 2.0 * math.sqrt(max(1.0 + m[0][0] - m[1][1] - m[2][2], 1e-12))
        q = (0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s, (m[2][1] - m[1][2]) / s)
    elif m[1][1] > m[2][2]:
        s = 2.0 * math.sqrt(max(1.0 + m[1][1] - m[0][0] - m[2][2], 1e-12))
        q = ((m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s, (m[0][2] - m[2][0]) / s)
    else:
        s = 2.0 * math.sqrt(max(1.0 + m[2][2] - m[0][0] - m[1][1], 1e-12))
        q = ((m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s, (m[1][0] - m[0][1]) / s)
    norm = math.sqrt(sum(c * c for c in q)) or 1.0
    sign = -1.0 if q[3] < 0 else 1.0  # one of the two quaternions of a rotation: the one with qw >= 0
    qx, qy, qz, qw = (sign * c / norm for c in q)
    return qx, qy, qz, qw


def _matrix_entry(v: Node, where: str) -> float:
    """A matrix entry: a numeric literal, or a plain one that reads as a number (``"3.0"``)."""
    if isinstance(v, Literal):
        py = v.toPython()
        if isinstance(py, (int, float)) and not isinstance(py, bool):
            number = float(py)
        else:
            try:
                number = float(str(v))
            except ValueError:
                number = math.nan
        if math.isfinite(number):
            return number
    raise MapGeometryError(f"{where} = {str(v)[:40]!r}, not a finite number; write it as an xsd:double")


def map_poses(kb: Knowledge, members: set[Node]) -> dict[Node, Pose]:
    """The pose of each member the map gives one: its latest ``knowrob:SemanticMapPerception``
    (``objectActedOn`` it, ``eventOccursAt`` a ``RotationMatrix3D`` with ``m00`` .. ``m33``; missing
    entries are those of the identity), the latest by ``startTime`` winning as in KnowRob; only the
    winning perception's matrix is read."""
    g = kb.graph
    latest: dict[Node, tuple[float, str, Node]] = {}
    for perception, obj in g.subject_objects(KNOWROB.objectActedOn):
        at = g.value(perception, KNOWROB.eventOccursAt)
        if obj not in members or at is None:
            continue
        key = (_stamp(g.value(perception, KNOWROB.startTime)), str(perception), at)  # ties: the IRI decides
        if obj not in latest or key[:2] > latest[obj][:2]:
            latest[obj] = key
    out: dict[Node, Pose] = {}
    for obj, (_, _, at) in latest.items():
        m = [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]
        for i in range(4):
            for j in range(4):
                v = g.value(at, KNOWROB[f"m{i}{j}"])
                if v is None:
                    continue
                m[i][j] = _matrix_entry(v, f"the pose {at} of {local_name(obj)} ({obj}) has m{i}{j}")
        out[obj] = (m[0][3], m[1][3], m[2][3], *_quaternion(m))
    return out


def _type_facts(kb: Knowledge, ind: Node) -> list[Atom]:
    out: list[Atom] = []
    for t in sorted(kb.types(ind), key=str):
        if isinstance(t, URIRef) and not str(t).startswith(_META):
            out.append((name_symbol(t), symbol(ind)))
    return out


def _most_specific_type(kb: Knowledge, ind: Node) -> str:
    asserted = [t for t in kb.asserted_types(ind) if isinstance(t, URIRef) and not str(t).startswith(_META)]
    preferred = [t for t in asserted if str(t).startswith(str(KNOWROB))] or asserted
    # prefer a type that is not a superclass of another asserted type
    specific = [t for t in preferred if not any(t != u and kb.is_subclass(u, t) for u in preferred)] or preferred
    return name_symbol(sorted(specific, key=str)[0]) if specific else "thing"


def _value(v: Node) -> Term:
    if isinstance(v, Literal):
        py = v.toPython()
        if isinstance(py, (int, float)) and not isinstance(py, bool):
            return py
        return str(py).lower()
    return symbol(v)


def map_members(kb: Knowledge, environment: URIRef) -> list[Node]:
    """The individuals of the map: everything ``knowrob:describedInMap`` it but its perceptions and
    matrices, in the order the graph gives them."""
    members = list(kb.graph.subjects(KNOWROB.describedInMap, environment))
    return [m for m in members if not (kb.types(m) & _SKIP_TYPES)]


def build_initial_state(kb: Knowledge, robot: URIRef, environment: URIRef) -> InitialState:
    """The facts of the initial state and the symbol table, for ``robot`` in the map ``environment``."""
    g = kb.graph
    members = map_members(kb, environment)
    if not members:
        raise UnknownIdentifierError(
            f"environment {environment} has no objects (nothing is knowrob:describedInMap it); "
            f"pass the IRI of a knowrob:SemanticEnvironmentMap individual"
        )
    start = g.value(environment, CORE.robotStartRegion)
    if start is None:
        raise UnknownIdentifierError(
            f"environment {environment} does not say where the robot starts (core:robotStartRegion): add it to "
            f"the map (or its overlay), or give the start region (--start REGION, the parameter core:robotStartRegion)"
        )
    model = robot_model(kb, robot)
    symmetric = set(g.subjects(RDF.type, OWL.SymmetricProperty)) | {CORE.adjacentTo}
    facts: list[Atom] = []
    symbols: dict[str, SymbolInfo] = {}
    member_set = set(members)
    poses = map_poses(kb, member_set)

    for m in sorted(members, key=str):
        if symbol(m) in symbols:  # two individuals, one symbol: the plan (and its CPL) would conflate them
            raise UnknownIdentifierError(
                f"environment {environment}: {symbols[symbol(m)].iri} and {m} both become the symbol "
                f"{symbol(m)!r} (symbols are lower-cased local names); rename one of them"
            )
        facts += _type_facts(kb, m)
        is_location = kb.is_instance(m, CORE.Region) or kb.is_instance(m, CORE.SymbolicPose)
        symbols[symbol(m)] = SymbolInfo(
            symbol(m), str(m), "location" if is_location else "object", _most_specific_type(kb, m), poses.get(m)
        )
        for p, o in sorted(g.predicate_objects(m), key=lambda po: (str(po[0]), str(po[1]))):
            if p in _SKIP_PROPERTIES or str(p).startswith(_META):
                continue
            if isinstance(o, Literal) and not str(p).startswith(str(CORE)):
                continue  # sizes and the like: geometry is the simulator's business
            if p == CORE.staysOpenFor and g.value(m, PLAN.observedOpenFor) is not None:
                observed = g.value(m, PLAN.observedOpenFor)  # observed in execution (learned facts) beats declared
                try:
                    o = Literal(float(observed.toPython()), datatype=XSD.double)  # type: ignore[union-attr]
                except (AttributeError, TypeError, ValueError):
                    raise MapGeometryError(
                        f"door {m}: plan:observedOpenFor {observed} is not a number of seconds"
                    ) from None
            facts.append((name_symbol(p), symbol(m), _value(o)))
            if p in symmetric and isinstance(o, URIRef):
                facts.append((name_symbol(p), symbol(o), symbol(m)))
            if isinstance(o, URIRef) and o not in member_set and symbol(o) not in symbols:
                symbols[symbol(o)] = SymbolInfo(symbol(o), str(o), "state", _most_specific_type(kb, o))

    r = symbol(robot)
    facts.append(("robot", r))
    facts += [f for f in _type_facts(kb, robot) if f[0] != "robot"]
    facts.append(("robot-at", r, symbol(start)))
    symbols[r] = SymbolInfo(r, str(robot), "robot-part", _most_specific_type(kb, robot))
    for arm in model.arms:
        a = symbol(arm)
        facts += _type_facts(kb, arm)
        facts += [("arm-of", a, r), ("arm-parked", a)]
        state = g.value(arm, CORE.gripperState)
        facts.append(("gripper-state", a, symbol(state) if state is not None else "object-state-closed"))
        facts += [("holds", a, symbol(o)) for o in g.objects(arm, CORE.holds)]
        symbols[a] = SymbolInfo(a, str(arm), "robot-part", "arm")
    for grip in model.grippers:
        facts += _type_facts(kb, grip)
        facts += [("gripper-of-arm", symbol(grip), symbol(a)) for a in grippers_of_arm(kb, grip, model.arms)]
        symbols[symbol(grip)] = SymbolInfo(symbol(grip), str(grip), "robot-part", "gripper")
    for tray in model.trays:
        t = symbol(tray)
        facts += _type_facts(kb, tray)
        facts += [("tray-of", t, r), ("tray-config", t, "tray-down")]
        facts += [("on-tray", symbol(o), t) for o in g.objects(tray, CORE.holds)]
        symbols[t] = SymbolInfo(t, str(tray), "robot-part", "tray")
    for const, kind in (
        ("object-state-open", "object-state"),
        ("object-state-closed", "object-state"),
        ("tray-up", "tray-configuration"),
        ("tray-down", "tray-configuration"),
    ):
        symbols.setdefault(const, SymbolInfo(const, str(CORE[const]), "state", kind))
    unique = tuple(dict.fromkeys(facts))
    return InitialState(unique, symbols, model, symbol(start))
