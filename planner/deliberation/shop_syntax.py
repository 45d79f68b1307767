"""The SHOP2 domain language as immutable data, and its text (``defdomain`` / ``defproblem``).

The annotations compiler builds these values from the plan ontology; their text is what the planner's
reader (`planner.shop.parse_domain`) receives and what ``--shop-out`` writes, so the planner's own
command line can read it back. Kept separate from the planner's internal model on purpose: the text
is the interface between the two.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Union


@dataclass(frozen=True)
class Var:
    name: str

    def text(self) -> str:
        return "?" + self.name


Term = Union[Var, str, int, float]

_SYMBOL_OK = re.compile(r"^[a-z0-9!?*+<>=/_.:-][a-z0-9!?*+<>=/_.:-]*$")


def term_text(term: Term) -> str:
    if isinstance(term, Var):
        return term.text()
    if isinstance(term, bool):
        return "t" if term else "nil"
    if isinstance(term, (int, float)):
        return repr(term)
    if not _SYMBOL_OK.match(term):
        return "|" + term.replace("|", "\\|") + "|"
    return term


@dataclass(frozen=True)
class Atom:
    """(name arg ...): a fact, a precondition literal, an operator or task head, a subtask."""

    name: str
    args: tuple[Term, ...] = ()

    def text(self) -> str:
        return "(" + " ".join([self.name, *map(term_text, self.args)]) + ")"

    def variables(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.args if isinstance(a, Var))


@dataclass(frozen=True)
class And:
    operands: tuple

    def text(self) -> str:
        return "(and " + " ".join(o.text() for o in self.operands) + ")" if self.operands else "()"


@dataclass(frozen=True)
class Or:
    operands: tuple

    def text(self) -> str:
        return "(or " + " ".join(o.text() for o in self.operands) + ")"


@dataclass(frozen=True)
class Not:
    operand: object

    def text(self) -> str:
        return "(not " + self.operand.text() + ")"


@dataclass(frozen=True)
class Imply:
    condition: object
    consequent: object

    def text(self) -> str:
        return f"(imply {self.condition.text()} {self.consequent.text()})"


@dataclass(frozen=True)
class ForAll:
    variables: tuple[Var, ...]
    condition: object
    consequent: object

    def text(self) -> str:
        vs = " ".join(v.text() for v in self.variables)
        return f"(forall ({vs}) {self.condition.text()} {self.consequent.text()})"


@dataclass(frozen=True)
class First:
    """SHOP2's ``(:first ...)``: only the first satisfier of the conjunction is used."""

    operands: tuple

    def text(self) -> str:
        return "(:first " + " ".join(o.text() for o in self.operands) + ")"


def precondition_text(expr) -> str:
    """A precondition as SHOP2 writes it: a conjunction is the bare list of its operands."""
    if expr is None:
        return "()"
    if isinstance(expr, And):
        return "(" + " ".join(o.text() for o in expr.operands) + ")"
    if isinstance(expr, First):
        return "(" + expr.text() + ")"
    return "(" + expr.text() + ")"


def atoms_text(atoms) -> str:
    return "(" + " ".join(a.text() for a in atoms) + ")"


@dataclass(frozen=True)
class Operator:
    head: Atom
    precondition: object = None
    deletes: tuple[Atom, ...] = ()
    adds: tuple[Atom, ...] = ()
    cost: float = 1.0
    iri: str = ""

    def text(self) -> str:
        return (
            f"  (:operator {self.head.text()}\n    {precondition_text(self.precondition)}\n"
            f"    {atoms_text(self.deletes)}\n    {atoms_text(self.adds)}\n    {term_text(self.cost)})"
        )


@dataclass(frozen=True)
class Branch:
    name: str
    precondition: object = None
    subtasks: tuple[Atom, ...] = ()


@dataclass(frozen=True)
class Method:
    head: Atom
    branches: tuple[Branch, ...]
    iri: str = ""

    def text(self) -> str:
        parts = [f"  (:method {self.head.text()}"]
        for b in self.branches:
            parts.append(f"    {b.name}\n    {precondition_text(b.precondition)}\n    {atoms_text(b.subtasks)}")
        return "\n".join(parts) + ")"


@dataclass(frozen=True)
class Axiom:
    head: Atom
    branches: tuple[Branch, ...]
    iri: str = ""

    def text(self) -> str:
        parts = [f"  (:- {self.head.text()}"]
        for b in self.branches:
            parts.append(f"    {b.name} {precondition_text(b.precondition)}")
        return "\n".join(parts) + ")"


@dataclass(frozen=True)
class DomainSpec:
    name: str
    operators: tuple[Operator, ...]
    methods: tuple[Method, ...]
    axioms: tuple[Axiom, ...]

    def text(self, comment: str = "") -> str:
        lines = [f";;; {line}" for line in comment.splitlines()] if comment else []
        lines.append(f"(defdomain {self.name} (")
        lines += [a.text() for a in self.axioms]
        lines += [o.text() for o in self.operators]
        lines += [m.text() for m in self.methods]
        lines.append("  ))")
        return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class ProblemSpec:
    name: str
    domain_name: str
    facts: tuple[Atom, ...]
    tasks: tuple[Atom, ...]

    def text(self, comment: str = "") -> str:
        lines = [f";;; {line}" for line in comment.splitlines()] if comment else []
        lines.append(f"(defproblem {self.name} {self.domain_name}")
        lines.append("  (" + "\n   ".join(f.text() for f in self.facts) + ")")
        lines.append("  (" + "\n   ".join(t.text() for t in self.tasks) + "))")
        return "\n".join(lines) + "\n"
