"""The four RDF serialisations the knowledge base accepts and serves, and how to recognise them.

One table decides names, media types and file extensions, so uploads, downloads and content
negotiation cannot disagree about what "turtle" means.
"""

from __future__ import annotations

import re
from dataclasses import dataclass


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


def guess_format(data: bytes | str, filename: str | None = None) -> str:
    """Name the serialisation of ``data``: "xml", "turtle", "nt" or "json-ld".

    A file name's extension wins (people name their files on purpose), except ``.owl``, which
    says "an ontology" rather than a syntax: ``.owl`` files in the wild are RDF/XML, but also
    Turtle, so for them (and files without a telling extension) the first meaningful characters
    decide. Turtle is the fallback because it is the most permissive text form, so its parser
    gives the most useful error for text that is none of the four.
    """
    if filename and not filename.lower().endswith(_SYNTAX_NEUTRAL_EXTENSIONS):
        fmt = format_for_filename(filename)
        if fmt is not None:
            return fmt.name
    head = data[:4096]
    if isinstance(head, bytes):
        if head.startswith((b"\xff\xfe", b"\xfe\xff")):
            return RDF_XML.name  # UTF-16 with a byte-order mark: only XML declares itself that way here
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


class SerializationError(ValueError):
    """A graph that cannot be written in the requested syntax (e.g. a predicate IRI that has no
    XML QName cannot appear in RDF/XML)."""


def serialize_graph(graph, fmt: RdfFormat) -> bytes:
    """``graph`` in ``fmt``, never losing a triple.

    rdflib's pretty RDF/XML writer nests restrictions readably but silently drops assertions on
    list nodes it writes as ``parseType="Collection"``; when its output re-parses to fewer triples,
    the plain (flat, lossless) RDF/XML writer is used instead.
    """
    import warnings

    import rdflib

    try:
        if fmt.serializer != "pretty-xml":
            return graph.serialize(format=fmt.serializer, encoding="utf-8")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # the lossy-list warning; checked below instead
            pretty = graph.serialize(format="pretty-xml", encoding="utf-8")
        if len(rdflib.Graph().parse(data=pretty, format="xml")) == len(graph):
            return pretty
        return graph.serialize(format="xml", encoding="utf-8")
    except Exception as exc:  # noqa: BLE001 - rdflib's serializers raise assorted types
        raise SerializationError(
            f"the graph cannot be written as {fmt.label}: {exc}; download it as Turtle or N-Triples instead"
        ) from exc
