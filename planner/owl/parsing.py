"""Safe parsing of RDF documents that strangers upload.

Why this module exists: rdflib's RDF/XML parser, on its own, is a denial-of-service target. It
expands nested internal entities (a "billion laughs" file hangs it; a 579-byte quadratic-blowup
file costs 13 s of CPU) and it concatenates a literal's character data chunk by chunk, which is
quadratic in the number of chunks. Forbidding every entity (defusedxml's ``forbid_entities``) is
not an answer either: nearly every real KnowRob/RoboEarth file declares harmless shortcuts such as
``<!ENTITY owl "http://www.w3.org/2002/07/owl#">``.

The design, for RDF/XML:

1. A screening pass with expat, before rdflib sees a byte. It refuses an external DTD subset,
   external, unparsed and parameter entities, entity values that contain markup or another entity
   reference (no nesting means each reference expands at most once, to a short text), too many or
   too long entity declarations, and stops as soon as the document's expanded text outgrows a
   budget proportional to its size. Nothing is ever fetched or read from disk: no handler that
   could resolve an external reference is installed. The same pass reports malformed XML with
   its line, column and what was expected.
2. rdflib's own RDF/XML handler then builds the graph, driven by an expat reader that buffers
   character data (so literals arrive in 64 KiB pieces, not per line or per entity) and never
   resolves external entities.

Turtle and N-Triples cannot refer to anything outside themselves. JSON-LD can (a remote
``@context`` or ``@import``), so such documents are refused with a message that says to inline
the context. Every failure is an :class:`OwlParseError` naming source, line and column.
"""

from __future__ import annotations

import io
import json
import re
import xml.sax
from dataclasses import dataclass
from typing import Any
from xml.parsers import expat
from xml.sax.expatreader import ExpatParser
from xml.sax.handler import ErrorHandler, feature_external_ges, feature_external_pes, feature_namespaces

import rdflib
from rdflib.exceptions import ParserError
from rdflib.parser import InputSource, Parser
from rdflib.plugins.parsers.notation3 import BadSyntax
from rdflib.plugins.parsers.rdfxml import RDFXMLHandler

from .formats import FORMAT_NAMES, format_named, guess_format

__all__ = ["OwlParseError", "EntityLimits", "DEFAULT_LIMITS", "parse_rdf", "guess_format"]

_XML_NS = "http://www.w3.org/XML/1998/namespace"
_SAFE_XML_PLUGIN = "planner-safe-rdfxml"


class OwlParseError(ValueError):
    """An RDF document that cannot be accepted: malformed, hostile, or too large.

    ``line`` and ``column`` are 1-based and None when the parser could not tell.
    """

    def __init__(
        self, message: str, *, source: str = "<string>", line: int | None = None, column: int | None = None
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

    def __reduce__(self):  # keep the keyword-only fields when pickled (Celery results, processes)
        return (_rebuild_parse_error, (self.message, self.source, self.line, self.column))


def _rebuild_parse_error(message, source, line, column) -> OwlParseError:
    return OwlParseError(message, source=source, line=line, column=column)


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
    source: str = "<string>",
    base_iri: str | None = None,
    max_bytes: int | None = None,
    limits: EntityLimits = DEFAULT_LIMITS,
) -> rdflib.Graph:
    """Parse ``data`` into a new graph, refusing anything unsafe.

    ``format`` is a name from :data:`planner.owl.formats.FORMATS` (or an alias); when None it is
    guessed from ``source`` (as a file name) and the content. ``base_iri`` resolves relative IRIs
    (``rdf:about=""``). ``max_bytes`` bounds the encoded size. A ``str`` is encoded as UTF-8:
    pass the uploaded bytes when an XML declaration names another encoding.
    """
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    if max_bytes is not None and len(raw) > max_bytes:
        raise OwlParseError(
            f"the document is {len(raw):,} bytes; the upload limit is {max_bytes:,} bytes "
            "(KB_MAX_UPLOAD_BYTES). Split it into several documents linked by owl:imports.",
            source=source,
        )
    if not raw.strip():
        raise OwlParseError("the document is empty; expected RDF/XML, Turtle, N-Triples or JSON-LD", source=source)
    if format is None:
        name = guess_format(raw, source if source != "<string>" else None)
    else:
        try:
            name = format_named(format).name
        except ValueError as exc:
            raise OwlParseError(str(exc), source=source) from None
    graph = rdflib.Graph()
    if name == "xml":
        _screen_xml(raw, source, limits)
        _parse_with(graph, raw, _SAFE_XML_PLUGIN, source, base_iri)
    elif name == "json-ld":
        _screen_json_ld(raw, source)
        _parse_with(graph, raw, "json-ld", source, base_iri)
    elif name in FORMAT_NAMES:
        _parse_with(graph, raw, name, source, base_iri)
    return graph


def _parse_with(graph: rdflib.Graph, raw: bytes, plugin: str, source: str, base_iri: str | None) -> None:
    try:
        if plugin == _SAFE_XML_PLUGIN:
            # a byte stream, so that expat honours the XML declaration's encoding (data= means UTF-8)
            graph.parse(source=io.BytesIO(raw), format=plugin, publicID=base_iri)
        else:
            graph.parse(data=raw, format=plugin, publicID=base_iri)
    except OwlParseError:
        raise
    except BadSyntax as exc:
        raise _from_bad_syntax(exc, raw, source) from None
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
        raise _from_rdflib_parser_error(exc, raw, plugin, source) from None
    except RecursionError:
        # rdflib's Turtle and JSON-LD parsers recurse once per nested [ ], ( ) or object
        raise _too_deep(plugin, source) from None
    except AssertionError as exc:
        # notation3 asserts on some Turtle mistakes, e.g. a string whose closing quote is missing
        raise _from_turtle_assertion(exc, raw, plugin, source) from None
    except (ValueError, TypeError, KeyError, AttributeError, IndexError) as exc:
        # rdflib raises plain exceptions for some structural mistakes (e.g. a bad rdf:parseType).
        raise OwlParseError(f"the {plugin} parser rejected the document: {exc}", source=source) from None


# --------------------------------------------------------------------------------------------
# RDF/XML: screening pass


# References that expand to one character and cannot nest: allowed inside entity values.
_HARMLESS_REFERENCES = re.compile(r"&(?:amp|lt|gt|quot|apos|#[0-9]+|#x[0-9a-fA-F]+);")


class _Refusal(Exception):
    """Raised inside expat callbacks to stop the screening pass with a message."""


def _screen_xml(raw: bytes, source: str, limits: EntityLimits) -> None:
    """One expat pass over the whole document; see the module docstring for what it refuses."""
    parser = expat.ParserCreate()
    parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)
    budget = max(limits.expansion_floor, limits.expansion_factor * len(raw))
    state = {"entities": 0, "chars": 0}
    open_elements: list[tuple[str, int]] = []

    def doctype_start(name, system_id, public_id, has_internal_subset):  # noqa: ARG001
        if system_id or public_id:
            raise _Refusal(
                f"the DOCTYPE refers to an external DTD ({system_id or public_id!s}); external DTDs are "
                "never fetched. Remove the SYSTEM/PUBLIC part and declare the entities inline."
            )

    def entity_decl(name, is_parameter, value, base, system_id, public_id, notation):  # noqa: ARG001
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
        state["entities"] += 1
        if state["entities"] > limits.max_entities:
            raise _Refusal(
                f"more than {limits.max_entities} entity declarations; this looks like an "
                "entity-expansion attack, not an ontology"
            )
        if "&" in _HARMLESS_REFERENCES.sub("", value) or "%" in value or "<" in value:
            raise _Refusal(
                f"entity &{name}; refers to another entity or contains markup; nested entities "
                "are refused because they allow exponential expansion ('billion laughs')"
            )
        if len(value) > limits.max_value_chars:
            raise _Refusal(
                f"entity &{name}; is {len(value):,} characters long (limit "
                f"{limits.max_value_chars}); long entities allow quadratic blowup attacks"
            )

    def unparsed_entity_decl(name, base, system_id, public_id, notation):  # noqa: ARG001
        raise _Refusal(f"unparsed external entity &{name}; ({system_id}) is not allowed")

    def external_ref(context, base, system_id, public_id):  # noqa: ARG001
        raise _Refusal(f"reference to external content ({system_id or public_id}) is not allowed")

    def skipped(name, is_parameter):
        sign = "%" if is_parameter else "&"
        raise _Refusal(f"reference to undeclared entity {sign}{name}; declare it in the DOCTYPE")

    def spend(amount: int) -> None:
        state["chars"] += amount
        if state["chars"] > budget:
            raise _Refusal(
                f"entity references expand the document beyond {budget:,} characters "
                f"({limits.expansion_factor}x its size); refused as an expansion attack"
            )

    def start(name, attrs):
        open_elements.append((name, parser.CurrentLineNumber))
        spend(sum(len(v) for v in attrs.values()))

    def end(name):  # noqa: ARG001
        open_elements.pop()

    parser.StartDoctypeDeclHandler = doctype_start
    parser.EntityDeclHandler = entity_decl
    parser.UnparsedEntityDeclHandler = unparsed_entity_decl
    parser.ExternalEntityRefHandler = external_ref
    parser.SkippedEntityHandler = skipped
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = lambda text: spend(len(text))
    try:
        parser.Parse(raw, True)
    except _Refusal as refusal:
        raise OwlParseError(
            f"unsafe XML refused: {refusal}",
            source=source,
            line=parser.CurrentLineNumber,
            column=parser.CurrentColumnNumber + 1,
        ) from None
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
    lines = raw.split(b"\n")
    if not 1 <= line <= len(lines):
        return ""
    text = lines[line - 1].decode("utf-8", errors="replace").rstrip("\r")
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
        self._parser.buffer_text = True
        self._parser.buffer_size = 1 << 16
        self._parser.SetParamEntityParsing(expat.XML_PARAM_ENTITY_PARSING_NEVER)

    def external_entity_ref(self, context, base, sysid, pubid):  # noqa: ARG002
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
        reader.setContentHandler(handler)
        reader.setErrorHandler(ErrorHandler())
        reader.parse(source)


rdflib.plugin.register(_SAFE_XML_PLUGIN, Parser, __name__, "SafeRdfXmlParser")


# --------------------------------------------------------------------------------------------
# JSON-LD: nothing remote


def _screen_json_ld(raw: bytes, source: str) -> None:
    try:
        document = json.loads(raw.decode("utf-8-sig"))
    except UnicodeDecodeError as exc:
        raise OwlParseError(f"JSON-LD must be UTF-8: {exc}", source=source) from None
    except json.JSONDecodeError as exc:
        raise OwlParseError(f"malformed JSON-LD: {exc.msg}", source=source, line=exc.lineno, column=exc.colno) from None
    except RecursionError:
        raise _too_deep("json-ld", source) from None
    try:
        remote = _remote_context(document)
    except RecursionError:
        raise _too_deep("json-ld", source) from None
    if remote is not None:
        raise OwlParseError(
            f"JSON-LD refers to a remote context ({remote}); remote contexts are never fetched. "
            "Inline the context object in the document.",
            source=source,
            line=_line_of(raw, remote),
        )


def _too_deep(plugin: str, source: str) -> OwlParseError:
    label = {"json-ld": "JSON-LD", "turtle": "Turtle", "nt": "N-Triples"}.get(plugin, "RDF/XML")
    return OwlParseError(
        f"the {label} document nests blank nodes, lists or objects too deeply to be read; "
        "give deeply nested nodes names (IRIs) instead of nesting them",
        source=source,
    )


def _remote_context(node: Any) -> str | None:
    if isinstance(node, dict):
        for key, value in node.items():
            if key == "@context":
                for item in value if isinstance(value, list) else [value]:
                    if isinstance(item, str):
                        return item
                    if isinstance(item, dict) and isinstance(item.get("@import"), str):
                        return item["@import"]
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


# --------------------------------------------------------------------------------------------
# error translation


def _from_bad_syntax(exc: BadSyntax, raw: bytes, source: str) -> OwlParseError:
    """notation3's BadSyntax keeps the text and an index; turn them into line and column."""
    text = getattr(exc, "_str", None)
    index = getattr(exc, "_i", None)
    why = getattr(exc, "_why", str(exc))
    line = column = None
    if isinstance(text, (str, bytes)) and isinstance(index, int):
        if isinstance(text, bytes):
            text = text.decode("utf-8", errors="replace")
        if not 0 <= index <= len(text):  # e.g. "unterminated URI reference": -1, the '>' never came
            index = len(text.rstrip())
        line = text.count("\n", 0, index) + 1
        column = index - (text.rfind("\n", 0, index) + 1) + 1
        near = text[index : index + 40].split("\n", 1)[0].strip()
        if near:
            why = f"{why} (near {near!r})"
    return OwlParseError(f"malformed Turtle: {why}", source=source, line=line, column=column)


_ASSERTED_AT = re.compile(r"^(.*?) at \^ in (.*)\^(.*)$", re.S)


def _from_turtle_assertion(exc: AssertionError, raw: bytes, plugin: str, source: str) -> OwlParseError:
    """notation3's assertions carry text around the error (``... at ^ in BEFORE^AFTER``): find it."""
    message = str(exc) or "the document is not valid"
    if plugin not in ("turtle", "n3"):
        return OwlParseError(f"the {plugin} parser rejected the document: {message}", source=source)
    match = _ASSERTED_AT.match(message)
    if not match:
        return OwlParseError(f"malformed Turtle: {message}", source=source)
    why, before, after = match.groups()
    text = raw.decode("utf-8", errors="replace")
    found = text.find(before + after)
    if why.startswith("Quote expected in string"):
        why = "a string is not closed: expected its closing quote"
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


def _from_rdflib_parser_error(exc: ParserError, raw: bytes, plugin: str, source: str) -> OwlParseError:
    message = str(getattr(exc, "msg", exc))
    if plugin == _SAFE_XML_PLUGIN:
        match = _LOCATED.search(message)
        if match:
            return OwlParseError(
                f"invalid RDF/XML: {match.group(3)}",
                source=source,
                line=int(match.group(1)),
                column=int(match.group(2)) + 1,
            )
        return OwlParseError(f"invalid RDF/XML: {message}", source=source)
    if plugin == "nt":
        return _locate_ntriples_error(raw, message, source)
    return OwlParseError(f"the {plugin} parser rejected the document: {message}", source=source)


def _locate_ntriples_error(raw: bytes, message: str, source: str) -> OwlParseError:
    """rdflib's N-Triples errors carry no line number: find the first line that fails alone."""
    from rdflib.plugins.parsers.ntriples import DummySink, W3CNTriplesParser

    for number, line in enumerate(raw.decode("utf-8", errors="replace").splitlines(), start=1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        try:
            W3CNTriplesParser(DummySink()).parse(io.StringIO(line + "\n"))
        except ParserError as exc:
            detail = str(getattr(exc, "msg", exc))
            return OwlParseError(
                f"malformed N-Triples: {detail}; expected <subject> <predicate> <object> . on one line",
                source=source,
                line=number,
                column=1,
            )
    return OwlParseError(f"malformed N-Triples: {message}", source=source)
