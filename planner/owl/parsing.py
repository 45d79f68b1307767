"""Safe parsing of RDF documents that strangers upload: the one parser of the code base.

Every reader of RDF (the site, the API, ``import_owl``, the ``planner`` and ``simulator`` commands)
goes through :func:`parse_rdf` (or its cached front, :func:`planner.owl.cache.parse_cached`), so
the guards below hold everywhere. Each parse costs time and memory linear in the document's size:

- **RDF/XML**: rdflib's parser, on its own, is a denial-of-service target. It expands nested
  internal entities (a "billion laughs" file hangs it; a 579-byte quadratic-blowup file costs
  13 s of CPU) and concatenates a literal's character data chunk by chunk, which is quadratic in
  the number of chunks. Forbidding every entity (defusedxml's ``forbid_entities``) is not an
  answer either: nearly every real KnowRob/RoboEarth file declares harmless shortcuts such as
  ``<!ENTITY owl "http://www.w3.org/2002/07/owl#">``. So:

  1. A screening pass with expat, before rdflib sees a byte. It refuses an external DTD subset,
     external, unparsed and parameter entities, entity values that contain markup or another
     entity reference (no nesting means each reference expands at most once, to a short text),
     too many or too long entity declarations, and stops as soon as the document's expanded text
     outgrows a budget proportional to its size. Nothing is ever fetched or read from disk: no
     handler that could resolve an external reference is installed. The same pass reports
     malformed XML with its line, column and what was expected.
  2. rdflib's own RDF/XML handler then builds the graph, driven by an expat reader that buffers
     character data (so literals arrive in 64 KiB pieces, not per line or per entity) and never
     resolves external entities.

- **Turtle**: rdflib's notation3 parser builds a ``\"\"\"long string\"\"\"`` with ``ustr += piece``
  per line, quadratic in the number of lines (a 1.1 MB literal of short lines: 5 s of CPU, 4.95 MB
  past any worker timeout). Here the same parser runs with a string reader that collects the
  pieces and joins them once.
- **N-Triples**: rdflib's reader keeps an unread buffer it re-slices and re-scans per 2 KiB read,
  quadratic in the length of one line (a 1 MB literal: 3.5 s), and it cannot say on which line an
  error is. Here the same line parser runs over the decoded text by index, counting lines, so an
  error names its line without a second pass (and nothing is ever printed).
- **JSON-LD** can refer to remote documents (a remote ``@context`` or ``@import``): such
  documents are refused with a message that says to inline the context.

Every document may hold at most :data:`DEFAULT_MAX_TRIPLES` triples (``max_triples``), counted as
the parser adds them, so a huge document stops early. Text is UTF-8, or UTF-16/UTF-32 announced
by a byte-order mark; RDF/XML may also declare another encoding. Every failure is an
:class:`OwlParseError` naming the source (a file name, never ``<string>`` when the caller gave
one), line and column; a size limit reached is an :class:`OwlLimitError` saying which limit and
how big the input was.
"""

from __future__ import annotations

import codecs
import io
import json
import re
import xml.sax
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, NoReturn
from xml.parsers import expat
from xml.sax.expatreader import ExpatParser
from xml.sax.handler import ErrorHandler, feature_external_ges, feature_external_pes, feature_namespaces

import rdflib
from rdflib.exceptions import ParserError
from rdflib.parser import InputSource, Parser
from rdflib.plugins.parsers.notation3 import BadSyntax, RDFSink, SinkParser, interesting
from rdflib.plugins.parsers.ntriples import NTGraphSink, W3CNTriplesParser
from rdflib.plugins.parsers.rdfxml import RDFXMLHandler
from rdflib.plugins.stores.memory import Memory

from .formats import FORMAT_NAMES, format_named, guess_format

__all__ = [
    "DEFAULT_LIMITS",
    "DEFAULT_MAX_TRIPLES",
    "EntityLimits",
    "OwlLimitError",
    "OwlParseError",
    "decode_text",
    "guess_format",
    "parse_rdf",
]

_XML_NS = "http://www.w3.org/XML/1998/namespace"
_SAFE_XML_PLUGIN = "planner-safe-rdfxml"
_LINEAR_TURTLE_PLUGIN = "planner-linear-turtle"
_LINEAR_NT_PLUGIN = "planner-linear-nt"
_PLUGINS = {"xml": _SAFE_XML_PLUGIN, "turtle": _LINEAR_TURTLE_PLUGIN, "nt": _LINEAR_NT_PLUGIN, "json-ld": "json-ld"}
_LABELS = {"xml": "RDF/XML", "turtle": "Turtle", "nt": "N-Triples", "json-ld": "JSON-LD"}

# The most triples one document may hold. KnowRob's knowrob.owl, the largest real file, has about
# 30,000; half a million is 17 times that and still parses in well under a minute.
DEFAULT_MAX_TRIPLES = 500_000

# What error messages call a document whose caller gave it no name.
UNNAMED = "<upload>"


class OwlParseError(ValueError):
    """An RDF document that cannot be accepted: malformed, hostile, or too large.

    ``line`` and ``column`` are 1-based and None when the parser could not tell.
    """

    def __init__(
        self, message: str, *, source: str = UNNAMED, line: int | None = None, column: int | None = None
    ) -> None:
        self.message = message
        self.source = source
        self.line = line
        self.column = column
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.source
        if self.line is not None:
            where += f":{self.line}"
            if self.column is not None:
                where += f":{self.column}"
        return f"{where}: {self.message}"

    def __reduce__(self) -> tuple[Any, ...]:  # keep the keyword-only fields when pickled (Celery results)
        return (_rebuild_parse_error, (self.message, self.source, self.line, self.column))


class OwlLimitError(OwlParseError):
    """A document refused because it reached a size limit (triples, bytes, entity expansion, nesting).

    ``limit`` names the limit (``"max_triples"``, ``"max_bytes"``, ``"entity expansion"``, ...) and
    ``input_bytes`` is the size of the document that reached it; the site answers 400 with the message.
    """

    def __init__(
        self,
        message: str,
        *,
        limit: str,
        input_bytes: int,
        source: str = UNNAMED,
        line: int | None = None,
        column: int | None = None,
    ) -> None:
        self.limit = limit
        self.input_bytes = input_bytes
        super().__init__(message, source=source, line=line, column=column)

    def __reduce__(self) -> tuple[Any, ...]:
        return (
            _rebuild_limit_error,
            (self.message, self.limit, self.input_bytes, self.source, self.line, self.column),
        )


def _rebuild_parse_error(message: str, source: str, line: int | None, column: int | None) -> OwlParseError:
    return OwlParseError(message, source=source, line=line, column=column)


def _rebuild_limit_error(
    message: str, limit: str, input_bytes: int, source: str, line: int | None, column: int | None
) -> OwlLimitError:
    return OwlLimitError(message, limit=limit, input_bytes=input_bytes, source=source, line=line, column=column)


@dataclass(frozen=True)
class EntityLimits:
    """How much of XML's entity machinery an uploaded document may use.

    The defaults leave a wide margin over real KnowRob files (at most 17 declarations, values
    under 60 characters, expanded text under half the file size again).
    """

    max_entities: int = 128
    max_value_chars: int = 512
    expansion_factor: int = 5  # expanded text (element text + attribute values) per input byte
    expansion_floor: int = 64 * 1024  # small files may still expand to this many characters


DEFAULT_LIMITS = EntityLimits()


# --------------------------------------------------------------------------------------------
# public entry point


def parse_rdf(
    data: bytes | str,
    *,
    format: str | None = None,
    source: str = UNNAMED,
    base_iri: str | None = None,
    max_bytes: int | None = None,
    max_triples: int = DEFAULT_MAX_TRIPLES,
    limits: EntityLimits = DEFAULT_LIMITS,
) -> rdflib.Graph:
    """Parse ``data`` into a new graph, refusing anything unsafe.

    ``format`` is a name from :data:`planner.owl.formats.FORMATS` (or an alias); when None it is
    guessed from ``source`` (as a file name) and the content. ``source`` is what messages call the
    document: pass its file name. ``base_iri`` resolves relative IRIs (``rdf:about=""``).
    ``max_bytes`` bounds the encoded size, ``max_triples`` the triples (default
    :data:`DEFAULT_MAX_TRIPLES`); both raise :class:`OwlLimitError`. A ``str`` is encoded as UTF-8:
    pass the uploaded bytes when a byte-order mark or an XML declaration names another encoding.
    """
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    size = len(raw)
    if max_bytes is not None and size > max_bytes:
        raise OwlLimitError(
            f"the document is {size:,} bytes; the upload limit is {max_bytes:,} bytes "
            "(KB_MAX_UPLOAD_BYTES). Split it into several documents linked by owl:imports.",
            limit="max_bytes",
            input_bytes=size,
            source=source,
        )
    raw = _transcode_bom(raw, source)
    if not raw.strip():
        raise OwlParseError("the document is empty; expected RDF/XML, Turtle, N-Triples or JSON-LD", source=source)
    if format is None:
        name = guess_format(raw, None if source.startswith("<") else source)
    else:
        try:
            name = format_named(format).name
        except ValueError as exc:
            raise OwlParseError(str(exc), source=source) from None
    if name not in FORMAT_NAMES:  # pragma: no cover - format_named only returns the four
        raise OwlParseError(f"no parser for {name!r}", source=source)
    if name != "xml":
        _require_utf8(raw, name, source)
    store = _BoundedMemory(max_triples, size, source)
    graph = rdflib.Graph(store=store)
    if name == "xml":
        _screen_xml(raw, source, limits)
    elif name == "json-ld":
        _screen_json_ld(raw, source)
    _parse_with(graph, raw, name, source, base_iri)
    store.remaining = None  # the limit guards the parse only; callers may add to their graph
    return graph


def decode_text(raw: bytes, *, source: str = UNNAMED) -> tuple[str, str]:
    """The text of an uploaded document and the encoding that gives its bytes back.

    A byte-order mark (UTF-8, UTF-16, UTF-32) decides; else UTF-8; else the encoding an XML
    declaration names. Raises :class:`OwlParseError` (naming ``source`` and the first bad byte's
    line and column) when none decodes it.
    """
    for bom, codec, _label in _BOMS:
        if raw.startswith(bom):
            try:
                return raw.decode(codec), codec
            except UnicodeDecodeError as exc:
                raise _undecodable(raw, exc, codec, source) from None
    try:
        return raw.decode("utf-8"), "utf-8"
    except UnicodeDecodeError as exc:
        first_error = exc
    declared = _XML_DECLARED_ENCODING.match(raw)
    if declared:
        encoding = declared.group(1).decode("ascii")
        try:
            return raw.decode(encoding), encoding
        except (LookupError, UnicodeDecodeError):
            pass
    raise _undecodable(raw, first_error, "utf-8", source)


# --------------------------------------------------------------------------------------------
# encodings

# UTF-32 first: its little-endian mark begins with UTF-16's.
_BOMS: tuple[tuple[bytes, str, str], ...] = (
    (codecs.BOM_UTF32_LE, "utf-32", "UTF-32"),
    (codecs.BOM_UTF32_BE, "utf-32", "UTF-32"),
    (codecs.BOM_UTF8, "utf-8-sig", "UTF-8"),
    (codecs.BOM_UTF16_LE, "utf-16", "UTF-16"),
    (codecs.BOM_UTF16_BE, "utf-16", "UTF-16"),
)
_XML_DECLARED_ENCODING = re.compile(rb"""^\s*<\?xml[^>]*?encoding\s*=\s*["']([A-Za-z0-9._-]+)["']""")
_XML_DECLARATION_ENCODING = re.compile(r"""^(\s*<\?xml[^>]*?encoding\s*=\s*)(["'])[A-Za-z0-9._-]+\2""")


def _transcode_bom(raw: bytes, source: str) -> bytes:
    """UTF-16 and UTF-32 text announced by a byte-order mark, as UTF-8 (an XML declaration's
    encoding rewritten to match); a UTF-8 mark dropped; anything else unchanged."""
    for bom, codec, _label in _BOMS:
        if raw.startswith(bom):
            try:
                text = raw.decode(codec)
            except UnicodeDecodeError as exc:
                raise _undecodable(raw, exc, codec, source) from None
            text = _XML_DECLARATION_ENCODING.sub(r"\1\2UTF-8\2", text, count=1)
            return text.encode("utf-8")
    return raw


def _require_utf8(raw: bytes, name: str, source: str) -> None:
    try:
        raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _undecodable(raw, exc, "utf-8", source, _LABELS[name]) from None


def _undecodable(
    raw: bytes, exc: UnicodeDecodeError, codec: str, source: str, label: str | None = None
) -> OwlParseError:
    label_of = {codec_: text for _, codec_, text in _BOMS}
    encoding = label_of.get(codec, codec.upper())
    start = exc.start
    if codec in ("utf-16", "utf-32"):  # no line and column: counting them would need the decoded text
        return OwlParseError(
            f"the document starts with a {encoding} byte-order mark but byte {start:,} "
            f"(0x{raw[start : start + 1].hex()}) is not {encoding}: {exc.reason}; save it again as UTF-8",
            source=source,
        )
    line = raw.count(b"\n", 0, start) + 1
    column = start - (raw.rfind(b"\n", 0, start) + 1) + 1
    what = f"{label} documents are" if label else "the document must be"
    return OwlParseError(
        f"byte 0x{raw[start : start + 1].hex()} is not UTF-8 text ({exc.reason}); {what} UTF-8, or "
        "UTF-16 with a byte-order mark: save the file as UTF-8",
        source=source,
        line=line,
        column=column,
    )


# --------------------------------------------------------------------------------------------
# the triple limit


class _BoundedMemory(Memory):
    """rdflib's in-memory store, refusing more than ``remaining`` additions while it is not None."""

    def __init__(self, limit: int, input_bytes: int, source: str) -> None:
        super().__init__()
        self.remaining: int | None = limit
        self._limit = limit
        self._input_bytes = input_bytes
        self._source = source

    def add(self, triple: Any, context: Any, quoted: bool = False) -> None:
        if self.remaining is not None:
            self.remaining -= 1
            if self.remaining < 0:
                self.remaining = None
                raise OwlLimitError(
                    f"the document ({self._input_bytes:,} bytes) holds more than {self._limit:,} triples, the "
                    "most one document may hold (max_triples); split it into several documents linked by "
                    "owl:imports",
                    limit="max_triples",
                    input_bytes=self._input_bytes,
                    source=self._source,
                )
        super().add(triple, context, quoted)


# --------------------------------------------------------------------------------------------
# driving rdflib and translating its errors


def _parse_with(graph: rdflib.Graph, raw: bytes, name: str, source: str, base_iri: str | None) -> None:
    plugin = _PLUGINS[name]
    try:
        if name == "xml":
            # a byte stream, so that expat honours the XML declaration's encoding (data= means UTF-8)
            graph.parse(source=io.BytesIO(raw), format=plugin, publicID=base_iri)
        elif name == "nt":  # the N-Triples reader names the source in its errors
            graph.parse(data=raw, format=plugin, publicID=base_iri, planner_source=source)
        else:
            graph.parse(data=raw, format=plugin, publicID=base_iri)
    except OwlParseError:
        raise
    except BadSyntax as exc:
        raise _from_bad_syntax(exc, source) from None
    except xml.sax.SAXParseException as exc:
        column = exc.getColumnNumber()
        raise OwlParseError(
            f"malformed RDF/XML: {exc.getMessage()}",
            source=source,
            line=exc.getLineNumber(),
            column=None if column is None else column + 1,
        ) from None
    except json.JSONDecodeError as exc:
        raise OwlParseError(f"malformed JSON-LD: {exc.msg}", source=source, line=exc.lineno, column=exc.colno) from None
    except ParserError as exc:
        raise _from_rdflib_parser_error(exc, name, source) from None
    except RecursionError:
        # rdflib's Turtle and JSON-LD parsers recurse once per nested [ ], ( ) or object
        raise _too_deep(name, source, len(raw)) from None
    except AssertionError as exc:
        # notation3 asserts on some Turtle mistakes
        raise _from_turtle_assertion(exc, raw, name, source) from None
    except (ValueError, TypeError, KeyError, AttributeError, IndexError) as exc:
        # rdflib raises plain exceptions for some structural mistakes (e.g. a bad rdf:parseType).
        raise OwlParseError(f"the {_LABELS[name]} parser rejected the document: {exc}", source=source) from None


def _too_deep(name: str, source: str, input_bytes: int) -> OwlLimitError:
    return OwlLimitError(
        f"the {_LABELS.get(name, 'RDF/XML')} document ({input_bytes:,} bytes) nests blank nodes, lists or objects "
        "too deeply to be read; give deeply nested nodes names (IRIs) instead of nesting them",
        limit="nesting depth",
        input_bytes=input_bytes,
        source=source,
    )


def _from_bad_syntax(exc: BadSyntax, source: str) -> OwlParseError:
    """notation3's BadSyntax keeps the text and an index; turn them into line and column."""
    text: object = getattr(exc, "_str", None)
    index = getattr(exc, "_i", None)
    why = str(getattr(exc, "_why", exc))
    line = column = None
    if isinstance(text, (str, bytes)) and isinstance(index, int):
        if isinstance(text, bytes):
            # BadSyntax keeps UTF-8 bytes but a character index: decode to count in characters
            text = text.decode("utf-8", errors="replace")
        assert isinstance(text, str)
        if not 0 <= index <= len(text):  # e.g. "unterminated URI reference": -1, the '>' never came
            index = len(text.rstrip())
        line = text.count("\n", 0, index) + 1
        column = index - (text.rfind("\n", 0, index) + 1) + 1
        near = text[index : index + 40].split("\n", 1)[0].strip()
        if near:
            why = f"{why} (near {near!r})"
    return OwlParseError(f"malformed Turtle: {why}", source=source, line=line, column=column)


_ASSERTED_AT = re.compile(r"^(.*?) at \^ in (.*)\^(.*)$", re.S)


def _from_turtle_assertion(exc: AssertionError, raw: bytes, name: str, source: str) -> OwlParseError:
    """notation3's assertions carry text around the error (``... at ^ in BEFORE^AFTER``): find it."""
    message = str(exc) or "the document is not valid"
    if name != "turtle":
        return OwlParseError(f"the {_LABELS[name]} parser rejected the document: {message}", source=source)
    match = _ASSERTED_AT.match(message)
    if not match:
        return OwlParseError(f"malformed Turtle: {message}", source=source)
    why, before, after = match.groups()
    text = raw.decode("utf-8", errors="replace")
    found = text.find(before + after)
    if found < 0:
        return OwlParseError(f"malformed Turtle: {why}", source=source)
    index = found + len(before)
    line = text.count("\n", 0, index) + 1
    column = index - (text.rfind("\n", 0, index) + 1) + 1
    near = text[max(0, index - 1) : index + 40].split("\n", 1)[0].strip()
    return OwlParseError(
        f"malformed Turtle: {why}" + (f" (near {near!r})" if near else ""), source=source, line=line, column=column
    )


_LOCATED = re.compile(r":(\d+):(\d+): (.*)$", re.S)


def _from_rdflib_parser_error(exc: ParserError, name: str, source: str) -> OwlParseError:
    message = str(getattr(exc, "msg", exc))
    if name == "xml":
        match = _LOCATED.search(message)
        if match:
            return OwlParseError(
                f"invalid RDF/XML: {match.group(3)}",
                source=source,
                line=int(match.group(1)),
                column=int(match.group(2)) + 1,
            )
        return OwlParseError(f"invalid RDF/XML: {message}", source=source)
    return OwlParseError(f"the {_LABELS[name]} parser rejected the document: {message}", source=source)


# --------------------------------------------------------------------------------------------
# RDF/XML: screening pass


# References that expand to one character and cannot nest: allowed inside entity values.
_HARMLESS_REFERENCES = re.compile(r"&(?:amp|lt|gt|quot|apos|#[0-9]+|#x[0-9a-fA-F]+);")


class _Refusal(Exception):
    """Raised inside expat callbacks to stop the screening pass with a message."""

    def __init__(self, message: str, limit: str | None = None) -> None:
        super().__init__(message)
        self.limit = limit


def _screen_xml(raw: bytes, source: str, limits: EntityLimits) -> None:
    """One expat pass over the whole document; see the module docstring for what it refuses."""
    parser = expat.ParserCreate()
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    size = len(raw)
    budget = max(limits.expansion_floor, limits.expansion_factor * size)
    counts = {"entities": 0, "chars": 0}
    open_elements: list[tuple[str, int]] = []

    def doctype_start(name: str, system_id: str | None, public_id: str | None, has_internal_subset: bool) -> None:  # noqa: ARG001
        if system_id or public_id:
            raise _Refusal(
                f"the DOCTYPE refers to an external DTD ({system_id or public_id!s}); external DTDs are "
                "never fetched. Remove the SYSTEM/PUBLIC part and declare the entities inline."
            )

    def entity_decl(
        name: str,
        is_parameter: bool,
        value: str | None,
        base: str | None,  # noqa: ARG001
        system_id: str | None,
        public_id: str | None,
        notation: str | None,
    ) -> None:
        if is_parameter:
            raise _Refusal(
                f"parameter entity %{name}; is not allowed (only simple internal entities "
                'such as <!ENTITY owl "http://www.w3.org/2002/07/owl#"> are accepted)'
            )
        if system_id or public_id or notation or value is None:
            raise _Refusal(
                f"external entity &{name}; ({system_id or public_id or notation}) is not allowed: "
                "external entities are never read. Replace it by its text."
            )
        counts["entities"] += 1
        if counts["entities"] > limits.max_entities:
            raise _Refusal(
                f"more than {limits.max_entities} entity declarations in a document of {size:,} bytes; this looks "
                "like an entity-expansion attack, not an ontology",
                limit="entity declarations",
            )
        if "&" in _HARMLESS_REFERENCES.sub("", value) or "%" in value or "<" in value:
            raise _Refusal(
                f"entity &{name}; refers to another entity or contains markup; nested entities "
                "are refused because they allow exponential expansion ('billion laughs')"
            )
        if len(value) > limits.max_value_chars:
            raise _Refusal(
                f"entity &{name}; is {len(value):,} characters long (limit "
                f"{limits.max_value_chars}); long entities allow quadratic blowup attacks",
                limit="entity length",
            )

    def unparsed_entity_decl(
        name: str,
        base: str | None,  # noqa: ARG001
        system_id: str | None,
        public_id: str | None,  # noqa: ARG001
        notation: str | None,  # noqa: ARG001
    ) -> None:
        raise _Refusal(f"unparsed external entity &{name}; ({system_id}) is not allowed")

    def external_ref(context: str | None, base: str | None, system_id: str | None, public_id: str | None) -> int:  # noqa: ARG001
        raise _Refusal(f"reference to external content ({system_id or public_id}) is not allowed")

    def skipped(name: str, is_parameter: bool) -> None:
        sign = "%" if is_parameter else "&"
        raise _Refusal(f"reference to undeclared entity {sign}{name}; declare it in the DOCTYPE")

    def spend(amount: int) -> None:
        counts["chars"] += amount
        if counts["chars"] > budget:
            raise _Refusal(
                f"entity references expand the document beyond {budget:,} characters "
                f"({limits.expansion_factor}x its {size:,} bytes); refused as an expansion attack",
                limit="entity expansion",
            )

    def start(name: str, attrs: dict[str, str]) -> None:
        open_elements.append((name, parser.CurrentLineNumber))
        spend(sum(len(v) for v in attrs.values()))

    def end(name: str) -> None:  # noqa: ARG001
        open_elements.pop()

    def characters(text: str) -> None:
        spend(len(text))

    parser.StartDoctypeDeclHandler = doctype_start
    parser.EntityDeclHandler = entity_decl
    parser.UnparsedEntityDeclHandler = unparsed_entity_decl
    parser.ExternalEntityRefHandler = external_ref
    parser.SkippedEntityHandler = skipped
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = characters
    try:
        parser.Parse(raw, True)
    except _Refusal as refusal:
        message = f"unsafe XML refused: {refusal}"
        line, column = parser.CurrentLineNumber, parser.CurrentColumnNumber + 1
        if refusal.limit is not None:
            raise OwlLimitError(
                message, limit=refusal.limit, input_bytes=size, source=source, line=line, column=column
            ) from None
        raise OwlParseError(message, source=source, line=line, column=column) from None
    except expat.ExpatError as exc:
        raise OwlParseError(
            _describe_expat_error(exc, raw, open_elements), source=source, line=exc.lineno, column=exc.offset + 1
        ) from None


def _describe_expat_error(exc: expat.ExpatError, raw: bytes, open_elements: list[tuple[str, int]]) -> str:
    """expat's message plus what was expected there, and the offending text."""
    message = expat.errors.messages[exc.code]
    hint = ""
    if message == expat.errors.XML_ERROR_TAG_MISMATCH and open_elements:
        name, line = open_elements[-1]
        hint = f"; expected </{name}> to close <{name}> opened at line {line}"
    elif message == expat.errors.XML_ERROR_NO_ELEMENTS and open_elements:
        name, line = open_elements[-1]
        hint = f"; the file ends early: expected </{name}> to close <{name}> opened at line {line}"
    elif message == expat.errors.XML_ERROR_NO_ELEMENTS:
        hint = "; expected a root element such as <rdf:RDF>"
    elif message == expat.errors.XML_ERROR_JUNK_AFTER_DOC_ELEMENT:
        hint = "; expected nothing but comments after the root element's end tag"
    elif message == expat.errors.XML_ERROR_UNCLOSED_TOKEN and open_elements:
        hint = f"; expected the end of <{open_elements[-1][0]}>"
    elif message == expat.errors.XML_ERROR_UNDEFINED_ENTITY:
        hint = '; declare the entity in the DOCTYPE, e.g. <!ENTITY owl "http://www.w3.org/2002/07/owl#">'
    elif message == expat.errors.XML_ERROR_UNBOUND_PREFIX:
        hint = '; declare the prefix with xmlns:prefix="..."'
    elif message == expat.errors.XML_ERROR_INVALID_TOKEN:
        hint = "; expected a tag, a comment (<!-- ... -->) or text"
    near = _excerpt(raw, exc.lineno, exc.offset)
    return f"malformed XML: {message}{hint}" + (f" (near {near!r})" if near else "")


def _excerpt(raw: bytes, line: int, column: int, width: int = 40) -> str:
    """The text at ``line``/``column``, found without splitting the whole document into lines."""
    start = 0
    for _ in range(line - 1):
        start = raw.find(b"\n", start) + 1
        if start == 0:
            return ""
    stop = raw.find(b"\n", start)
    text = raw[start : stop if stop >= 0 else len(raw)].decode("utf-8", errors="replace").rstrip("\r")
    return text[max(0, column - 5) : column + width].strip()


# --------------------------------------------------------------------------------------------
# RDF/XML: rdflib's handler on a reader that buffers text and resolves nothing


class _BufferedExpatReader(ExpatParser):
    """xml.sax's expat reader with character data buffered and external entities refused.

    Buffering matters because rdflib accumulates a literal with ``data += chunk``: per-line or
    per-entity chunks make that quadratic; 64 KiB chunks make it negligible.
    """

    def reset(self) -> None:
        super().reset()
        parser = self._parser  # type: ignore[attr-defined]  # set by reset(), not declared in typeshed
        parser.buffer_text = True
        parser.buffer_size = 1 << 16
        parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)

    def external_entity_ref(self, context: str, base: str | None, sysid: str, pubid: str | None) -> int:  # noqa: ARG002
        raise xml.sax.SAXNotSupportedException(f"external entity {sysid or pubid} refused")


class SafeRdfXmlParser(Parser):
    """An rdflib parser plugin: rdflib's RDF/XML handler driven by :class:`_BufferedExpatReader`.

    Only call it on screened input (see :func:`parse_rdf`); the screening is what bounds entities.
    """

    def parse(self, source: InputSource, sink: rdflib.Graph, **args: Any) -> None:
        reader = _BufferedExpatReader()
        reader.start_namespace_decl("xml", _XML_NS)  # as rdflib's create_parser does
        reader.setFeature(feature_namespaces, 1)
        reader.setFeature(feature_external_ges, 0)
        reader.setFeature(feature_external_pes, 0)
        handler = RDFXMLHandler(sink)
        handler.setDocumentLocator(source)  # type: ignore[arg-type]
        preserve = args.get("preserve_bnode_ids")
        if preserve is not None:
            handler.preserve_bnode_ids = preserve
        reader.setContentHandler(handler)  # type: ignore[arg-type]  # rdflib's handler is duck-typed
        reader.setErrorHandler(ErrorHandler())
        reader.parse(source)


# --------------------------------------------------------------------------------------------
# Turtle: notation3 with a linear string reader


class _LinearSinkParser(SinkParser):
    """rdflib's notation3 parser whose string constants are built by joining their pieces once."""

    def strconst(self, argstr: str, i: int, delim: str) -> tuple[int, str]:
        """Parse a string constant delimited by ``delim`` starting at ``i``: (index after it, value).

        The same grammar and escapes as :meth:`SinkParser.strconst`, with the value collected in a
        list (rdflib's ``ustr += piece`` copies the whole value per line of a long string).
        """
        delim1 = delim[0]
        delim2, delim3, delim4, delim5 = delim1 * 2, delim1 * 3, delim1 * 4, delim1 * 5
        j = i
        parts: list[str] = []
        startline = self.lines
        end = len(argstr)
        while j < end:
            if argstr[j] == delim1:
                if delim == delim1:  # " or ': done
                    return j + 1, "".join(parts)
                if delim == delim3:  # """ or ''': done unless this quote is inside the string
                    if argstr[j : j + 5] == delim5:
                        parts.append(delim2)
                        return j + 5, "".join(parts)
                    if argstr[j : j + 4] == delim4:
                        parts.append(delim1)
                        return j + 4, "".join(parts)
                    if argstr[j : j + 3] == delim3:
                        return j + 3, "".join(parts)
                    j += 1
                    parts.append(delim1)
                    continue
            m = interesting.search(argstr, j)
            if m is None:
                raise BadSyntax(
                    self._thisDoc, startline, argstr, j, "a string is not closed: expected its closing quote"
                )
            i = m.start()
            parts.append(argstr[j:i])
            ch = argstr[i]
            if ch == delim1:
                j = i
                continue
            if ch in {'"', "'"}:
                parts.append(ch)
                j = i + 1
                continue
            if ch in {"\r", "\n"}:
                if delim == delim1:
                    raise BadSyntax(self._thisDoc, startline, argstr, i, "newline found in string literal")
                self.lines += 1
                parts.append(ch)
                j = i + 1
                self.startOfLine = j
                continue
            # a backslash escape
            j = i + 1
            ch = argstr[j : j + 1]
            if not ch:
                raise BadSyntax(self._thisDoc, startline, argstr, i, "unterminated string literal (2)")
            k = "abfrtvn\\\"'".find(ch)
            if k >= 0:
                parts.append("\a\b\f\r\t\v\n\\\"'"[k])
                j += 1
            elif ch == "u":
                j, ch = self.uEscape(argstr, j + 1, startline)
                parts.append(ch)
            elif ch == "U":
                j, ch = self.UEscape(argstr, j + 1, startline)
                parts.append(ch)
            else:
                self._bad(argstr, i, "bad escape")
        self._bad(argstr, i, "unterminated string literal")

    def _bad(self, argstr: str, i: int, why: str) -> NoReturn:
        raise BadSyntax(self._thisDoc, self.lines, argstr, i, why)


class LinearTurtleParser(Parser):
    """An rdflib parser plugin: rdflib's Turtle parser with :class:`_LinearSinkParser`'s strings."""

    def parse(self, source: InputSource, sink: rdflib.Graph, **args: Any) -> None:  # noqa: ARG002
        rdf_sink = RDFSink(sink)
        base = sink.absolutize(source.getPublicId() or source.getSystemId() or "")
        parser = _LinearSinkParser(rdf_sink, baseURI=base, turtle=True)
        # the bytes, not rdflib's text stream: that one translates newlines (a CR LF inside a long
        # string would lose its CR)
        stream = source.getByteStream() or source.getCharacterStream()
        assert stream is not None
        parser.loadBuf(stream.read())
        for prefix, namespace in parser._bindings.items():
            sink.bind(prefix, namespace)


# --------------------------------------------------------------------------------------------
# N-Triples: rdflib's line parser over the text by index, counting lines


_NT_LINE = re.compile(r"([^\r\n]*)(?:\r\n|\r|\n|$)")


class _LineNumberedNTriplesParser(W3CNTriplesParser):
    """rdflib's N-Triples line parser reading lines from the whole text by index, so a long line is
    read in one piece (rdflib's reader re-scans its buffer per 2 KiB) and each error has its line."""

    __slots__ = ()

    def parse_text(self, text: str, source: str) -> None:
        for number, line in _lines(text):
            self.line = line
            try:
                self.parseline()
            except ParserError as exc:
                detail = str(getattr(exc, "msg", exc))
                if len(detail) > 160:
                    detail = detail[:157] + "..."
                raise OwlParseError(
                    f"malformed N-Triples: {detail}; expected <subject> <predicate> <object> . on one line",
                    source=source,
                    line=number,
                    column=1,
                ) from None


def _lines(text: str) -> Iterator[tuple[int, str]]:
    position, end, number = 0, len(text), 0
    while position < end:
        match = _NT_LINE.match(text, position)
        assert match is not None  # the pattern matches the empty string at worst
        number += 1
        yield number, match.group(1)
        position = match.end() if match.end() > position else end


class LinearNTriplesParser(Parser):
    """An rdflib parser plugin: :class:`_LineNumberedNTriplesParser` into the graph."""

    def parse(self, source: InputSource, sink: rdflib.Graph, **args: Any) -> None:
        stream = source.getByteStream() or source.getCharacterStream()
        assert stream is not None
        data = stream.read()
        text = data.decode("utf-8") if isinstance(data, bytes) else data
        name = str(args.get("planner_source", UNNAMED))
        _LineNumberedNTriplesParser(NTGraphSink(sink)).parse_text(text.removeprefix("\ufeff"), name)


rdflib.plugin.register(_SAFE_XML_PLUGIN, Parser, __name__, "SafeRdfXmlParser")
rdflib.plugin.register(_LINEAR_TURTLE_PLUGIN, Parser, __name__, "LinearTurtleParser")
rdflib.plugin.register(_LINEAR_NT_PLUGIN, Parser, __name__, "LinearNTriplesParser")


# --------------------------------------------------------------------------------------------
# JSON-LD: nothing remote


def _screen_json_ld(raw: bytes, source: str) -> None:
    try:
        document = json.loads(raw.decode("utf-8-sig"))
    except json.JSONDecodeError as exc:
        raise OwlParseError(f"malformed JSON-LD: {exc.msg}", source=source, line=exc.lineno, column=exc.colno) from None
    except RecursionError:
        raise _too_deep("json-ld", source, len(raw)) from None
    try:
        remote = _remote_context(document)
    except RecursionError:
        raise _too_deep("json-ld", source, len(raw)) from None
    if remote is not None:
        raise OwlParseError(
            f"JSON-LD refers to a remote context ({remote}); remote contexts are never fetched. "
            "Inline the context object in the document.",
            source=source,
            line=_line_of(raw, remote),
        )


def _remote_context(node: Any) -> str | None:
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "@context":
                for item in value if isinstance(value, list) else [value]:
                    if isinstance(item, str):
                        return item
                    if isinstance(item, dict) and isinstance(item.get("@import"), str):
                        return str(item["@import"])
            found = _remote_context(value)
            if found is not None:
                return found
    elif isinstance(node, list):
        for item in node:
            found = _remote_context(item)
            if found is not None:
                return found
    return None


def _line_of(raw: bytes, needle: str) -> int | None:
    index = raw.find(needle.encode("utf-8"))
    return None if index < 0 else raw.count(b"\n", 0, index) + 1
