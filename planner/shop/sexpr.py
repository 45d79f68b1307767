"""A reader for the Common Lisp subset that SHOP files are written in.

SHOP domains are Lisp source, found "in the wild" wrapped in ``in-package``, ``defun``, ``let`` and
quotes, with ``;`` and ``#| |#`` comments.  This reader turns text into plain Python data without ever
evaluating anything: symbols become lower-case ``str`` (Lisp reads case-insensitively), ``?x``
becomes :class:`~planner.shop.terms.Var`, numbers stay numbers, ``nil`` and ``()`` become the empty
list, lists become :class:`SList` (a tuple that remembers its line and column, so that later errors
can point at the form), and ``(a . b)`` becomes :class:`~planner.shop.terms.DottedList`.
"""

from __future__ import annotations

import bisect
import re
from collections.abc import Iterable
from fractions import Fraction
from typing import Any

from .errors import ShopSyntaxError
from .terms import DottedList, LispString, Var


class SList(tuple[Any, ...]):
    """A Lisp list read from text: a tuple, plus the line and column of its opening parenthesis."""

    line: int | None = None
    column: int | None = None

    def __new__(cls, items: Iterable[Any] = (), line: int | None = None, column: int | None = None) -> SList:
        obj = super().__new__(cls, items)
        obj.line = line
        obj.column = column
        return obj

    def __repr__(self) -> str:
        return "SList(" + repr(tuple(self)) + ")"


_TOKEN = re.compile(
    r"""
    (?P<ws>[\s]+)
  | (?P<comment>;[^\n]*)
  | (?P<block>\#\|)
  | (?P<open>\()
  | (?P<close>\))
  | (?P<string>"(?:[^"\\]|\\.)*")
  | (?P<function>\#')
  | (?P<readeval>\#\.)
  | (?P<feature>\#[+-])
  | (?P<char>\#\\(?:[A-Za-z]+|.))
  | (?P<quote>')
  | (?P<backquote>`)
  | (?P<splice>,@)
  | (?P<comma>,)
  | (?P<atom>(?:\|[^|]*\||[^\s()'";`,|])+)
""",
    re.VERBOSE | re.DOTALL,
)

_INT = re.compile(r"^[+-]?\d+\.?$")
_RATIO = re.compile(r"^[+-]?\d+/\d+$")
_FLOAT = re.compile(r"^[+-]?(\d+\.\d*|\.\d+|\d+)([eEdDfFsSlL][+-]?\d+)?$")

_PREFIX_FORMS = {
    "quote": "quote",
    "function": "function",
    "readeval": "#.",
    "backquote": "quasiquote",
    "comma": "unquote",
    "splice": "unquote-splicing",
}

# Features a reader conditional (#+feature / #-feature) is evaluated against: we read as SHOP3 on
# SBCL would, which is the implementation the benchmark files were last run with.
_FEATURES = {"sbcl", "shop", "shop2", "shop3", "common-lisp", "ansi-cl", "asdf", "asdf3"}


def _atom(text: str) -> Any:
    if text.startswith("|") and text.endswith("|") and len(text) >= 2:
        return text[1:-1]  # |Escaped| symbols keep their case
    if _INT.match(text):
        return int(text.rstrip("."))
    if _RATIO.match(text):
        frac = Fraction(text)
        return int(frac) if frac.denominator == 1 else float(frac)
    if _FLOAT.match(text) and any(ch.isdigit() for ch in text):
        return float(re.sub(r"[dDfFsSlL]", "e", text))
    low = text.lower()
    if low == "nil":
        return SList(())
    if low.startswith("?"):
        return Var(low)
    return low


MAX_NESTING = 128
"""How deeply lists (and quote forms) may nest.  SHOP files nest about ten levels deep; a file
nested thousands deep is refused with its place instead of exhausting Python's stack later."""


class _List:
    """A list being read: its items so far, where it opened, and the state of a dotted tail."""

    __slots__ = ("items", "start", "line", "column", "dot", "tail")

    def __init__(self, start: int, line: int, column: int) -> None:
        self.items: list[Any] = []
        self.start = start
        self.line = line
        self.column = column
        self.dot: int | None = None  # where the '.' of a dotted list is, once read
        self.tail: Any = _NO_TAIL


class _Prefix:
    """A quote-like form (``'x``, ``#'f``, backquote, comma) waiting for the form it applies to."""

    __slots__ = ("name", "line", "column")

    def __init__(self, name: str, line: int, column: int) -> None:
        self.name, self.line, self.column = name, line, column


class _Feature:
    """A reader conditional (``#+feature form`` / ``#-feature form``) waiting for its two forms."""

    __slots__ = ("negated", "feature", "have_feature")

    def __init__(self, negated: bool) -> None:
        self.negated = negated
        self.feature: Any = None
        self.have_feature = False


class _Reader:
    """Reads forms with an explicit stack of the lists and prefixes still open (no recursion, so the
    nesting of the text never reaches Python's recursion limit)."""

    def __init__(self, text: str, source: str) -> None:
        self.text = text
        self.source = source
        self.pos = 0
        self._line_starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def where(self, pos: int) -> tuple[int, int]:
        line = bisect.bisect_right(self._line_starts, pos)
        return line, pos - self._line_starts[line - 1] + 1

    def error(self, message: str, pos: int) -> ShopSyntaxError:
        line, col = self.where(pos)
        return ShopSyntaxError(message, source=self.source, line=line, column=col)

    def _skip_block_comment(self, start: int) -> None:
        depth = 1
        pos = start + 2
        text = self.text
        while depth:
            nxt_open = text.find("#|", pos)
            nxt_close = text.find("|#", pos)
            if nxt_close < 0:
                raise self.error("unterminated #| comment: add the closing |#", start)
            if 0 <= nxt_open < nxt_close:
                depth += 1
                pos = nxt_open + 2
            else:
                depth -= 1
                pos = nxt_close + 2
        self.pos = pos

    def next_token(self) -> tuple[str, str, int] | None:
        """Return (kind, text, start) of the next significant token, or None at the end."""
        text = self.text
        while self.pos < len(text):
            m = _TOKEN.match(text, self.pos)
            if m is None:
                raise self.error(f"unexpected character {text[self.pos]!r}", self.pos)
            kind = m.lastgroup
            assert kind is not None
            if kind in ("ws", "comment"):
                self.pos = m.end()
                continue
            if kind == "block":
                self._skip_block_comment(m.start())
                continue
            self.pos = m.end()
            return kind, m.group(), m.start()
        return None

    def read_forms(self) -> list[Any]:
        """Every top-level form of the text, in order."""
        forms: list[Any] = []
        stack: list[_List | _Prefix | _Feature] = []
        while True:
            token = self.next_token()
            if token is None:
                if stack:
                    open_list = stack[-1]
                    if isinstance(open_list, _List):
                        raise self.error("unbalanced '(': the list opened here is never closed", open_list.start)
                    raise self.error("unexpected end of input", len(self.text))
                return forms
            kind, text, start = token
            top = stack[-1] if stack else None
            if isinstance(top, _List) and top.tail is not _NO_TAIL and kind != "close":
                raise self.error("a dotted list takes exactly one form after '.'", top.dot or start)
            if kind == "open" or kind in _PREFIX_FORMS:
                if len(stack) >= MAX_NESTING:
                    raise self.error(
                        f"forms nested more than {MAX_NESTING} levels deep: no SHOP domain, problem or plan "
                        f"needs that many; look for a runaway '(' or generated text",
                        start,
                    )
                line, col = self.where(start)
                stack.append(_List(start, line, col) if kind == "open" else _Prefix(_PREFIX_FORMS[kind], line, col))
                continue
            if kind == "feature":
                stack.append(_Feature(text == "#-"))
                continue
            if kind == "close":
                if not isinstance(top, _List):
                    raise self.error("unbalanced ')': there is no '(' for it", start)
                if top.dot is not None and top.tail is _NO_TAIL:
                    raise self.error("a dotted list takes exactly one form after '.'", top.dot)
                stack.pop()
                form = _finish(top)
            elif kind == "atom" and text == ".":
                if not isinstance(top, _List):
                    raise self.error("a '.' outside a dotted list", start)
                if not top.items:
                    raise self.error("a dotted list needs an element before '.'", start)
                if top.dot is not None:
                    raise self.error("a dotted list takes exactly one form after '.'", top.dot)
                top.dot = start
                continue
            else:
                form = self._atom_form(kind, text, start)
            # a form is complete: hand it to what is waiting for it, completing prefixes and conditionals
            while True:
                if not stack:
                    if form is not _SKIP:
                        forms.append(form)
                    break
                top = stack[-1]
                if isinstance(top, _List):
                    if form is not _SKIP:
                        if top.dot is not None:
                            top.tail = form
                        else:
                            top.items.append(form)
                    break
                if form is _SKIP:  # the form after a quote or a conditional was itself left out
                    break
                if isinstance(top, _Prefix):
                    stack.pop()
                    form = SList((top.name, form), top.line, top.column)
                    continue
                if not top.have_feature:
                    top.feature, top.have_feature = form, True
                    break
                stack.pop()
                wanted = _feature_true(top.feature) != top.negated
                form = form if wanted else _SKIP

    def _atom_form(self, kind: str, text: str, start: int) -> Any:
        if kind == "string":
            return LispString(re.sub(r"\\(.)", r"\1", text[1:-1]))
        if kind == "char":
            return LispString(text[2:])
        if kind == "atom":
            if text.startswith("#:") and len(text) > 2:  # an uninterned symbol, as in (defpackage #:name)
                return _atom(text[2:])
            if text.startswith("#"):
                raise self.error(f"unsupported reader macro {text!r}", start)
            return _atom(text)
        raise self.error(f"unexpected {text!r}", start)


_NO_TAIL = object()


def _finish(lst: _List) -> Any:
    items = lst.items
    if lst.dot is None:
        return SList(items, lst.line, lst.column)
    tail = lst.tail
    if isinstance(tail, tuple):  # (a . (b c)) is just (a b c)
        return SList(tuple(items) + tuple(tail), lst.line, lst.column)
    if isinstance(tail, DottedList):
        return DottedList(tuple(items) + tail.items, tail.tail)
    return DottedList(tuple(items), tail)


class _Skip:
    """A form removed by a false reader conditional."""


_SKIP = _Skip()


def _feature_true(expr: Any) -> bool:
    if isinstance(expr, str):
        return expr.lstrip(":") in _FEATURES
    if isinstance(expr, tuple) and expr:
        op, *rest = expr
        if op in (":or", "or"):
            return any(_feature_true(e) for e in rest)
        if op in (":and", "and"):
            return all(_feature_true(e) for e in rest)
        if op in (":not", "not"):
            return not _feature_true(rest[0])
    return False


def read_all(text: str, source: str = "<input>") -> list[Any]:
    """Every top-level form of ``text``, in order."""
    return _Reader(text, source).read_forms()


def read_one(text: str, source: str = "<input>") -> Any:
    forms = read_all(text, source)
    if len(forms) != 1:
        raise ShopSyntaxError(f"expected exactly one form, found {len(forms)}", source=source)
    return forms[0]
