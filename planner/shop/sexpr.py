"""A reader for the Common Lisp subset that SHOP files are written in.

SHOP domains are Lisp source, found "in the wild" wrapped in ``in-package``, ``defun``, ``let`` and
quotes, with ``;`` and ``#| |#`` comments.  This reader turns text into plain Python data without ever
evaluating anything: symbols become lower-case ``str`` (Lisp reads case-insensitively), ``?x``
becomes :class:`~planner.shop.terms.Var`, numbers stay numbers, ``nil`` and ``()`` become the empty
list, lists become :class:`SList` (a tuple that remembers its line and column, so that later errors
can point at the form), and ``(a . b)`` becomes :class:`~planner.shop.terms.DottedList`.
"""

from __future__ import annotations

import re
from fractions import Fraction

from .errors import ShopSyntaxError
from .terms import DottedList, LispString, Var


class SList(tuple):
    """A Lisp list read from text: a tuple, plus the line and column of its opening parenthesis."""

    line: int | None = None
    column: int | None = None

    def __new__(cls, items=(), line=None, column=None):
        obj = super().__new__(cls, items)
        obj.line = line
        obj.column = column
        return obj

    def __repr__(self):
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
    "backquote": "quasiquote",
    "comma": "unquote",
    "splice": "unquote-splicing",
}

# Features a reader conditional (#+feature / #-feature) is evaluated against: we read as SHOP3 on
# SBCL would, which is the implementation the benchmark files were last run with.
_FEATURES = {"sbcl", "shop", "shop2", "shop3", "common-lisp", "ansi-cl", "asdf", "asdf3"}


def _atom(text: str):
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


class _Reader:
    def __init__(self, text: str, source: str):
        self.text = text
        self.source = source
        self.pos = 0
        self._line_starts = [0] + [m.end() for m in re.finditer("\n", text)]

    def where(self, pos: int) -> tuple[int, int]:
        import bisect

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

    def next_token(self):
        """Return (kind, text, start) of the next significant token, or None at the end."""
        text = self.text
        while self.pos < len(text):
            m = _TOKEN.match(text, self.pos)
            if m is None:
                raise self.error(f"unexpected character {text[self.pos]!r}", self.pos)
            kind = m.lastgroup
            if kind in ("ws", "comment"):
                self.pos = m.end()
                continue
            if kind == "block":
                self._skip_block_comment(m.start())
                continue
            self.pos = m.end()
            return kind, m.group(), m.start()
        return None

    def read(self, token=None):
        """Read one form; ``token`` is an already-consumed first token."""
        if token is None:
            token = self.next_token()
            if token is None:
                raise self.error("unexpected end of input", len(self.text))
        kind, text, start = token
        if kind == "open":
            return self._read_list(start)
        if kind == "close":
            raise self.error("unbalanced ')': there is no '(' for it", start)
        if kind == "string":
            body = text[1:-1]
            return LispString(re.sub(r"\\(.)", r"\1", body))
        if kind == "char":
            return LispString(text[2:])
        if kind in _PREFIX_FORMS:
            line, col = self.where(start)
            inner = self.read()
            return SList((_PREFIX_FORMS[kind], inner), line, col)
        if kind == "feature":
            feature = self.read()
            form = self.read()
            wanted = _feature_true(feature)
            if text == "#-":
                wanted = not wanted
            return form if wanted else _SKIP
        if kind == "atom":
            if text == ".":
                raise self.error("a '.' outside a dotted list", start)
            if text.startswith("#"):
                raise self.error(f"unsupported reader macro {text!r}", start)
            return _atom(text)
        raise self.error(f"unexpected {text!r}", start)

    def _read_list(self, start: int):
        items: list = []
        line, col = self.where(start)
        while True:
            token = self.next_token()
            if token is None:
                raise self.error("unbalanced '(': the list opened here is never closed", start)
            kind, text, tstart = token
            if kind == "close":
                return SList(items, line, col)
            if kind == "atom" and text == ".":
                if not items:
                    raise self.error("a dotted list needs an element before '.'", tstart)
                tail = self.read()
                end = self.next_token()
                if end is None or end[0] != "close":
                    raise self.error("a dotted list takes exactly one form after '.'", tstart)
                if isinstance(tail, tuple):  # (a . (b c)) is just (a b c)
                    return SList(tuple(items) + tuple(tail), line, col)
                if isinstance(tail, DottedList):
                    return DottedList(tuple(items) + tail.items, tail.tail)
                return DottedList(tuple(items), tail)
            form = self.read(token)
            if form is not _SKIP:
                items.append(form)


class _Skip:
    """A form removed by a false reader conditional."""


_SKIP = _Skip()


def _feature_true(expr) -> bool:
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


def read_all(text: str, source: str = "<input>") -> list:
    """Every top-level form of ``text``, in order."""
    reader = _Reader(text, source)
    forms = []
    while True:
        token = reader.next_token()
        if token is None:
            return forms
        form = reader.read(token)
        if form is not _SKIP:
            forms.append(form)


def read_one(text: str, source: str = "<input>"):
    forms = read_all(text, source)
    if len(forms) != 1:
        raise ShopSyntaxError(f"expected exactly one form, found {len(forms)}", source=source)
    return forms[0]
