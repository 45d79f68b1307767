"""Terms of SHOP's language as plain Python values.

A symbol is a lower-case ``str``, a number is an ``int`` or ``float``, a list is a ``tuple`` (the
empty tuple is Lisp's ``nil``), a variable is a :class:`Var`, ``(a . b)`` is a :class:`DottedList`
and a Lisp string literal is a :class:`LispString`.  Ground atoms of a state are tuples whose first
element is the predicate; tuples hash and compare by value, which is what the state index needs.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any, TypeAlias

# A term of SHOP's language: str | int | float | tuple of terms | Var | DottedList | LispString.  Terms
# are dynamically typed data read from Lisp text (as JSON values are), so they are typed as Any.
Term: TypeAlias = Any


@dataclass(frozen=True, slots=True)
class Var:
    """A logic variable, written ``?name`` (SHOP's convention)."""

    name: str

    def __repr__(self) -> str:
        return self.name


@dataclass(frozen=True, slots=True)
class DottedList:
    """``(items... . tail)``: a list pattern such as ``(?first . ?rest)``, or an improper list."""

    items: tuple[Term, ...]
    tail: Term

    def __repr__(self) -> str:
        return "(" + " ".join(map(format_term, self.items)) + " . " + format_term(self.tail) + ")"


class LispString(str):
    """A Lisp string literal (``"text"``), kept apart from symbols, which are plain ``str``."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "LispString(" + str.__repr__(self) + ")"


NIL: tuple[()] = ()

_PLAIN_SYMBOL = re.compile(r"^[a-z0-9!?*+\-/<>=:._%&$^~@\[\]{}]+$")
_NUMBER_LIKE = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([e][+-]?\d+)?$")


def is_ground(term: Term) -> bool:
    if isinstance(term, Var):
        return False
    if isinstance(term, tuple):
        return all(is_ground(t) for t in term)
    if isinstance(term, DottedList):
        return all(is_ground(t) for t in term.items) and is_ground(term.tail)
    return True


def variables_of(term: Term, out: dict[Var, None] | None = None) -> dict[Var, None]:
    """The variables of ``term`` in order of first occurrence (a dict used as an ordered set)."""
    if out is None:
        out = {}
    if isinstance(term, Var):
        out.setdefault(term, None)
    elif isinstance(term, tuple):
        for t in term:
            variables_of(t, out)
    elif isinstance(term, DottedList):
        for t in term.items:
            variables_of(t, out)
        variables_of(term.tail, out)
    return out


def make_list(items: tuple[Term, ...], tail: Term) -> Term:
    """``items`` consed onto ``tail``: a tuple when the tail is a proper list."""
    if isinstance(tail, tuple):
        return tuple(items) + tail
    if isinstance(tail, DottedList):
        return DottedList(tuple(items) + tail.items, tail.tail)
    if not items:
        return tail
    return DottedList(tuple(items), tail)


def format_symbol(sym: str) -> str:
    if sym and _PLAIN_SYMBOL.match(sym) and not _NUMBER_LIKE.match(sym) and sym != ".":
        return sym
    return "|" + sym.replace("|", "\\|") + "|"


def format_term(term: Term) -> str:
    """SHOP (Lisp) text for a term; the reader reads it back to an equal term."""
    if isinstance(term, LispString):
        return '"' + term.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(term, str):
        return format_symbol(term)
    if isinstance(term, Var):
        return term.name
    if isinstance(term, bool):
        return "t" if term else "nil"
    if isinstance(term, float):
        return repr(term)
    if isinstance(term, int):
        return str(term)
    if isinstance(term, tuple):
        if not term:
            return "nil"
        if len(term) == 2 and term[0] == "quote":
            return "'" + format_term(term[1])
        if len(term) == 2 and term[0] == "function":
            return "#'" + format_term(term[1])
        return "(" + " ".join(format_term(t) for t in term) + ")"
    if isinstance(term, DottedList):
        return repr(term)
    raise TypeError(f"not a SHOP term: {term!r}")
