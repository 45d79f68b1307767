"""Recipe -> task network: the recipe's ``subAction`` restrictions, ordered by its
``orderingConstraints`` (``PartialOrdering-Strict`` individuals with ``occursBeforeInOrdering`` /
``occursAfterInOrdering``), recursively through sub-recipes, each action becoming the task of the
HTN method that decomposes it, with its parameters bound through the method's variable mappings.
"""

from __future__ import annotations

import heapq
from collections.abc import Sequence
from dataclasses import dataclass

from rdflib import URIRef
from rdflib.term import Node

from planner.owl.names import local_name, symbol
from planner.shop.model import TaskAtom
from planner.shop.terms import Term, Var

from .annotations import MethodLink
from .capabilities import named_members
from .errors import AnnotationError, ParameterError, RecipeStructureError, UnannotatedActionsError
from .knowledge import Knowledge
from .namespaces import CORE, KNOWROB
from .parameters import recipe_parameters

SUB_ACTION = KNOWROB.subAction


@dataclass(frozen=True)
class PlannedAction:
    """One step of the task network: the recipe action, the method chosen for it, and its task."""

    action: str
    method: str
    task: TaskAtom
    bindings: tuple[tuple[str, str], ...]  # (property IRI, individual symbol)


def ordered_sub_actions(kb: Knowledge, recipe: Node) -> list[Node]:
    """The recipe's own sub-actions in an order that respects every ordering constraint; ties are
    broken by IRI so the order is reproducible."""
    subs: list[Node] = []
    for r in kb.own_restrictions(recipe, SUB_ACTION):
        if r.kind != "some":
            continue
        for m in named_members(kb, r.filler):
            if m not in subs:
                subs.append(m)
    if not subs:
        return []
    pairs: list[tuple[Node, Node]] = []
    for r in kb.own_restrictions(recipe, KNOWROB.orderingConstraints):
        orders = [r.filler] if r.kind == "value" else []
        for o in orders:
            before = kb.graph.value(o, KNOWROB.occursBeforeInOrdering)
            after = kb.graph.value(o, KNOWROB.occursAfterInOrdering)
            for end in (before, after):
                if end is None or end not in subs:
                    raise RecipeStructureError(
                        f"recipe {recipe}: ordering constraint {o} refers to {end}, which is not one of its "
                        f"sub-actions ({', '.join(local_name(s) for s in subs)}); fix the constraint or add "
                        f"a 'subAction some {local_name(end) if end is not None else '?'}' restriction"
                    )
            assert before is not None and after is not None  # both are sub-actions (checked above)
            pairs.append((before, after))
    succ: dict[Node, set[Node]] = {s: set() for s in subs}
    indeg = {s: 0 for s in subs}
    for b, a in pairs:
        if a not in succ[b]:
            succ[b].add(a)
            indeg[a] += 1
    ready = [str(s) for s in subs if indeg[s] == 0]
    heapq.heapify(ready)
    by_name = {str(s): s for s in subs}
    out = []
    while ready:
        s = by_name[heapq.heappop(ready)]
        out.append(s)
        for a in succ[s]:
            indeg[a] -= 1
            if indeg[a] == 0:
                heapq.heappush(ready, str(a))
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
    missing: list[tuple[str, str]] = []  # (property, action) the bind pass cannot fill, for one error
    network = _network(kb, recipe, links, robot, params, environment_members, 0, [], missing, bind=True)
    if missing:
        specs = {s.prop: s for s in recipe_parameters(kb, recipe, environment_members)}
        problems = []
        for prop in dict.fromkeys(p for p, _ in missing):
            actions = ", ".join(dict.fromkeys(local_name(a) for p, a in missing if p == prop))
            spec = specs.get(prop)
            wanted = (
                f"a {spec.type_text()}; {spec.candidates_text()}" if spec else "a value (the recipe does not type it)"
            )
            problems.append(
                f"{local_name(prop)} ({prop}) is not given and the map has no single individual that fits; "
                f"{actions} need(s) {wanted}; pass --param {local_name(prop)}=IRI"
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
    missing: list[tuple[str, str]],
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
    missing: list[tuple[str, str]],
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
        for r in kb.restrictions(action, p, "value"):
            value = r.filler
        if value is None and p == CORE.performedBy:
            value = robot
        if value is None:
            value = params.get(prop)
        if value is None:
            value = _infer(kb, action, p, members)
        if value is None:
            missing.append((prop, str(action)))
            args.append(a)  # a placeholder: the network is refused with every missing value
            continue
        args.append(symbol(value))
        bindings.append((prop, symbol(value)))
    return PlannedAction(str(action), link.iri, TaskAtom(link.head[0], tuple(args)), tuple(bindings))
