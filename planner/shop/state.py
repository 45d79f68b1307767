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


class PredicateIndex:
    """All atoms of one predicate and arity, plus one value -> atoms map per argument position."""

    __slots__ = ("all", "args")

    def __init__(self, arity: int):
        self.all: dict = {}
        self.args: list[dict] = [{} for _ in range(arity)]


class State:
    """A mutable set of ground atoms with an undo log and SHOP's protection counts."""

    def __init__(self, atoms=()):
        self.index: dict[tuple, PredicateIndex] = {}
        self.protections: dict = {}
        self._log: list = []
        for atom in atoms:
            self._insert(atom)

    # -- reading -----------------------------------------------------------------------------
    def __contains__(self, atom) -> bool:
        pi = self.index.get((atom[0], len(atom) - 1))
        return pi is not None and atom in pi.all

    def atoms(self) -> list:
        """Every atom, predicate by predicate, newest first within a predicate (SHOP's order)."""
        out = []
        for pi in self.index.values():
            out.extend(reversed(pi.all))
        return out

    def __len__(self) -> int:
        return sum(len(pi.all) for pi in self.index.values())

    # -- changing, with undo ---------------------------------------------------------------------
    def _insert(self, atom) -> None:
        key = (atom[0], len(atom) - 1)
        pi = self.index.get(key)
        if pi is None:
            pi = self.index[key] = PredicateIndex(len(atom) - 1)
        pi.all[atom] = None
        args = pi.args
        for pos in range(1, len(atom)):
            d = args[pos - 1]
            bucket = d.get(atom[pos])
            if bucket is None:
                d[atom[pos]] = {atom: None}
            else:
                bucket[atom] = None

    def _remove(self, atom) -> None:
        pi = self.index[(atom[0], len(atom) - 1)]
        del pi.all[atom]
        args = pi.args
        for pos in range(1, len(atom)):
            del args[pos - 1][atom[pos]][atom]

    def add(self, atom) -> None:
        if atom not in self:
            self._insert(atom)
            self._log.append((0, atom))

    def delete(self, atom) -> None:
        if atom in self:
            self._remove(atom)
            self._log.append((1, atom))

    def protect(self, literal) -> None:
        old = self.protections.get(literal)
        self.protections[literal] = (old or 0) + 1
        self._log.append((2, literal, old))

    def unprotect(self, literal) -> None:
        old = self.protections.get(literal)
        if old is None:
            return          # SHOP: "protection count not decremented since it is already 0"
        if old == 1:
            del self.protections[literal]
        else:
            self.protections[literal] = old - 1
        self._log.append((2, literal, old))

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
                if entry[2] is None:
                    self.protections.pop(entry[1], None)
                else:
                    self.protections[entry[1]] = entry[2]
