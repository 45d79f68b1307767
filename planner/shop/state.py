"""The world state: ground atoms indexed by predicate and by every argument, changed in place and
restored from an undo log when the search backtracks (no per-node copies).

Enumeration order matters, because SHOP's first plan depends on it.  SHOP3's default ``:mixed`` state
keeps, per predicate, a list with the newest atom first (``pushnew``), and re-inserts an atom at the
front when a deletion is undone.  Here each index is a ``dict`` used as an insertion-ordered set and is
read newest-first with ``reversed``; an undo re-inserts at the end, i.e. in front again.  Every index
is updated by the same insertions and removals, so the per-argument indexes enumerate their atoms in
exactly the relative order of the predicate's list, and using an index never changes which satisfier
comes first.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any, TypeAlias

Atom: TypeAlias = tuple[Any, ...]  # a ground atom: (predicate, arguments...)
Literal: TypeAlias = Any  # a protected condition: an atom, (not atom), or any formula

_DEEP = 8  # list arguments up to this length are indexed element by element


class PredicateIndex:
    """All atoms of one predicate and arity, one value -> atoms map per argument position, and, for
    arguments that are short lists such as ``(goal (on ?x ?y))``, one map per element of the list."""

    __slots__ = ("all", "args", "deep")

    def __init__(self, arity: int) -> None:
        self.all: dict[Atom, None] = {}  # an insertion-ordered set, read newest first
        self.args: list[dict[Any, dict[Atom, None]]] = [{} for _ in range(arity)]
        self.deep: dict[tuple[int, int], dict[Any, dict[Atom, None]]] = {}


class State:
    """A mutable set of ground atoms with an undo log and SHOP's protection counts."""

    def __init__(self, atoms: Iterable[Atom] = ()) -> None:
        self.index: dict[tuple[str, int], PredicateIndex] = {}
        self.protections: dict[Literal, int] = {}
        self.complex_protections: dict[Literal, None] = {}
        self._log: list[tuple[Any, ...]] = []
        for atom in atoms:
            self._insert(atom)

    # -- reading -----------------------------------------------------------------------------
    def __contains__(self, atom: Atom) -> bool:
        pi = self.index.get((atom[0], len(atom) - 1))
        return pi is not None and atom in pi.all

    def atoms(self) -> list[Atom]:
        """Every atom, predicate by predicate, newest first within a predicate (SHOP's order)."""
        out: list[Atom] = []
        for pi in self.index.values():
            out.extend(reversed(pi.all))
        return out

    def __len__(self) -> int:
        return sum(len(pi.all) for pi in self.index.values())

    # -- changing, with undo ---------------------------------------------------------------------
    def _insert(self, atom: Atom) -> None:
        key = (atom[0], len(atom) - 1)
        pi = self.index.get(key)
        if pi is None:
            pi = self.index[key] = PredicateIndex(len(atom) - 1)
        pi.all[atom] = None
        args = pi.args
        for pos in range(1, len(atom)):
            value = atom[pos]
            d = args[pos - 1]
            bucket = d.get(value)
            if bucket is None:
                d[value] = {atom: None}
            else:
                bucket[atom] = None
            if value.__class__ is tuple and len(value) <= _DEEP:
                deep = pi.deep
                for j, sub in enumerate(value):
                    by_element = deep.get((pos - 1, j))
                    if by_element is None:
                        by_element = deep[(pos - 1, j)] = {}
                    bucket = by_element.get(sub)
                    if bucket is None:
                        by_element[sub] = {atom: None}
                    else:
                        bucket[atom] = None

    def _remove(self, atom: Atom) -> None:
        pi = self.index[(atom[0], len(atom) - 1)]
        del pi.all[atom]
        args = pi.args
        for pos in range(1, len(atom)):
            value = atom[pos]
            del args[pos - 1][value][atom]
            if value.__class__ is tuple and len(value) <= _DEEP:
                deep = pi.deep
                for j, sub in enumerate(value):
                    del deep[(pos - 1, j)][sub][atom]

    def add(self, atom: Atom) -> None:
        if atom not in self:
            self._insert(atom)
            self._log.append((0, atom))

    def delete(self, atom: Atom) -> None:
        if atom in self:
            self._remove(atom)
            self._log.append((1, atom))

    def protect(self, literal: Literal, simple: bool = True) -> None:
        """Count one more protection of ``literal``.  ``simple`` literals (a stored atom, or the
        negation of one) can only be violated by deleting (adding) that atom; others must be
        re-proved after every operator, so they are also kept in ``complex_protections``."""
        old = self.protections.get(literal)
        self.protections[literal] = (old or 0) + 1
        if not simple:
            self.complex_protections[literal] = None
        self._log.append((2, literal, old, simple))

    def unprotect(self, literal: Literal) -> None:
        old = self.protections.get(literal)
        if old is None:
            return  # SHOP: "protection count not decremented since it is already 0"
        simple = literal not in self.complex_protections
        if old == 1:
            del self.protections[literal]
            if not simple:
                del self.complex_protections[literal]
        else:
            self.protections[literal] = old - 1
        self._log.append((2, literal, old, simple))

    def mark(self) -> int:
        return len(self._log)

    def undo_to(self, mark: int) -> None:
        log = self._log
        while len(log) > mark:
            entry = log.pop()
            kind = entry[0]
            if kind == 0:
                self._remove(entry[1])
            elif kind == 1:
                self._insert(entry[1])
            else:
                literal = entry[1]
                if entry[2] is None:
                    self.protections.pop(literal, None)
                    self.complex_protections.pop(literal, None)
                else:
                    self.protections[literal] = entry[2]
                    if not entry[3]:
                        self.complex_protections[literal] = None
