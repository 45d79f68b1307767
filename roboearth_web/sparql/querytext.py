"""What the endpoint must know about a query's text before a store sees it: whether it is an update, whether
it calls out (``SERVICE``), whether it names its own dataset (``FROM``/``FROM NAMED``), and where a syntax
error is. Keywords are found on the text with its strings, IRIs and comments blanked out, so a literal
"SERVICE" or an IRI ending in ``#from`` is not mistaken for one.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import pyoxigraph as ox

_IRI_CHAR = re.compile(r'[^<>"{}|^`\\\s]')
_WORD = r"(?<![\w:?$\-.]){}(?![\w:\-])"
# on the blanked text (IRIs are spaces there): one prologue declaration at a time, each match linear
_DECLARATION = re.compile(r"\s*(?:PREFIX\s+[\w\-.]*:|BASE(?![\w:]))", re.IGNORECASE)
_UPDATE_WORD = re.compile(r"\s*(INSERT|DELETE|LOAD|CLEAR|CREATE|DROP|COPY|MOVE|ADD|WITH)(?![\w:])", re.IGNORECASE)
_POSITION = re.compile(r"error at (\d+):(\d+)")


class SparqlInputError(ValueError):
    """The request's query cannot be run; ``line``/``column`` say where when it does not parse."""

    def __init__(self, message: str, *, line: int | None = None, column: int | None = None, status: int = 400):
        super().__init__(message)
        self.message = message
        self.line = line
        self.column = column
        self.status = status


@dataclass(frozen=True)
class QueryDataset:
    """The ``FROM`` (default) and ``FROM NAMED`` graphs a query names; both None: it names none."""

    default: list[str] | None = None
    named: list[str] | None = None
    given: bool = False


def blanked(text: str) -> str:
    """The query with strings, IRIs and comments replaced by spaces (same length: positions still hold).
    One pass, linear in the length (an unterminated string runs to the end, as the parser would read it)."""
    out = list(text)
    n, i = len(text), 0

    def blank(a: int, b: int) -> None:
        out[a:b] = " " * (b - a)

    while i < n:
        c = text[i]
        if c in "\"'":
            long = text.startswith(c * 3, i)
            j = i + (3 if long else 1)
            while j < n:
                if text[j] == "\\":
                    j += 2
                elif long and text.startswith(c * 3, j):
                    j += 3
                    break
                elif not long and text[j] in (c, "\n", "\r"):
                    j += 1 if text[j] == c else 0
                    break
                else:
                    j += 1
            j = min(j, n)
            blank(i, j)
            i = max(j, i + 1)
        elif c == "#":
            j = i
            while j < n and text[j] not in "\n\r":
                j += 1
            blank(i, j)
            i = j
        elif c == "<":
            j = i + 1
            while j < n and _IRI_CHAR.match(text, j):
                j += 1
            if j < n and text[j] == ">":
                blank(i, j + 1)
                i = j + 1
            else:
                i += 1
        else:
            i += 1
    return "".join(out)


def has_keyword(text: str, keyword: str) -> bool:
    return re.search(_WORD.format(keyword), blanked(text), re.IGNORECASE) is not None


def _is_update(plain: str) -> bool:
    position = 0
    while match := _DECLARATION.match(plain, position):
        position = match.end()
    return _UPDATE_WORD.match(plain, position) is not None


_SYNTAX_CHECKER = ox.Store()  # empty and in memory: parsing a query against it reads nothing


def check_query(text: str, *, max_bytes: int) -> None:
    """Refuse what this read-only endpoint does not run, with what to do instead; a syntax error names the
    line and column pyoxigraph reports."""
    if not text or not text.strip():
        raise SparqlInputError(
            "no query: send it as ?query=..., as the form field query, or as application/sparql-query"
        )
    size = len(text.encode("utf-8"))
    if size > max_bytes:
        raise SparqlInputError(
            f"the query is {size:,} bytes; the limit is {max_bytes:,} bytes (SPARQL_MAX_QUERY_BYTES)", status=413
        )
    if "\x00" in text:
        raise SparqlInputError("the query contains a NUL character; remove it")
    plain = blanked(text)
    if _is_update(plain):
        raise SparqlInputError(
            "this endpoint is read-only: SPARQL updates are refused; change documents through the site or "
            "POST /api/documents/{slug}/revisions/create/"
        )
    if re.search(_WORD.format("SERVICE"), plain, re.IGNORECASE):
        raise SparqlInputError("federated queries (SERVICE) are not allowed: the endpoint answers from its own graphs")
    try:
        # SELECT, CONSTRUCT and DESCRIBE are evaluated lazily (nothing happens until read); ASK over an
        # empty store is immediate. SERVICE, the one clause that would reach out, was refused above.
        _SYNTAX_CHECKER.query(text)
    except SyntaxError as exc:
        message = str(exc)
        match = _POSITION.search(message)
        line, column = (int(match.group(1)), int(match.group(2))) if match else (None, None)
        raise SparqlInputError(f"the query does not parse: {message}", line=line, column=column) from None
    except (OSError, ValueError) as exc:
        raise SparqlInputError(f"the query cannot be run: {exc}") from None


def query_dataset(text: str) -> QueryDataset:
    """The graphs the query's own ``FROM``/``FROM NAMED`` clauses name (read with rdflib's SPARQL parser,
    which resolves prefixed names and BASE); a query without them names none."""
    if not has_keyword(text, "FROM"):
        return QueryDataset()
    from rdflib.plugins.sparql.algebra import translateQuery
    from rdflib.plugins.sparql.parser import parseQuery

    try:
        clauses = translateQuery(parseQuery(text)).algebra.get("datasetClause") or []
    except Exception as exc:  # noqa: BLE001 (rdflib raises many kinds; any means "cannot read the FROM clauses")
        raise SparqlInputError(
            f"cannot read the query's FROM clauses ({type(exc).__name__}: {str(exc)[:200]}); leave them out "
            "(the default graph is then every document you may read) or pass default-graph-uri / named-graph-uri"
        ) from None
    default = [str(c["default"]) for c in clauses if "default" in c]
    named = [str(c["named"]) for c in clauses if "named" in c]
    return QueryDataset(default=default, named=named, given=bool(default or named))
