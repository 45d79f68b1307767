"""Recipe -> task network: the recipe's ``subAction`` restrictions, ordered by its
``orderingConstraints`` (``PartialOrdering-Strict`` individuals with ``occursBeforeInOrdering`` /
``occursAfterInOrdering``), recursively through sub-recipes, each action becoming the task of the
HTN method that decomposes it, with its parameters bound through the method's variable mappings.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence
from dataclasses import dataclass

from rdflib import BNode, URIRef
from rdflib.namespace import OWL, RDF, RDFS
from rdflib.term import Node

from planner.owl.names import local_name, symbol
from planner.shop.model import TaskAtom
from planner.shop.terms import Term, Var

from .annotations import MethodLink
from .capabilities import named_members, sub_properties
from .errors import AnnotationError, ParameterError, RecipeStructureError, UnannotatedActionsError
from .knowledge import Knowledge
from .namespaces import CORE, KNOWROB
from .parameters import recipe_parameters

SUB_ACTION = KNOWROB.subAction
SUB_EVENTS = KNOWROB.subEvents


@dataclass(frozen=True)
class PlannedAction:
    """One step of the task network: the recipe action, the method chosen for it, and its task."""

    action: str
    method: str
    task: TaskAtom
    bindings: tuple[tuple[str, str], ...]  # (property IRI, individual symbol)


def _sub_action_properties(kb: Knowledge) -> frozenset[Node]:
    """``knowrob:subAction`` with its sub-properties (KnowRob's ``class_properties`` reads those), and
    ``knowrob:subEvents``, its super-property, which the recipes KnowRob imported from ehow.com state
    (``set_a_table.owl``: ``subEvents some PuttingSomethingSomewhere1`` ...; KnowRob's ehow importer's
    ``plan_subevents`` reads every ``someValuesFrom`` of the plan's intersection)."""
    return sub_properties(kb, SUB_ACTION) | {SUB_EVENTS}


def stated_sub_actions(kb: Knowledge, recipe: Node) -> list[Node]:
    """The recipe's own sub-actions in the order the recipe states them: KnowRob's ``plan_subevents``
    collects them with ``findall`` in document order, and an RDF collection (``owl:intersectionOf``,
    ``rdf:parseType="Collection"``) keeps that order; separate ``subClassOf`` axioms, which RDF does not
    order, come by IRI. Inherited restrictions (those of named superclasses) are not the recipe's."""
    table = {r.node: r for r in kb.all_restrictions()}
    props = _sub_action_properties(kb)
    g = kb.graph
    out: list[Node] = []
    seen: set[Node] = set()

    def visit(node: Node) -> None:
        if node in seen:
            return
        seen.add(node)
        r = table.get(node)
        if r is not None:
            if r.kind == "some" and r.on_property in props:
                for m in named_members(kb, r.filler):
                    if m not in out and m != recipe:
                        out.append(m)
            return
        if not isinstance(node, BNode) and node != recipe:
            return  # a named superclass: its restrictions are inherited, not the recipe's own
        lst = g.value(node, OWL.intersectionOf)
        for member in kb.rdf_list(lst):
            visit(member)
        if node == recipe:
            supers = set(g.objects(node, RDFS.subClassOf)) | set(g.objects(node, OWL.equivalentClass))
            for d in sorted(supers, key=lambda n: (isinstance(n, BNode), str(n))):
                visit(d)

    visit(recipe)
    return out


def _ordering_pairs(kb: Knowledge, recipe: Node, subs: list[Node]) -> list[tuple[Node, Node]]:
    """(before, after) pairs among ``subs``, as KnowRob's ``compare_actions_partial_order`` finds them:
    any ``PartialOrdering-Strict`` whose ``occursBeforeInOrdering`` and ``occursAfterInOrdering`` are two
    of the sub-actions. A constraint of the recipe that names a class described nowhere (a typo) is refused;
    one that names a defined class which is not a sub-action of this recipe orders nothing, as in KnowRob
    (flavoi's ``serve_drink.owl`` orders ``GraspBottle`` while its sub-action is ``GraspObjectWithRightGripper``)."""
    g = kb.graph
    members = set(subs)
    for r in kb.own_restrictions(recipe, KNOWROB.orderingConstraints):
        if r.kind != "value":
            continue
        o = r.filler
        for end in (g.value(o, KNOWROB.occursBeforeInOrdering), g.value(o, KNOWROB.occursAfterInOrdering)):
            if end is None or (end not in members and (end, None, None) not in g):
                raise RecipeStructureError(
                    f"recipe {recipe}: ordering constraint {o} refers to {end}, which is not one of its "
                    f"sub-actions ({', '.join(local_name(s) for s in subs)}) and is described nowhere; fix the "
                    f"constraint or add a 'subAction some {local_name(end) if end is not None else '?'}' restriction"
                )
    pairs = []
    for o in sorted(set(g.subjects(KNOWROB.occursBeforeInOrdering, None)), key=str):
        for before in g.objects(o, KNOWROB.occursBeforeInOrdering):
            for after in g.objects(o, KNOWROB.occursAfterInOrdering):
                if before in members and after in members and before != after:
                    pairs.append((before, after))
    return pairs


def ordered_sub_actions(kb: Knowledge, recipe: Node) -> list[Node]:
    """The recipe's own sub-actions in an order that respects every ordering constraint between them
    (KnowRob's ``plan_subevents``: ``predsort`` with ``compare_actions_partial_order``); actions the
    constraints leave unordered keep the order the recipe states them in (KnowRob's default)."""
    subs = stated_sub_actions(kb, recipe)
    if not subs:
        return []
    position = {s: i for i, s in enumerate(subs)}
    succ: dict[Node, set[Node]] = {s: set() for s in subs}
    indeg = {s: 0 for s in subs}
    for b, a in _ordering_pairs(kb, recipe, subs):
        if a not in succ[b]:
            succ[b].add(a)
            indeg[a] += 1
    ready = [(position[s], s) for s in subs if indeg[s] == 0]
    heapq.heapify(ready)
    out = []
    while ready:
        _, s = heapq.heappop(ready)
        out.append(s)
        for a in sorted(succ[s], key=position.__getitem__):
            indeg[a] -= 1
            if indeg[a] == 0:
                heapq.heappush(ready, (position[a], a))
    if len(out) != len(subs):
        stuck = sorted(local_name(s) for s in subs if s not in out)
        raise RecipeStructureError(
            f"recipe {recipe}: its ordering constraints form a cycle among {', '.join(stuck)}; "
            f"remove one occursBeforeInOrdering/occursAfterInOrdering pair"
        )
    return out


def _method_for(kb: Knowledge, action: Node, links: tuple[MethodLink, ...]) -> MethodLink | None:
    supers = kb.superclasses(action)
    candidates = [link for link in links for c in link.decomposes if URIRef(c) in supers]
    if not candidates:
        return None

    # the most specific concept wins (a method for PickingUpAnObject beats one for Action)
    def depth(link: MethodLink) -> int:
        return max(len(kb.superclasses(URIRef(c))) for c in link.decomposes if URIRef(c) in supers)

    return max(candidates, key=lambda link: (depth(link), link.platform_specific, -len(link.iri)))


def _is_individual(kb: Knowledge, node: Node) -> bool:
    """An individual used where OWL wants a class: KnowRob's recipes state their designators so
    (``toLocation some robotPose-grasping1``, a ``knowrob:Point2D``)."""
    g = kb.graph
    if not isinstance(node, URIRef) or (node, RDFS.subClassOf, None) in g or (node, OWL.equivalentClass, None) in g:
        return False
    types = [t for t in g.objects(node, RDF.type) if isinstance(t, URIRef)]
    return bool(types) and not any(t in (OWL.Class, RDFS.Class, OWL.Restriction) for t in types)


def _designator_value(kb: Knowledge, action: Node, prop: URIRef, members: Sequence[URIRef]) -> tuple[Node | None, str]:
    """The value a recipe's designator gives ``prop`` of ``action``: ``prop some D`` with D an individual
    (KnowRob's ``action_toLocation`` reads it so). D itself when the map has it; else the one individual of
    the map D is stated relative to (``robotPose-grasping1 inReachOf bottle1``: where ``bottle1`` is in
    reach; ``handPose-graspObject inCenterOf bottle1``: at ``bottle1``); D itself when the recipe relates it
    to nothing (a pose of the robot's own, like serve_drink's ``parkingpose``: the annotations decide what
    it means). (None, why) when it is relative to individuals the map does not have."""
    member_set = set(members)
    for r in kb.restrictions(action, prop, "some"):
        d = r.filler
        if not _is_individual(kb, d):
            continue
        if d in member_set:
            return d, ""
        anchors = sorted({o for _, o in kb.graph.predicate_objects(d) if o in member_set}, key=str)
        if len(anchors) == 1:
            return anchors[0], ""
        related = sorted({str(o) for p, o in kb.graph.predicate_objects(d) if isinstance(o, URIRef) and p != RDF.type})
        if anchors:
            return None, (
                f"the recipe's designator {local_name(d)} ({d}) is relative to several individuals of the map "
                f"({', '.join(local_name(a) for a in anchors)}); "
            )
        if not related:  # a pose of the robot's own (serve_drink's parkingpose): the designator itself
            return d, ""
        return None, (
            f"the recipe's designator {local_name(d)} ({d}) is not in the map and the recipe relates it to "
            f"{', '.join(local_name(o) for o in related)}, none in this map; "
        )
    return None, ""


def _infer(kb: Knowledge, action: Node, prop: URIRef, environment_members: Sequence[URIRef]) -> URIRef | None:
    """A parameter the operator left open, when the map has exactly one candidate for it."""
    for r in kb.restrictions(action, prop, "some"):
        found = [m for m in environment_members if kb.is_instance(m, r.filler)]
        if len(found) == 1:
            return found[0]
    return None


def task_network(
    kb: Knowledge,
    recipe: Node,
    links: tuple[MethodLink, ...],
    *,
    robot: URIRef,
    params: dict[str, URIRef],
    environment_members: Sequence[URIRef] = (),
) -> list[PlannedAction]:
    """The ordered tasks for ``recipe``. ``params`` maps property IRIs to individuals. Every action
    without an HTN method is collected first and refused in one :class:`UnannotatedActionsError`."""
    unannotated: list[str] = []
    _network(kb, recipe, links, robot, params, environment_members, 0, unannotated, [], bind=False)
    if unannotated:
        raise UnannotatedActionsError(str(recipe), list(dict.fromkeys(unannotated)))
    missing: list[tuple[str, str, str]] = []  # (property, action, why) the bind pass cannot fill, for one error
    network = _network(kb, recipe, links, robot, params, environment_members, 0, [], missing, bind=True)
    if missing:
        specs = {s.prop: s for s in recipe_parameters(kb, recipe, environment_members)}
        problems = []
        for prop in dict.fromkeys(p for p, _, _ in missing):
            actions = ", ".join(dict.fromkeys(local_name(a) for p, a, _ in missing if p == prop))
            why = "".join(dict.fromkeys(w for p, _, w in missing if p == prop and w))
            spec = specs.get(prop)
            wanted = (
                f"a {spec.type_text()}; {spec.candidates_text()}" if spec else "a value (the recipe does not type it)"
            )
            problems.append(
                f"{local_name(prop)} ({prop}) is not given and the map has no single individual that fits; "
                f"{why}{actions} need(s) {wanted}; pass --param {local_name(prop)}=IRI"
            )
        raise ParameterError.of(problems)
    return network


def _network(
    kb: Knowledge,
    recipe: Node,
    links: tuple[MethodLink, ...],
    robot: URIRef,
    params: dict[str, URIRef],
    members: Sequence[URIRef],
    depth: int,
    unannotated: list[str],
    missing: list[tuple[str, str, str]],
    *,
    bind: bool,
) -> list[PlannedAction]:
    """The first pass (``bind=False``) only collects the actions without a method (in ``unannotated``); the
    second binds, collecting the parameters it cannot fill in ``missing``."""
    if depth > 32:
        raise RecipeStructureError(
            f"recipe {recipe}: sub-recipes nest deeper than 32 levels (a recipe containing itself?)"
        )
    own = _method_for(kb, recipe, links) if depth > 0 else None
    subs = [] if own else ordered_sub_actions(kb, recipe)
    if not subs:
        link = own or _method_for(kb, recipe, links)
        if link is None:
            unannotated.append(str(recipe))
            return []
        return [_bind(kb, recipe, link, robot, params, members, missing)] if bind else []
    out: list[PlannedAction] = []
    for sub in subs:
        link = _method_for(kb, sub, links)
        if link is not None:
            if bind:
                out.append(_bind(kb, sub, link, robot, params, members, missing))
        elif ordered_sub_actions(kb, sub):
            out += _network(kb, sub, links, robot, params, members, depth + 1, unannotated, missing, bind=bind)
        else:
            unannotated.append(str(sub))
    return out


def _bind(
    kb: Knowledge,
    action: Node,
    link: MethodLink,
    robot: URIRef,
    params: dict[str, URIRef],
    members: Sequence[URIRef],
    missing: list[tuple[str, str, str]],
) -> PlannedAction:
    by_var: dict[str, str] = {}
    for prop, var in link.mappings:
        by_var.setdefault(var, prop)
    args: list[Term] = []
    bindings: list[tuple[str, str]] = []
    for a in link.head[1:]:
        if not isinstance(a, Var):
            args.append(a)
            continue
        mapped = by_var.get(a.name)
        if mapped is None:
            raise AnnotationError(
                f"{link.iri}: head variable {a.name} has no plan:VariableMapping, so the recipe action "
                f"{local_name(action)} cannot fill it; map it from a recipe property"
            )
        prop = mapped
        p = URIRef(prop)
        value: Node | None = None
        why = ""
        for r in kb.restrictions(action, p, "value"):
            value = r.filler
        if value is None:
            value, why = _designator_value(kb, action, p, members)
        if value is None and p == CORE.performedBy:
            value = robot
        if value is None:
            value = params.get(prop)
        if value is None:
            value = _infer(kb, action, p, members)
        if value is None:
            missing.append((prop, str(action), why))
            args.append(a)  # a placeholder: the network is refused with every missing value
            continue
        args.append(symbol(value))
        bindings.append((prop, symbol(value)))
    return PlannedAction(str(action), link.iri, TaskAtom(link.head[0], tuple(args)), tuple(bindings))
