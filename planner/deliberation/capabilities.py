"""Capability matching ported from KnowRob's ``mod_srdl/prolog/srdl2.pl`` (knowrob/knowrob), predicate
by predicate; each function names the predicate it mirrors.

What KnowRob does, and therefore what this module does:

- ``required_cap_for_action``: the ``dependsOnCapability`` values of the action's restrictions (its own
  and its superclasses', KnowRob's ``class_properties``) and of every sub-action reached through
  ``knowrob:subAction`` restrictions, recursively. A required capability's own ``dependsOnCapability``
  values are *not* required: they only matter when the capability is not asserted (rule 3 below).
- ``required_comp_for_action``: the ``dependsOnComponent`` values of the action and its sub-actions,
  and those of every required capability (one level, with inheritance).
- ``cap_available_on_robot``: a capability C is available when (1) the robot, an instance of
  ``knowrob:Robot``, has a ``hasCapability`` value that is C or a subclass of C; or (2) a class of the
  robot that is a subclass of ``knowrob:Robot`` has a ``hasCapability some C'`` restriction (own or
  inherited) with C' a subclass of C, C below ``srdl2-cap:Capability`` and not ``Capability`` itself;
  or (3) C is below ``Capability`` (not itself) and every component it depends on is available and every
  capability it depends on is available (recursively). Rule 3 is vacuously true for a capability with no
  dependencies at all: KnowRob grants such a capability to every robot, and so does this port.
- ``comp_type_available``: the robot has a ``sub_component`` that is an instance of the type.
- ``sub_component``: KnowRob's ``owl_has(Super, subComponent, Sub)``: one ``subComponent`` step, or a
  chain of the transitive ``successorInKinematicChain`` and its sub-properties (``succeedingLink``,
  ``succeedingJoint``, ``endLinkOfComposition``); ``subComponent`` itself is not transitive.
- ``action_feasible_on_robot``: no missing capability and no missing component.

Where KnowRob would loop (a cycle of ``dependsOnCapability`` or ``subAction``), this port stops: a
capability whose availability depends on itself is not available through rule 3, and a sub-action met
twice is read once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rdflib import URIRef
from rdflib.namespace import OWL, RDF, RDFS
from rdflib.term import Node

from planner.owl.names import local_name

from .knowledge import Knowledge
from .namespaces import KNOWROB, SRDL_CAP, SRDL_COMP

SUB_ACTION = KNOWROB.subAction
_KINEMATIC_CHAIN = SRDL_COMP.successorInKinematicChain


@dataclass(frozen=True)
class CapabilityReport:
    action: str
    robot: str
    required_capabilities: tuple[str, ...]
    required_components: tuple[str, ...]
    missing_capabilities: tuple[str, ...]
    missing_components: tuple[str, ...]
    note: str = ""  # why nothing of the robot was recognised, when that is the case (see vocabulary_problem)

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
            "note": self.note,
        }

    def explain(self) -> str:
        if self.executable:
            return f"{local_name(self.robot)} can execute {local_name(self.action)}"
        parts = []
        if self.missing_capabilities:
            parts.append("the capabilities " + ", ".join(local_name(m) for m in self.missing_capabilities))
        if self.missing_components:
            parts.append("components of type " + ", ".join(local_name(m) for m in self.missing_components))
        return (self.note + "; " if self.note else "") + (
            f"{local_name(self.robot)} cannot execute {local_name(self.action)}: it lacks {' and '.join(parts)} "
            f"(required by the recipe, its sub-actions or their capabilities, as KnowRob's srdl2 reads them; "
            f"a capability is available when the robot's SRDL asserts it with srdl2-cap:hasCapability or "
            f"when the components it depends on are srdl2-comp:subComponent of the robot)"
        )


def named_members(kb: Knowledge, cls: Node) -> list[Node]:
    """A named class as itself; an anonymous intersection as its named members."""
    if isinstance(cls, URIRef):
        return [cls]
    lst = kb.graph.value(cls, OWL.intersectionOf)
    return [m for m in kb.rdf_list(lst) if isinstance(m, URIRef)] if lst is not None else []


def sub_properties(kb: Knowledge, prop: Node) -> frozenset[Node]:
    """``rdfs_subproperty_of(Sub, Prop)``: ``prop`` and every property below it."""
    seen = {prop}
    stack = [prop]
    while stack:
        for s in kb.graph.subjects(RDFS.subPropertyOf, stack.pop()):
            if s not in seen:
                seen.add(s)
                stack.append(s)
    return frozenset(seen)


def class_properties(kb: Knowledge, cls: Node, prop: Node) -> list[Node]:
    """KnowRob's ``class_properties(Class, Prop, Val)`` (knowrob_owl.pl): the values of the
    ``someValuesFrom`` and ``hasValue`` restrictions on ``prop`` or a sub-property of it that ``cls`` or
    one of its superclasses (through ``subClassOf``, ``equivalentClass`` and intersections) is below."""
    props = sub_properties(kb, prop)
    out: list[Node] = []
    for r in kb.restrictions(cls):
        if r.on_property in props and r.kind in ("some", "value") and r.filler not in out:
            out.append(r.filler)
    return out


def sub_actions(kb: Knowledge, action: Node) -> list[Node]:
    """The named classes of the action's ``subAction some X`` restrictions (the recipe's steps)."""
    out: list[Node] = []
    for r in kb.restrictions(action, SUB_ACTION, "some"):
        out += named_members(kb, r.filler)
    return out


def plan_subevents_recursive(kb: Knowledge, plan: Node) -> list[Node]:
    """srdl2.pl's ``plan_subevents_recursive(Plan, SubAction)``: every ``subAction`` value of the plan,
    and theirs, recursively (each read once)."""
    out: list[Node] = []
    seen = {plan}
    stack = [plan]
    while stack:
        for sub in class_properties(kb, stack.pop(), SUB_ACTION):
            if sub not in seen:
                seen.add(sub)
                out.append(sub)
                stack.append(sub)
    return out


def required_cap_for_action(kb: Knowledge, action: Node) -> list[Node]:
    """srdl2.pl's ``required_cap_for_action(Action, Cap)``."""
    out: list[Node] = []
    for a in [action, *plan_subevents_recursive(kb, action)]:
        for c in class_properties(kb, a, SRDL_CAP.dependsOnCapability):
            if c not in out:
                out.append(c)
    return out


def required_comp_for_action(kb: Knowledge, action: Node, caps: list[Node] | None = None) -> list[Node]:
    """srdl2.pl's ``required_comp_for_action(Action, Comp)``: the action's and its sub-actions' component
    dependencies, and those of each required capability (one level)."""
    out: list[Node] = []
    for a in [action, *plan_subevents_recursive(kb, action)]:
        for c in class_properties(kb, a, SRDL_COMP.dependsOnComponent):
            if c not in out:
                out.append(c)
    for cap in required_cap_for_action(kb, action) if caps is None else caps:
        for c in class_properties(kb, cap, SRDL_COMP.dependsOnComponent):
            if c not in out:
                out.append(c)
    return out


def kinematic_successors(kb: Knowledge, start: Node) -> set[Node]:
    """``owl_has(Start, successorInKinematicChain, X)``: chains of the transitive
    ``successorInKinematicChain`` and its sub-properties (``succeedingLink``, ``succeedingJoint``,
    ``endLinkOfComposition``), ``start`` left out."""
    g = kb.graph
    chain = sub_properties(kb, _KINEMATIC_CHAIN)
    seen = {start}
    stack = [start]
    while stack:
        x = stack.pop()
        for p in chain:
            for y in g.objects(x, p):
                if y not in seen:
                    seen.add(y)
                    stack.append(y)
    return seen - {start}


def sub_components(kb: Knowledge, robot: Node) -> set[Node]:
    """srdl2.pl's ``sub_component(Robot, Sub)`` = ``owl_has(Robot, subComponent, Sub)``: the values of
    ``subComponent`` and of its non-chain sub-properties (one step: ``subComponent`` is not transitive),
    and the kinematic chain from the robot (:func:`kinematic_successors`)."""
    found: set[Node] = set()
    for p in sub_properties(kb, SRDL_COMP.subComponent) - sub_properties(kb, _KINEMATIC_CHAIN):
        found.update(kb.graph.objects(robot, p))
    return found | kinematic_successors(kb, robot)


class RobotCapabilities:
    """What one robot has (srdl2.pl's ``cap_available_on_robot`` and ``comp_type_available``), computed
    once per knowledge set and robot."""

    def __init__(self, kb: Knowledge, robot: Node) -> None:
        self.kb = kb
        self.robot = robot
        self.is_robot = kb.is_instance(robot, KNOWROB.Robot)
        self.asserted = self._asserted()
        self.components = self.sub_components()
        self._component_types: set[Node] = set()
        for c in self.components:
            self._component_types |= kb.types(c)
        self._memo: dict[Node, bool] = {}

    def _asserted(self) -> set[Node]:
        """Capabilities available by rules 1 and 2 of ``cap_available_on_robot``: every superclass of an
        asserted capability (``Capability`` itself left out, as KnowRob's rule 2 does)."""
        kb = self.kb
        out: set[Node] = set()
        if self.is_robot:  # rule 1: owl_has(Robot, hasCapability, SubCap), owl_subclass_of(SubCap, Cap)
            for p in sub_properties(kb, SRDL_CAP.hasCapability):
                for x in kb.graph.objects(self.robot, p):
                    out |= kb.superclasses(x)
        # rule 2: a robot class below knowrob:Robot with class_properties(RobotClass, hasCapability, SubCap)
        for t in kb.types(self.robot):
            if t != KNOWROB.Robot and kb.is_subclass(t, KNOWROB.Robot):
                for sub in class_properties(kb, t, SRDL_CAP.hasCapability):
                    out |= {c for c in kb.superclasses(sub) if kb.is_subclass(c, SRDL_CAP.Capability)}
        out.discard(SRDL_CAP.Capability)
        return {c for c in out if isinstance(c, URIRef)}

    def sub_components(self) -> set[Node]:
        """srdl2.pl's ``sub_component(Robot, Sub)`` (see :func:`sub_components`)."""
        return sub_components(self.kb, self.robot)

    def has_component(self, comp_type: Node) -> bool:
        """srdl2.pl's ``comp_type_available(Robot, CompT)``."""
        return comp_type in self._component_types

    def has(self, cap: Node) -> bool:
        """srdl2.pl's ``cap_available_on_robot(Cap, Robot)``."""
        if cap in self.asserted:
            return True
        known = self._memo.get(cap)
        if known is not None:
            return known
        self._memo[cap] = False  # a capability that depends on itself is not available through rule 3
        kb = self.kb
        ok = (
            self.is_robot
            and cap != SRDL_CAP.Capability
            and kb.is_subclass(cap, SRDL_CAP.Capability)
            and all(self.has_component(c) for c in class_properties(kb, cap, SRDL_COMP.dependsOnComponent))
            and all(self.has(s) for s in class_properties(kb, cap, SRDL_CAP.dependsOnCapability))
        )
        self._memo[cap] = ok
        return ok


KNOWN_SRDL = (
    "http://ias.cs.tum.edu/kb/srdl2-cap.owl#",
    "http://ias.cs.tum.edu/kb/srdl2-comp.owl#",
    "http://knowrob.org/kb/srdl2-cap.owl#",
    "http://knowrob.org/kb/srdl2-comp.owl#",
)


def _namespace(iri: Node) -> str:
    text = str(iri)
    cut = max(text.rfind("#"), text.rfind("/"))
    return text[: cut + 1]


def vocabulary_problem(kb: Knowledge, rc: RobotCapabilities) -> str:
    """A message naming the vocabulary found, when the robot has neither a capability nor a component that
    KnowRob's SRDL vocabulary describes (so every requirement is "missing" for a reason the person must see
    first); "" otherwise."""
    if rc.asserted or rc.components:
        return ""
    g = kb.graph
    found: set[str] = set()
    for p, o in g.predicate_objects(rc.robot):
        if not str(p).startswith(("http://www.w3.org/",)):
            found.add(_namespace(p))
        if p == RDF.type and isinstance(o, URIRef):
            for r in kb.restrictions(o):
                found.add(_namespace(r.on_property))
    found -= {""}
    shown = ", ".join(sorted(found)) or "none (the robot individual has no properties)"
    return (
        f"the SRDL of {local_name(rc.robot)} uses no term of KnowRob's SRDL vocabulary: its properties are in "
        f"{shown}; expected srdl2-cap:hasCapability and srdl2-comp:subComponent / succeedingLink in "
        f"{' or '.join(KNOWN_SRDL[:2])} (or the later {' or '.join(KNOWN_SRDL[2:])})"
    )


def match(kb: Knowledge, action: Node, robot: Node, robot_caps: RobotCapabilities | None = None) -> CapabilityReport:
    """srdl2.pl's ``action_feasible_on_robot(Action, Robot)``, with ``missing_cap_for_action`` and
    ``missing_comp_for_action`` as the lists of what is missing."""
    rc = robot_caps or RobotCapabilities(kb, robot)
    caps = required_cap_for_action(kb, action)
    comps = required_comp_for_action(kb, action, caps)
    return CapabilityReport(
        str(action),
        str(robot),
        tuple(sorted(map(str, caps))),
        tuple(sorted(map(str, comps))),
        tuple(sorted(str(c) for c in caps if not rc.has(c))),
        tuple(sorted(str(c) for c in comps if not rc.has_component(c))),
        vocabulary_problem(kb, rc),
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
