"""HTN annotations in the plan ontology -> a SHOP2 domain for one robot.

Operators, methods and axioms are individuals of ``plan:Operator``/``plan:Method``/``plan:Axiom``.
An element with ``plan:forPlatform C`` is for robots of class C only, and for such a robot it replaces
the common elements with the same name: swapping the robot swaps decompositions, never the recipe.
"""

from __future__ import annotations

from dataclasses import dataclass

from rdflib import Literal, URIRef
from rdflib.namespace import RDF

from .errors import AnnotationError
from .knowledge import Knowledge
from .namespaces import PLAN, symbol
from .shop_syntax import And, Atom, Axiom, Branch, DomainSpec, First, ForAll, Imply, Method, Not, Operator, Or, Var


@dataclass(frozen=True)
class MethodLink:
    """What the task-network compiler needs of a method: its head, the concept it decomposes, and
    which recipe property fills which head variable."""

    iri: str
    head: Atom
    decomposes: tuple[str, ...]
    mappings: tuple[tuple[str, str], ...]  # (property IRI, variable name)
    platform_specific: bool


@dataclass(frozen=True)
class CompiledDomain:
    spec: DomainSpec
    links: tuple[MethodLink, ...]
    operator_names: frozenset


class AnnotationReader:
    def __init__(self, kb: Knowledge):
        self.kb = kb

    # -- terms and expressions -------------------------------------------------------------------
    def term(self, node, where: str):
        g = self.kb.graph
        name = g.value(node, PLAN.variableName)
        if name is not None:
            return Var(str(name).lstrip("?").lower())
        if isinstance(node, Literal):
            value = node.toPython()
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                return value
            return str(value).lower()
        if isinstance(node, URIRef):
            return symbol(node)
        raise AnnotationError(f"{where}: an argument is a blank node that is neither a plan:Variable nor a constant")

    def atom(self, node, where: str) -> Atom:
        g = self.kb.graph
        name = g.value(node, PLAN.predicateName)
        if name is None:
            raise AnnotationError(f"{where}: expected a plan:PlannerPredicate with plan:predicateName, found {node}")
        args = tuple(self.term(a, where) for a in self.kb.rdf_list(g.value(node, PLAN.hasArguments)))
        return Atom(str(name).lower(), args)

    def expression(self, node, where: str):
        g = self.kb.graph
        if g.value(node, PLAN.predicateName) is not None:
            return self.atom(node, where)
        types = set(g.objects(node, RDF.type))
        operands = [self.expression(o, where) for o in self.kb.rdf_list(g.value(node, PLAN.hasOperand))]
        if PLAN.And in types:
            return And(tuple(operands))
        if PLAN.Or in types:
            return Or(tuple(operands))
        if PLAN.FirstSatisfier in types:
            return First(tuple(operands))
        if PLAN.Not in types:
            if len(operands) != 1:
                raise AnnotationError(f"{where}: plan:Not needs exactly one operand, found {len(operands)}")
            return Not(operands[0])
        if PLAN.Imply in types:
            if len(operands) != 2:
                raise AnnotationError(f"{where}: plan:Imply needs two operands (condition, consequent)")
            return Imply(*operands)
        if PLAN.ForAll in types:
            if len(operands) != 2:
                raise AnnotationError(f"{where}: plan:ForAll needs two operands (condition, consequent)")
            vs = tuple(self.term(v, where) for v in self.kb.rdf_list(g.value(node, PLAN.boundVariables)))
            return ForAll(vs, *operands)
        raise AnnotationError(
            f"{where}: {node} is neither a plan:PlannerPredicate nor a plan:And/Or/Not/Imply/ForAll/"
            f"FirstSatisfier expression; give it a type or a plan:predicateName"
        )

    def precondition(self, node, where):
        pre = self.kb.graph.value(node, PLAN.hasPrecondition)
        return None if pre is None else self.expression(pre, where)

    def atom_list(self, node, prop, where) -> tuple[Atom, ...]:
        return tuple(self.atom(a, where) for a in self.kb.rdf_list(self.kb.graph.value(node, prop)))

    def head(self, node, where) -> Atom:
        h = self.kb.graph.value(node, PLAN.hasHead)
        if h is None:
            raise AnnotationError(f"{where}: has no plan:hasHead (the operator, task or axiom atom)")
        return self.atom(h, where)

    def branches(self, node, where, *, with_subtasks: bool) -> tuple[Branch, ...]:
        out = []
        for i, b in enumerate(self.kb.rdf_list(self.kb.graph.value(node, PLAN.hasBranches))):
            name = self.kb.graph.value(b, PLAN.branchName)
            label = str(name).lower() if name is not None else f"branch{i + 1}"
            bwhere = f"{where} branch {label}"
            subtasks = self.atom_list(b, PLAN.hasSubtasks, bwhere) if with_subtasks else ()
            out.append(Branch(label, self.precondition(b, bwhere), subtasks))
        if not out:
            raise AnnotationError(f"{where}: has no plan:hasBranches (an ordered list of plan:MethodBranch)")
        return tuple(out)

    # -- elements --------------------------------------------------------------------------------
    def operator(self, node) -> Operator:
        where = str(node)
        cost = self.kb.literal(node, PLAN.hasCost, 1.0)
        try:
            cost = float(cost)
        except (TypeError, ValueError):
            raise AnnotationError(
                f"{where}: plan:hasCost {str(cost)!r} is not a number (an xsd:double, e.g. 1.0)"
            ) from None
        head = self.head(node, where)
        if not head.name.startswith("!"):
            raise AnnotationError(f"{where}: an operator's head must start with '!' (found {head.name})")
        return Operator(
            head,
            self.precondition(node, where),
            self.atom_list(node, PLAN.hasDeleteEffects, where),
            self.atom_list(node, PLAN.hasAddEffects, where),
            cost,
            where,
        )

    def method(self, node) -> Method:
        where = str(node)
        return Method(self.head(node, where), self.branches(node, where, with_subtasks=True), where)

    def axiom(self, node) -> Axiom:
        where = str(node)
        return Axiom(self.head(node, where), self.branches(node, where, with_subtasks=False), where)

    def link(self, node, method: Method, specific: bool) -> MethodLink:
        g = self.kb.graph
        mappings = []
        for m in sorted(g.objects(node, PLAN.hasVariableMapping), key=str):
            prop, var = g.value(m, PLAN.mappedFrom), g.value(m, PLAN.mappedTo)
            if prop is None or var is None:
                raise AnnotationError(f"{node}: variable mapping {m} needs both plan:mappedFrom and plan:mappedTo")
            v = self.term(var, str(node))
            if not isinstance(v, Var):
                raise AnnotationError(f"{node}: variable mapping {m} maps to {var}, which is not a plan:Variable")
            mappings.append((str(prop), v.name))
        concepts = tuple(sorted(str(c) for c in g.objects(node, PLAN.decomposes)))
        return MethodLink(str(node), method.head, concepts, tuple(mappings), specific)


def _applies(kb: Knowledge, node, robot) -> tuple[bool, bool]:
    """(applies to this robot, is platform specific)."""
    platforms = list(kb.graph.objects(node, PLAN.forPlatform))
    if not platforms:
        return True, False
    robot_types = kb.types(robot)
    return any(p in robot_types for p in platforms), True


def compile_domain(kb: Knowledge, robot, *, name: str | None = None) -> CompiledDomain:
    """The SHOP2 domain for ``robot`` from every annotation in ``kb``."""
    reader = AnnotationReader(kb)
    chosen: dict[str, dict[str, list]] = {"operator": {}, "method": {}, "axiom": {}}
    kinds = (
        ("operator", PLAN.Operator, reader.operator),
        ("method", PLAN.Method, reader.method),
        ("axiom", PLAN.Axiom, reader.axiom),
    )
    links = []
    for kind, cls, read in kinds:
        groups: dict[str, list] = {}
        for node in kb.instances(cls):
            applies, specific = _applies(kb, node, robot)
            if not applies:
                continue
            element = read(node)
            groups.setdefault(element.head.name, []).append((specific, node, element))
        for head_name, items in groups.items():
            if any(s for s, _, _ in items):
                items = [it for it in items if it[0]]
            chosen[kind][head_name] = items
            if kind == "method":
                links += [reader.link(node, el, s) for s, node, el in items]
    if not chosen["method"]:
        raise AnnotationError("no HTN methods (plan:Method) in the knowledge given: add the annotation documents")
    spec = DomainSpec(
        name or f"deliberation-{symbol(robot)}",
        tuple(el for _, items in sorted(chosen["operator"].items()) for _, _, el in items),
        tuple(el for _, items in sorted(chosen["method"].items()) for _, _, el in items),
        tuple(el for _, items in sorted(chosen["axiom"].items()) for _, _, el in items),
    )
    _check_references(spec)
    return CompiledDomain(spec, tuple(links), frozenset(chosen["operator"]))


def _check_references(spec: DomainSpec) -> None:
    """Every subtask names an operator or a method: say which one is missing, and where."""
    operators = {o.head.name for o in spec.operators}
    tasks = {m.head.name for m in spec.methods}
    for m in spec.methods:
        for b in m.branches:
            for st in b.subtasks:
                known = operators if st.name.startswith("!") else tasks
                if st.name not in known:
                    kind = "operator" if st.name.startswith("!") else "method"
                    raise AnnotationError(
                        f"{m.iri} branch {b.name}: subtask ({st.name} ...) has no {kind} for this robot; "
                        f"define one, or check its plan:forPlatform"
                    )


__all__ = ["compile_domain", "CompiledDomain", "MethodLink", "AnnotationReader"]
