"""The domain and problem model: SHOP2's language as immutable data.

Preconditions, effects and Lisp expressions are kept as the terms they were written as (tuples,
symbols, :class:`~planner.shop.terms.Var`), so that the writer can print them back unchanged and two
domains compare equal exactly when they say the same thing.  Task lists are normalised the way SHOP's
``process-task-list`` does (a bare task or a list of tasks becomes an ``:ordered`` list), because the
search depends on that structure.  Source positions are carried for error messages but never compared.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True, slots=True)
class TaskAtom:
    """One task occurrence in a task list: ``(name args...)``, maybe ``(:task :immediate name ...)``."""

    name: str
    args: tuple
    immediate: bool = False

    @property
    def primitive(self) -> bool:
        return self.name.startswith("!")


@dataclass(frozen=True, slots=True)
class TaskList:
    """``(:ordered ...)`` or ``(:unordered ...)`` over tasks and nested task lists."""

    ordered: bool
    items: tuple  # of TaskAtom | TaskList

    def atoms(self):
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

    head: tuple
    precondition: object
    delete: object
    add: object
    cost: object = 1.0
    line: int | None = field(default=None, compare=False)

    @property
    def name(self) -> str:
        return self.head[0]

    @property
    def internal(self) -> bool:
        return self.name.startswith("!!")


@dataclass(frozen=True, slots=True)
class Branch:
    """One ``[name] precondition tasklist`` triple of a method (or ``[name] tail`` of an axiom)."""

    name: str | None
    precondition: object
    tasks: TaskList | None = None  # None for axiom branches


@dataclass(frozen=True, slots=True)
class Method:
    """``(:method (name ?params) [b1] pre1 tasks1 [b2] pre2 tasks2 ...)``: branches are if-then-else."""

    head: tuple
    branches: tuple
    line: int | None = field(default=None, compare=False)

    @property
    def name(self) -> str:
        return self.head[0]


@dataclass(frozen=True, slots=True)
class Axiom:
    """``(:- head [b1] tail1 [b2] tail2 ...)``: the first tail that holds decides (SHOP's cut)."""

    head: tuple
    branches: tuple
    line: int | None = field(default=None, compare=False)

    @property
    def name(self) -> str:
        return self.head[0]


@dataclass(frozen=True)
class Domain:
    name: str
    operators: tuple = ()
    methods: tuple = ()
    axioms: tuple = ()
    source: str | None = field(default=None, compare=False)

    def __getstate__(self):
        # compiled planners and lookup tables are caches: rebuilt on demand, never pickled
        return {k: v for k, v in self.__dict__.items() if not k.startswith("_")}

    def __setstate__(self, state):
        self.__dict__.update(state)

    def operator(self, name: str) -> Operator | None:
        return self._operators_by_name().get(name)

    def methods_for(self, name: str) -> tuple:
        return self._methods_by_name().get(name, ())

    def axioms_for(self, name: str) -> tuple:
        return self._axioms_by_name().get(name, ())

    def _operators_by_name(self) -> dict:
        cache = self.__dict__.get("_ops")
        if cache is None:  # the first operator of a name wins
            cache = {name: ops[0] for name, ops in self._by_name("_ops_all", self.operators).items()}
            object.__setattr__(self, "_ops", cache)
        return cache

    def _methods_by_name(self) -> dict:
        return self._by_name("_meths", self.methods)

    def _axioms_by_name(self) -> dict:
        return self._by_name("_axs", self.axioms)

    def _by_name(self, slot: str, items) -> dict:
        """``items`` grouped by name in domain order, computed once (the domain is frozen)."""
        cache = self.__dict__.get(slot)
        if cache is None:
            grouped: dict = {}
            for item in items:
                grouped.setdefault(item.name, []).append(item)
            cache = {k: tuple(v) for k, v in grouped.items()}
            object.__setattr__(self, slot, cache)
        return cache


@dataclass(frozen=True)
class Problem:
    name: str
    domain_name: str | None
    state: tuple  # ground atoms, in the order written
    tasks: TaskList
    source: str | None = field(default=None, compare=False)
    line: int | None = field(default=None, compare=False)
