"""HTN annotations in the plan ontology -> a SHOP2 domain (:class:`planner.shop.Domain`) for one robot.

Operators, methods and axioms are individuals of ``plan:Operator``/``plan:Method``/``plan:Axiom``.
An element with ``plan:forPlatform C`` is for robots of class C only, and for such a robot it replaces
the common elements with the same name: swapping the robot swaps decompositions, never the recipe.

The domain is built as the planner's own model, the terms it would read from SHOP2 text: an atom is
``(name args...)``, a variable ``?name``, a precondition a list of goals (or ``(:first ...)``), a
connective ``(and ...)``, ``(or ...)``, ``(not x)``, ``(imply a b)``, ``(forall (?v ...) a b)``.  Each
element keeps the IRI of its annotation, so that the planner's messages name it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

from rdflib import Literal, URIRef
from rdflib.namespace import RDF
from rdflib.term import Node

from planner.owl.names import local_name, symbol
from planner.shop.model import EMPTY_TASKS, Atom, Axiom, Branch, Domain, Method, Operator, TaskAtom, TaskList
from planner.shop.terms import Term, Var

from .errors import AnnotationError
from .knowledge import Knowledge
from .namespaces import PLAN


@dataclass(frozen=True)
class MethodLink:
    """What the task-network compiler needs of a method: its head, the concept it decomposes, and
    which recipe property fills which head variable."""

    iri: str
    head: Atom
    decomposes: tuple[str, ...]
    mappings: tuple[tuple[str, str], ...]  # (property IRI, variable name, e.g. "?robot")
    platform_specific: bool


@dataclass(frozen=True)
class CompiledDomain:
    domain: Domain
    links: tuple[MethodLink, ...]
    operator_names: frozenset[str]


class AnnotationReader:
    def __init__(self, kb: Knowledge) -> None:
        self.kb = kb

    # -- terms and expressions -------------------------------------------------------------------
    def term(self, node: Node, where: str) -> Term:
        g = self.kb.graph
        name = g.value(node, PLAN.variableName)
        if name is not None:
            return Var("?" + str(name).lstrip("?").lower())
        if isinstance(node, Literal):
            value = node.toPython()
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                return value
            return str(value).lower()
        if isinstance(node, URIRef):
            return symbol(node)
        if g.value(node, PLAN.predicateName) is not None:
            # a nested atom is a Lisp expression, for the arithmetic of eval/call/assign goals:
            # (call <= (+ ?now ?duration) ?until)
            return self.atom(node, where)
        raise AnnotationError(
            f"{where}: an argument is a blank node that is neither a plan:Variable, a constant nor a "
            f"plan:PlannerPredicate (a nested expression)"
        )

    def atom(self, node: Node, where: str) -> Atom:
        g = self.kb.graph
        name = g.value(node, PLAN.predicateName)
        if name is None:
            raise AnnotationError(f"{where}: expected a plan:PlannerPredicate with plan:predicateName, found {node}")
        args = tuple(self.term(a, where) for a in self.kb.rdf_list(g.value(node, PLAN.hasArguments)))
        return (str(name).lower(), *args)

    def expression(self, node: Node, where: str) -> Term:
        """A goal: an atom, or a connective over goals."""
        g = self.kb.graph
        if g.value(node, PLAN.predicateName) is not None:
            return self.atom(node, where)
        types = set(g.objects(node, RDF.type))
        operands = tuple(self.expression(o, where) for o in self.kb.rdf_list(g.value(node, PLAN.hasOperand)))
        if PLAN.And in types:
            return ("and", *operands) if operands else ()
        if PLAN.Or in types:
            return ("or", *operands)
        if PLAN.FirstSatisfier in types:
            return (":first", *operands)
        if PLAN.Not in types:
            if len(operands) != 1:
                raise AnnotationError(f"{where}: plan:Not needs exactly one operand, found {len(operands)}")
            return ("not", operands[0])
        if PLAN.Imply in types:
            if len(operands) != 2:
                raise AnnotationError(f"{where}: plan:Imply needs two operands (condition, consequent)")
            return ("imply", *operands)
        if PLAN.ForAll in types:
            if len(operands) != 2:
                raise AnnotationError(f"{where}: plan:ForAll needs two operands (condition, consequent)")
            vs = tuple(self.term(v, where) for v in self.kb.rdf_list(g.value(node, PLAN.boundVariables)))
            return ("forall", vs, *operands)
        raise AnnotationError(
            f"{where}: {node} is neither a plan:PlannerPredicate nor a plan:And/Or/Not/Imply/ForAll/"
            f"FirstSatisfier expression; give it a type or a plan:predicateName"
        )

    def precondition(self, node: Node, where: str) -> Term:
        """SHOP2's precondition: the list of goals of a conjunction (``()`` when there is none),
        ``((:first ...))`` for a first-satisfier expression, otherwise a list of the one goal."""
        pre = self.kb.graph.value(node, PLAN.hasPrecondition)
        if pre is None:
            return ()
        goal = self.expression(pre, where)
        if isinstance(goal, tuple) and goal[:1] == ("and",):
            return goal[1:]
        return (goal,) if goal != () else ()

    def atom_list(self, node: Node, prop: URIRef, where: str) -> tuple[Atom, ...]:
        return tuple(self.atom(a, where) for a in self.kb.rdf_list(self.kb.graph.value(node, prop)))

    def head(self, node: Node, where: str) -> Atom:
        h = self.kb.graph.value(node, PLAN.hasHead)
        if h is None:
            raise AnnotationError(f"{where}: has no plan:hasHead (the operator, task or axiom atom)")
        return self.atom(h, where)

    def branches(self, node: Node, where: str, *, with_subtasks: bool) -> tuple[Branch, ...]:
        out = []
        for i, b in enumerate(self.kb.rdf_list(self.kb.graph.value(node, PLAN.hasBranches))):
            name = self.kb.graph.value(b, PLAN.branchName)
            label = str(name).lower() if name is not None else f"branch{i + 1}"
            bwhere = f"{where} branch {label}"
            tasks = None
            if with_subtasks:
                subtasks = tuple(TaskAtom(a[0], a[1:]) for a in self.atom_list(b, PLAN.hasSubtasks, bwhere))
                tasks = TaskList(True, subtasks) if subtasks else EMPTY_TASKS
            out.append(Branch(label, self.precondition(b, bwhere), tasks))
        if not out:
            raise AnnotationError(f"{where}: has no plan:hasBranches (an ordered list of plan:MethodBranch)")
        return tuple(out)

    # -- elements --------------------------------------------------------------------------------
    def operator(self, node: Node) -> Operator:
        where = str(node)
        cost = self.kb.literal(node, PLAN.hasCost, 1.0)
        try:
            cost = float(cost)
        except (TypeError, ValueError):
            raise AnnotationError(
                f"{where}: plan:hasCost {str(cost)!r} is not a number (an xsd:double, e.g. 1.0)"
            ) from None
        head = self.head(node, where)
        if not head[0].startswith("!"):
            raise AnnotationError(f"{where}: an operator's head must start with '!' (found {head[0]})")
        return Operator(
            head,
            self.precondition(node, where),
            self.atom_list(node, PLAN.hasDeleteEffects, where),
            self.atom_list(node, PLAN.hasAddEffects, where),
            cost,
            origin=where,
        )

    def method(self, node: Node) -> Method:
        where = str(node)
        head = self.head(node, where)
        if head[0].startswith("!"):
            raise AnnotationError(
                f"{where}: a method's head names a task, which must not start with '!' (found {head[0]}: "
                f"that marks operators)"
            )
        return Method(head, self.branches(node, where, with_subtasks=True), origin=where)

    def axiom(self, node: Node) -> Axiom:
        where = str(node)
        return Axiom(self.head(node, where), self.branches(node, where, with_subtasks=False), origin=where)

    def link(self, node: Node, method: Method, specific: bool) -> MethodLink:
        g = self.kb.graph
        mappings = []
        for m in sorted(g.objects(node, PLAN.hasVariableMapping), key=str):
            prop, var = g.value(m, PLAN.mappedFrom), g.value(m, PLAN.mappedTo)
            if prop is None or var is None:
                raise AnnotationError(f"{node}: variable mapping {m} needs both plan:mappedFrom and plan:mappedTo")
            v = self.term(var, str(node))
            if not isinstance(v, Var):
                raise AnnotationError(f"{node}: variable mapping {m} maps to {var}, which is not a plan:Variable")
            if v not in method.head[1:]:
                shown = "(" + " ".join(str(a) for a in method.head) + ")"
                raise AnnotationError(
                    f"{node}: variable mapping {local_name(m)} binds {v.name} (from {local_name(prop)}), which is "
                    f"not in the method's head {shown}; map {local_name(prop)} to one of the head's variables"
                )
            mappings.append((str(prop), v.name))
        concepts = tuple(sorted(str(c) for c in g.objects(node, PLAN.decomposes)))
        return MethodLink(str(node), method.head, concepts, tuple(mappings), specific)


def applies_to(kb: Knowledge, node: Node, robot: URIRef) -> tuple[bool, bool]:
    """(applies to this robot, is platform specific): an element, or a duration default, with
    ``plan:forPlatform`` is for robots of that class only."""
    platforms = list(kb.graph.objects(node, PLAN.forPlatform))
    if not platforms:
        return True, False
    robot_types = kb.types(robot)
    return any(p in robot_types for p in platforms), True


_applies = applies_to


_Element = TypeVar("_Element", Operator, Method, Axiom)


def _chosen(
    kb: Knowledge, robot: URIRef, cls: URIRef, read: Callable[[Node], _Element]
) -> dict[str, list[tuple[bool, Node, _Element]]]:
    """The elements of ``cls`` for ``robot`` by name, as (platform specific, node, element): a name
    with a platform-specific element keeps only those."""
    groups: dict[str, list[tuple[bool, Node, _Element]]] = {}
    for node in kb.instances(cls):
        applies, specific = _applies(kb, node, robot)
        if applies:
            element = read(node)
            groups.setdefault(element.name, []).append((specific, node, element))
    for element_name, items in groups.items():
        if any(s for s, _, _ in items):
            groups[element_name] = [it for it in items if it[0]]
    return groups


def _in_name_order(groups: dict[str, list[tuple[bool, Node, _Element]]]) -> tuple[_Element, ...]:
    return tuple(el for _, items in sorted(groups.items()) for _, _, el in items)


def compile_domain(kb: Knowledge, robot: URIRef, *, name: str | None = None) -> CompiledDomain:
    """The SHOP2 domain for ``robot`` from every annotation in ``kb``."""
    reader = AnnotationReader(kb)
    operators = _chosen(kb, robot, PLAN.Operator, reader.operator)
    methods = _chosen(kb, robot, PLAN.Method, reader.method)
    axioms = _chosen(kb, robot, PLAN.Axiom, reader.axiom)
    if not methods:
        raise AnnotationError("no HTN methods (plan:Method) in the knowledge given: add the annotation documents")
    domain = Domain(
        name or f"deliberation-{symbol(robot)}",
        _in_name_order(operators),
        _in_name_order(methods),
        _in_name_order(axioms),
        source=f"<HTN annotations for {symbol(robot)}>",
    )
    _check_references(domain)
    links = tuple(reader.link(node, el, s) for items in methods.values() for s, node, el in items)
    return CompiledDomain(domain, links, frozenset(operators))


def _check_references(domain: Domain) -> None:
    """Every subtask names an operator or a method: say which one is missing, and where."""
    operators = {o.name for o in domain.operators}
    tasks = {m.name for m in domain.methods}
    for m in domain.methods:
        for b in m.branches:
            for st in b.tasks.atoms() if b.tasks is not None else ():
                known = operators if st.primitive else tasks
                if st.name not in known:
                    kind = "operator" if st.primitive else "method"
                    raise AnnotationError(
                        f"{m.origin} branch {b.name}: subtask ({st.name} ...) has no {kind} for this robot; "
                        f"define one, or check its plan:forPlatform"
                    )


__all__ = ["compile_domain", "CompiledDomain", "MethodLink", "AnnotationReader"]
