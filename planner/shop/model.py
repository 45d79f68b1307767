"""The domain and problem model: SHOP2's language as immutable data.

Preconditions, effects and Lisp expressions are kept as the terms they were written as (tuples,
symbols, :class:`~planner.shop.terms.Var`), so that the writer can print them back unchanged and two
domains compare equal exactly when they say the same thing.  Task lists are normalised the way SHOP's
``process-task-list`` does (a bare task or a list of tasks becomes an ``:ordered`` list), because the
search depends on that structure.  Where an item came from (source line, or the IRI of the annotation
it was compiled from) is carried for error messages but never compared.

The model is built by the reader (:mod:`planner.shop.loader`) from SHOP text, or directly by a program
(:mod:`planner.deliberation.annotations` builds it from OWL); :mod:`planner.shop.writer` prints it.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, TypeAlias

from .terms import Term

if TYPE_CHECKING:
    from .search import Planner

Atom: TypeAlias = tuple[Any, ...]  # (predicate args...): a fact, or a head such as (!op ?x ?y)


@dataclass(frozen=True, slots=True)
class TaskAtom:
    """One task occurrence in a task list: ``(name args...)``, maybe ``(:task :immediate name ...)``."""

    name: str
    args: tuple[Term, ...]
    immediate: bool = False

    @property
    def primitive(self) -> bool:
        return self.name.startswith("!")

    def call(self) -> Atom:
        """``(name args...)`` as a tuple, as :meth:`planner.shop.plan.Step.call` gives a step."""
        return (self.name, *self.args)


@dataclass(frozen=True, slots=True)
class TaskList:
    """``(:ordered ...)`` or ``(:unordered ...)`` over tasks and nested task lists."""

    ordered: bool
    items: tuple[TaskAtom | TaskList, ...]

    def atoms(self) -> Iterator[TaskAtom]:
        for item in self.items:
            if isinstance(item, TaskList):
                yield from item.atoms()
            else:
                yield item


EMPTY_TASKS = TaskList(True, ())


@dataclass(frozen=True, slots=True)
class Operator:
    """``(:operator (!name ?params) precondition delete add [cost])``.

    ``delete`` and ``add`` are tuples of effects (atoms, ``(:protection atom)``, ``(forall ...)``) or
    a variable that will hold such a list (the blocks domain's ``!!assert``)."""

    head: Atom
    precondition: Term
    delete: Term
    add: Term
    cost: Term = 1.0
    line: int | None = field(default=None, compare=False)
    origin: str | None = field(default=None, compare=False)  # e.g. the IRI of an annotation

    @property
    def name(self) -> str:
        name: str = self.head[0]
        return name

    @property
    def internal(self) -> bool:
        return self.name.startswith("!!")


@dataclass(frozen=True, slots=True)
class Branch:
    """One ``[name] precondition tasklist`` triple of a method (or ``[name] tail`` of an axiom)."""

    name: str | None
    precondition: Term
    tasks: TaskList | None = None  # None for axiom branches


@dataclass(frozen=True, slots=True)
class Method:
    """``(:method (name ?params) [b1] pre1 tasks1 [b2] pre2 tasks2 ...)``: branches are if-then-else."""

    head: Atom
    branches: tuple[Branch, ...]
    line: int | None = field(default=None, compare=False)
    origin: str | None = field(default=None, compare=False)

    @property
    def name(self) -> str:
        name: str = self.head[0]
        return name


@dataclass(frozen=True, slots=True)
class Axiom:
    """``(:- head [b1] tail1 [b2] tail2 ...)``: the first tail that holds decides (SHOP's cut)."""

    head: Atom
    branches: tuple[Branch, ...]
    line: int | None = field(default=None, compare=False)
    origin: str | None = field(default=None, compare=False)

    @property
    def name(self) -> str:
        name: str = self.head[0]
        return name


class DomainIndex:
    """What a :class:`Domain` derives from its items, computed on first use: the items grouped by name,
    and the planner compiled for it (:func:`planner.shop.search.planner_for`).

    It is a cache, not part of the domain's value: it never takes part in equality, and it pickles as
    an empty index (a worker process that receives a domain compiles its own planner)."""

    __slots__ = ("operators", "methods", "axioms", "planner")

    def __init__(self) -> None:
        self.operators: dict[str, Operator] | None = None
        self.methods: dict[str, tuple[Method, ...]] | None = None
        self.axioms: dict[str, tuple[Axiom, ...]] | None = None
        self.planner: Planner | None = None

    def __reduce__(self) -> tuple[type[DomainIndex], tuple[()]]:
        return (DomainIndex, ())


@dataclass(frozen=True)
class Domain:
    name: str
    operators: tuple[Operator, ...] = ()
    methods: tuple[Method, ...] = ()
    axioms: tuple[Axiom, ...] = ()
    source: str | None = field(default=None, compare=False)
    index: DomainIndex = field(default_factory=DomainIndex, init=False, repr=False, compare=False)

    def operator(self, name: str) -> Operator | None:
        ops = self.index.operators
        if ops is None:  # the first operator of a name wins
            ops = self.index.operators = {}
            for op in self.operators:
                ops.setdefault(op.name, op)
        return ops.get(name)

    def methods_for(self, name: str) -> tuple[Method, ...]:
        methods = self.index.methods
        if methods is None:
            methods = self.index.methods = _by_name(self.methods)
        return methods.get(name, ())

    def axioms_for(self, name: str) -> tuple[Axiom, ...]:
        axioms = self.index.axioms
        if axioms is None:
            axioms = self.index.axioms = _by_name(self.axioms)
        return axioms.get(name, ())


def _by_name(items: tuple[Method, ...] | tuple[Axiom, ...]) -> dict[str, Any]:
    """``items`` grouped by name, in domain order."""
    grouped: dict[str, list[Any]] = {}
    for item in items:
        grouped.setdefault(item.name, []).append(item)
    return {k: tuple(v) for k, v in grouped.items()}


@dataclass(frozen=True)
class Problem:
    name: str
    domain_name: str | None
    state: tuple[Atom, ...]  # ground atoms, in the order written
    tasks: TaskList
    source: str | None = field(default=None, compare=False)
    line: int | None = field(default=None, compare=False)
