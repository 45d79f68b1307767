"""The four RDF serialisations the knowledge base accepts and serves, how to recognise them, and
which one an HTTP request asks for.

One table decides names, media types and file extensions, and one ``Accept`` parser
(:func:`parse_accept`) serves pages (:func:`requested_format`) and the API
(:func:`negotiated_format`), so uploads, downloads and content negotiation cannot disagree about
what "turtle" means. Nothing here knows HTTP frameworks: views pass header and query strings.
"""

from __future__ import annotations

import codecs
import re
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import rdflib


@dataclass(frozen=True)
class RdfFormat:
    """One serialisation: its canonical name (an rdflib parser name), how people call it, and how
    it travels over HTTP and on disk."""

    name: str
    label: str
    content_type: str
    extension: str
    serializer: str
    aliases: tuple[str, ...] = ()
    other_content_types: tuple[str, ...] = ()
    other_extensions: tuple[str, ...] = ()


RDF_XML = RdfFormat(
    name="xml",
    label="RDF/XML",
    content_type="application/rdf+xml",
    extension=".owl",
    serializer="pretty-xml",
    aliases=("rdfxml", "rdf/xml", "rdf", "owl", "application/rdf+xml"),
    other_content_types=("application/owl+xml", "text/xml", "application/xml"),
    other_extensions=(".rdf", ".xml"),
)
TURTLE = RdfFormat(
    name="turtle",
    label="Turtle",
    content_type="text/turtle",
    extension=".ttl",
    serializer="turtle",
    aliases=("ttl", "text/turtle"),
    other_content_types=("application/x-turtle",),
    other_extensions=(".turtle",),
)
N_TRIPLES = RdfFormat(
    name="nt",
    label="N-Triples",
    content_type="application/n-triples",
    extension=".nt",
    serializer="nt",
    aliases=("ntriples", "n-triples", "nt11"),
    other_content_types=("text/plain",),
)
JSON_LD = RdfFormat(
    name="json-ld",
    label="JSON-LD",
    content_type="application/ld+json",
    extension=".jsonld",
    serializer="json-ld",
    aliases=("jsonld", "json"),
    other_content_types=("application/json",),
    other_extensions=(".json",),
)

FORMATS: tuple[RdfFormat, ...] = (RDF_XML, TURTLE, N_TRIPLES, JSON_LD)
FORMAT_NAMES: tuple[str, ...] = tuple(f.name for f in FORMATS)


class UnknownFormatError(ValueError):
    """A format name, media type or file name that is none of the four accepted serialisations."""


def format_named(name: str) -> RdfFormat:
    """The format called ``name`` (canonical name, alias or media type; case-insensitive)."""
    key = name.strip().lower()
    for fmt in FORMATS:
        if key == fmt.name or key in fmt.aliases or key == fmt.content_type:
            return fmt
    raise UnknownFormatError(
        f"unknown RDF format {name!r}; use one of: " + ", ".join(f"{f.name} ({f.label})" for f in FORMATS)
    )


def format_for_content_type(content_type: str) -> RdfFormat | None:
    """The format served as ``content_type`` (parameters such as ``; charset=`` ignored), or None."""
    media = content_type.split(";", 1)[0].strip().lower()
    for fmt in FORMATS:
        if media == fmt.content_type:
            return fmt
    for fmt in FORMATS:
        if media in fmt.other_content_types:
            return fmt
    return None


def format_for_filename(filename: str) -> RdfFormat | None:
    """The format a file name's extension announces, or None when the extension says nothing."""
    lower = filename.lower()
    for fmt in FORMATS:
        if lower.endswith((fmt.extension, *fmt.other_extensions)):
            return fmt
    return None


_SYNTAX_NEUTRAL_EXTENSIONS = (".owl",)
_XML_START = re.compile(r"<(\?xml|!DOCTYPE|!--|[A-Za-z_][\w.-]*(:[A-Za-z_][\w.-]*)?[\s>/])")
_NT_LINE = re.compile(r"(<[^>\s]*>|_:\S+)\s+<[^>\s]*>\s+(<[^>\s]*>|_:\S+|\")")
# Byte-order marks and the codec that reads what follows them (UTF-32 first: its LE mark starts like UTF-16's).
_BYTE_ORDER_MARKS = (
    (codecs.BOM_UTF32_LE, "utf-32"),
    (codecs.BOM_UTF32_BE, "utf-32"),
    (codecs.BOM_UTF16_LE, "utf-16"),
    (codecs.BOM_UTF16_BE, "utf-16"),
)


def guess_format(data: bytes | str, filename: str | None = None) -> str:
    """Name the serialisation of ``data``: "xml", "turtle", "nt" or "json-ld".

    A file name's extension wins (people name their files on purpose), except ``.owl``, which
    says "an ontology" rather than a syntax: ``.owl`` files in the wild are RDF/XML, but also
    Turtle, so for them (and files without a telling extension) the first meaningful characters
    decide, read as UTF-16 or UTF-32 when a byte-order mark says so. Turtle is the fallback
    because it is the most permissive text form, so its parser gives the most useful error for
    text that is none of the four.
    """
    if filename and not filename.lower().endswith(_SYNTAX_NEUTRAL_EXTENSIONS):
        fmt = format_for_filename(filename)
        if fmt is not None:
            return fmt.name
    head = data[:4096]
    if isinstance(head, bytes):
        for mark, codec in _BYTE_ORDER_MARKS:
            if head.startswith(mark):
                head = head.decode(codec, errors="ignore")
                break
        else:
            head = head.decode("utf-8", errors="replace")
    text = head.lstrip("\ufeff \t\r\n")
    if text.startswith(("{", "[")):
        return JSON_LD.name
    if _XML_START.match(text):
        return RDF_XML.name
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if line.lower().startswith(("@prefix", "@base", "prefix", "base")):
            return TURTLE.name
        return N_TRIPLES.name if _NT_LINE.match(line) and line.endswith(".") else TURTLE.name
    return TURTLE.name


# --------------------------------------------------------------------------------------------
# content negotiation: the one Accept-header parser, for pages and the API


@dataclass(frozen=True)
class MediaRange:
    """One entry of an ``Accept`` header: a media range (lower-cased) and its q value."""

    media: str
    quality: float
    position: int  # its place in the header: ties in quality keep header order


def parse_accept(header: str) -> list[MediaRange]:
    """The media ranges of an ``Accept`` header, best first (q value, then header order); ranges
    with ``q=0`` ("not acceptable") and empty entries are left out; a malformed q counts as 0."""
    ranges = []
    for position, part in enumerate(p for p in header.split(",") if p.strip()):
        media, *params = [piece.strip() for piece in part.split(";")]
        quality = 1.0
        for param in params:
            key, _, value = param.partition("=")
            if key.strip().lower() == "q":
                try:
                    quality = float(value)
                except ValueError:
                    quality = 0.0
        if quality > 0 and media:
            ranges.append(MediaRange(media.lower(), quality, position))
    ranges.sort(key=lambda r: (-r.quality, r.position))
    return ranges


# Media ranges that accept anything a page offers: answered with the source as uploaded.
_ANYTHING = frozenset({"*/*", "text/*", "application/*", "text/html", "application/xhtml+xml", "text/plain"})


def format_from_accept(header: str) -> str | None:
    """The best RDF format an ``Accept`` header asks a *page* for, or None when it accepts anything
    or HTML (the source as uploaded, what a browser or a plain link gets).

    A header that lists only types this site cannot produce raises :class:`UnknownFormatError`, so
    the view can answer 406.
    """
    ranges = parse_accept(header)
    for entry in ranges:
        if entry.media in _ANYTHING:
            return None
        fmt = format_for_content_type(entry.media)
        if fmt is not None:
            return fmt.name
    if not ranges:
        return None
    offer = ", ".join(f"{f.content_type} ({f.label})" for f in FORMATS)
    raise UnknownFormatError(f"cannot serve any of {header!r}; ask for one of: {offer}")


def requested_format(*, query_value: str | None, accept: str | None) -> str | None:
    """A page's download format: ``?format=`` (a name, alias or media type) wins over ``Accept``;
    None means the uploaded source. Raises :class:`UnknownFormatError` for what cannot be served."""
    if query_value:
        return format_named(query_value).name
    if accept:
        return format_from_accept(accept)
    return None


def negotiated_format(accept: str, requested: str | None, default: str) -> RdfFormat:
    """The *API*'s source format: ``?format=`` wins; otherwise the ``Accept`` header's best listed
    RDF media type (wildcards name none); otherwise ``default`` (the format it was uploaded in).
    Raises :class:`UnknownFormatError` for an unknown ``requested`` or ``default``."""
    if requested:
        return format_named(requested)
    for entry in parse_accept(accept):
        fmt = format_for_content_type(entry.media) if entry.media != "*/*" else None
        if fmt is not None:
            return fmt
    return format_named(default)


class SerializationError(ValueError):
    """A graph that cannot be written in the requested syntax (e.g. a predicate IRI that has no
    XML QName cannot appear in RDF/XML)."""


def serialize_graph(graph: rdflib.Graph, fmt: RdfFormat) -> bytes:
    """``graph`` in ``fmt``, never losing a triple.

    rdflib's pretty RDF/XML writer nests restrictions readably but silently drops assertions on
    list nodes it writes as ``parseType="Collection"``; when its output re-parses to fewer triples,
    the plain (flat, lossless) RDF/XML writer is used instead.
    """
    from .parsing import OwlParseError, parse_rdf  # parsing imports this module

    try:
        if fmt.serializer != "pretty-xml":
            return bytes(graph.serialize(format=fmt.serializer, encoding="utf-8"))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the lossy-list warning; checked below instead
            pretty = bytes(graph.serialize(format="pretty-xml", encoding="utf-8"))
        try:
            if len(parse_rdf(pretty, format="xml", source="<pretty RDF/XML>", max_triples=len(graph))) == len(graph):
                return pretty
        except OwlParseError:
            pass
        return bytes(graph.serialize(format="xml", encoding="utf-8"))
    except Exception as exc:  # noqa: BLE001 - rdflib's serializers raise assorted types
        raise SerializationError(
            f"the graph cannot be written as {fmt.label}: {exc}; download it as Turtle or N-Triples instead"
        ) from exc
