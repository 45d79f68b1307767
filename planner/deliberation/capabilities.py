"""Capability matching, as KnowRob's ``action_feasible_on_robot`` (srdl2.pl) does it.

Required: the ``dependsOnCapability some C`` and ``dependsOnComponent some K`` restrictions of the
action, of its superclasses and of its sub-actions (transitively, through ``subAction some X``), and
the capabilities and components those capabilities depend on.

Available, a capability C is when
1. the robot individual asserts ``hasCapability x`` with x an instance of a subclass of C, or
2. a class of the robot has ``hasCapability some C'`` (directly, inside an ``intersectionOf``, or
   inherited) with C' a subclass of C (never scaling up to ``srdl2-cap:Capability`` itself), or
3. C depends on components and capabilities, and all of them are available. (KnowRob also counts a
   capability with no dependencies as available; that would grant any robot any undescribed
   capability, so here a capability needs at least one dependency for this rule.)

A component type K is available when one of the robot's components (``subComponent``, the link and
joint tree, and the compositions built on it) is an instance of K.

Rules 1 and 2 are exactly what an OWL-RL closure entails (see knowledge.py); the tests compare them
with owlrl on a small case.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rdflib import BNode, URIRef
from rdflib.namespace import OWL
from rdflib.term import Node

from planner.owl.names import local_name

from .knowledge import Knowledge
from .namespaces import KNOWROB, SRDL_CAP, SRDL_COMP

SUB_ACTION = KNOWROB.subAction
COMPONENT_LINKS = (SRDL_COMP.subComponent, SRDL_COMP.succeedingLink, SRDL_COMP.succeedingJoint, SRDL_COMP.hasComponent)


@dataclass(frozen=True)
class CapabilityReport:
    action: str
    robot: str
    required_capabilities: tuple[str, ...]
    required_components: tuple[str, ...]
    missing_capabilities: tuple[str, ...]
    missing_components: tuple[str, ...]

    @property
    def executable(self) -> bool:
        return not self.missing_capabilities and not self.missing_components

    @property
    def missing(self) -> tuple[str, ...]:
        return self.missing_capabilities + self.missing_components

    def to_dict(self) -> dict[str, Any]:
        return {
            "action": self.action,
            "robot": self.robot,
            "executable": self.executable,
            "required_capabilities": list(self.required_capabilities),
            "required_components": list(self.required_components),
            "missing_capabilities": list(self.missing_capabilities),
            "missing_components": list(self.missing_components),
        }

    def explain(self) -> str:
        if self.executable:
            return f"{local_name(self.robot)} can execute {local_name(self.action)}"
        names = ", ".join(local_name(m) for m in self.missing)
        return (
            f"{local_name(self.robot)} cannot execute {local_name(self.action)}: it lacks {names} "
            f"(required by the recipe or its sub-actions; add them to the robot's SRDL if it has them)"
        )


def named_members(kb: Knowledge, cls: Node) -> list[Node]:
    """A named class as itself; an anonymous intersection as its named members."""
    if isinstance(cls, URIRef):
        return [cls]
    lst = kb.graph.value(cls, OWL.intersectionOf)
    return [m for m in kb.rdf_list(lst) if isinstance(m, URIRef)] if lst is not None else []


def sub_actions(kb: Knowledge, action: Node) -> list[Node]:
    out: list[Node] = []
    for r in kb.restrictions(action, SUB_ACTION, "some"):
        out += named_members(kb, r.filler)
    return out


def _fillers(kb: Knowledge, cls: Node, prop: URIRef) -> list[Node]:
    return [r.filler for r in kb.restrictions(cls, prop, "some") if isinstance(r.filler, URIRef)]


def required(kb: Knowledge, action: Node) -> tuple[set[Node], set[Node]]:
    """(capabilities, component types) the action and all its sub-actions depend on."""
    caps: set[Node] = set()
    comps: set[Node] = set()
    seen: set[Node] = set()
    stack = [action]
    while stack:
        a = stack.pop()
        if a in seen:
            continue
        seen.add(a)
        caps.update(_fillers(kb, a, SRDL_CAP.dependsOnCapability))
        comps.update(_fillers(kb, a, SRDL_COMP.dependsOnComponent))
        stack.extend(sub_actions(kb, a))
    # capabilities required by required capabilities (KnowRob: one level; transitively is the same
    # answer whenever the capability hierarchy is acyclic, and never loops here)
    frontier = list(caps)
    while frontier:
        c = frontier.pop()
        for sub in _fillers(kb, c, SRDL_CAP.dependsOnCapability):
            if sub not in caps:
                caps.add(sub)
                frontier.append(sub)
        comps.update(_fillers(kb, c, SRDL_COMP.dependsOnComponent))
    return caps, comps


class RobotCapabilities:
    """What one robot has, computed once per knowledge set and robot."""

    def __init__(self, kb: Knowledge, robot: Node) -> None:
        self.kb = kb
        self.robot = robot
        self.asserted = self._asserted()
        self.components = self._components()
        self._component_types: set[Node] = set()
        for c in self.components:
            self._component_types |= kb.types(c)
        self._memo: dict[Node, bool] = {}

    def _asserted(self) -> set[Node]:
        kb = self.kb
        out: set[Node] = set()
        for x in kb.graph.objects(self.robot, SRDL_CAP.hasCapability):  # rule 1
            for t in kb.types(x) | ({x} if isinstance(x, URIRef) else set()):
                out |= kb.superclasses(t)
        for t in kb.types(self.robot):  # rule 2, through the robot's classes
            for r in kb.restrictions(t, SRDL_CAP.hasCapability, "some"):
                out |= kb.superclasses(r.filler)
        out.discard(SRDL_CAP.Capability)
        return {c for c in out if not isinstance(c, BNode)}

    def _components(self) -> set[Node]:
        g = self.kb.graph
        seen, stack = {self.robot}, [self.robot]
        while stack:
            x = stack.pop()
            for p in COMPONENT_LINKS:
                for y in g.objects(x, p):
                    if y not in seen:
                        seen.add(y)
                        stack.append(y)
        # compositions (arms, grippers) are built on links of the tree
        for comp in list(g.subjects(SRDL_COMP.baseLinkOfComposition, None)):
            if comp not in seen and any(b in seen for b in g.objects(comp, SRDL_COMP.baseLinkOfComposition)):
                seen.add(comp)
        seen.discard(self.robot)
        return seen

    def has_component(self, comp_type: Node) -> bool:
        return comp_type in self._component_types

    def has(self, cap: Node) -> bool:
        if cap in self.asserted:
            return True
        known = self._memo.get(cap)
        if known is not None:
            return known
        self._memo[cap] = False  # guards cycles in dependsOnCapability
        kb = self.kb
        comps = _fillers(kb, cap, SRDL_COMP.dependsOnComponent)
        subcaps = _fillers(kb, cap, SRDL_CAP.dependsOnCapability)
        ok = (
            cap != SRDL_CAP.Capability
            and kb.is_subclass(cap, SRDL_CAP.Capability)
            and bool(comps or subcaps)
            and all(self.has_component(c) for c in comps)
            and all(self.has(s) for s in subcaps)
        )
        self._memo[cap] = ok
        return ok


def match(kb: Knowledge, action: Node, robot: Node, robot_caps: RobotCapabilities | None = None) -> CapabilityReport:
    """Whether ``robot`` can execute ``action``, and what it misses."""
    rc = robot_caps or RobotCapabilities(kb, robot)
    caps, comps = required(kb, action)
    missing_caps = sorted(str(c) for c in caps if not rc.has(c))
    missing_comps = sorted(str(c) for c in comps if not rc.has_component(c))
    return CapabilityReport(
        str(action),
        str(robot),
        tuple(sorted(map(str, caps))),
        tuple(sorted(map(str, comps))),
        tuple(missing_caps),
        tuple(missing_comps),
    )


def robots_in(kb: Knowledge) -> list[Node]:
    """Robot individuals: instances of knowrob:Robot, or of a class with ``hasCapability`` axioms."""
    found = set(kb.instances(KNOWROB.Robot))
    for r in kb.all_restrictions():
        if r.on_property == SRDL_CAP.hasCapability:
            for cls in kb.subclasses(r.node):
                if isinstance(cls, URIRef):
                    found.update(kb.instances(cls))
    return sorted(found, key=str)


def recipes_in(kb: Knowledge) -> list[Node]:
    """Action classes with sub-actions of their own: the recipes."""
    out: set[Node] = set()
    for r in kb.all_restrictions():
        if r.on_property == SUB_ACTION:
            for cls in kb.direct_subclasses(r.node):
                for c in (
                    [cls]
                    if isinstance(cls, URIRef)
                    else [d for d in kb.direct_subclasses(cls) if isinstance(d, URIRef)]
                ):
                    out.add(c)
    return sorted(out, key=str)
