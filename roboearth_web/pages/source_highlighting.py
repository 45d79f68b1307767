"""Syntax highlighting of OWL sources for the document and revision pages.

Highlighting happens on the server with Pygments so the site needs no JavaScript library and works
offline. Pygments handles the 400 KB KnowRob file in well under 0.1 s, but the resulting markup is
several times the source's size; above ``KB_HIGHLIGHT_MAX_BYTES`` (settings, default 512 KiB) the
source is shown as numbered plain text instead. The markup is made once per source text and kept in
Django's cache (``roboearth_web.knowledge.derived``), keyed by the text's sha256.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

from django.conf import settings
from django.utils.html import escape
from django.utils.safestring import SafeString, mark_safe
from pygments import highlight
from pygments.formatters import HtmlFormatter
from pygments.lexer import Lexer
from pygments.lexers import JsonLdLexer, TurtleLexer, XmlLexer

from roboearth_web.knowledge import derived

DEFAULT_HIGHLIGHT_MAX_BYTES = 512 * 1024
CSS_CLASS = "source"

# N-Triples is a subset of Turtle, so the Turtle lexer colours it correctly.
_LEXERS: dict[str, type[Lexer]] = {
    "xml": XmlLexer,
    "turtle": TurtleLexer,
    "nt": TurtleLexer,
    "json-ld": JsonLdLexer,
}


@dataclass(frozen=True)
class HighlightedSource:
    """Markup for one source text; ``highlighted`` is False when it was too large to colour."""

    html: SafeString
    highlighted: bool
    line_count: int
    byte_count: int


def highlight_max_bytes() -> int:
    return int(getattr(settings, "KB_HIGHLIGHT_MAX_BYTES", DEFAULT_HIGHLIGHT_MAX_BYTES))


def source_highlight(source: str, format: str | None) -> HighlightedSource:
    """Return the source as HTML: coloured by Pygments when small enough, numbered plain text otherwise."""
    encoded = source.encode("utf-8")
    byte_count = len(encoded)
    line_count = source.count("\n") + (0 if source.endswith("\n") or not source else 1)
    lexer_format = (format or "").lower()
    do_highlight = lexer_format in _LEXERS and byte_count <= highlight_max_bytes()
    key = f"{hashlib.sha256(encoded).hexdigest()}:{lexer_format if do_highlight else '(plain)'}"
    html = derived.cached("highlight", key, lambda: _html(source, lexer_format if do_highlight else None))
    return HighlightedSource(
        html=mark_safe(html), highlighted=do_highlight, line_count=line_count, byte_count=byte_count
    )


def _html(source: str, lexer_format: str | None) -> str:
    return _pygments_html(source, _LEXERS[lexer_format]) if lexer_format else _plain_html(source)


def _pygments_html(source: str, lexer_class: type[Lexer]) -> str:
    formatter = HtmlFormatter(cssclass=CSS_CLASS, linenos="table", lineanchors="L", anchorlinenos=True)
    # stripnl=False keeps line numbers equal to the parser's: a parse error on line 12 is line 12 here.
    return highlight(source, lexer_class(stripnl=False, ensurenl=True), formatter)


def _plain_html(source: str) -> str:
    """Numbered lines without colouring: linear in the source size and cheap for the browser."""
    lines = source.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    rows = "".join(
        f'<span class="line" id="L-{number}"><a class="lineno" href="#L-{number}">{number}</a>{escape(text)}\n</span>'
        for number, text in enumerate(lines, start=1)
    )
    return f'<div class="{CSS_CLASS} plain"><pre>{rows}</pre></div>'


REGENERATE = (
    '.venv/bin/python -c "from roboearth_web.pages.source_highlighting import pygments_stylesheet; '
    "print(pygments_stylesheet(), end='')\" > static/css/pygments.css"
)


def pygments_stylesheet() -> str:
    """static/css/pygments.css: the colour rules for ``.source`` (a test checks the file is current)."""
    rules = HtmlFormatter(style="default", cssclass=CSS_CLASS).get_style_defs(f".{CSS_CLASS}")
    return f'/* Generated from Pygments\' "default" style; regenerate with:\n   {REGENERATE} */\n{rules}\n'
