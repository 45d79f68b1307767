"""Which RDF serialisation a download asks for: ``?format=`` first, then the ``Accept`` header.

The names are the ones the knowledge base stores in ``Revision.format`` (rdflib's plugin names).
``None`` means "the source exactly as it was uploaded", which is what a plain link or a browser's
``Accept: text/html, */*`` gets.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RdfFormat:
    name: str  # rdflib's plugin name, as stored in Revision.format
    label: str
    media_type: str
    extension: str


RDF_FORMATS: tuple[RdfFormat, ...] = (
    RdfFormat("xml", "RDF/XML", "application/rdf+xml", "owl"),
    RdfFormat("turtle", "Turtle", "text/turtle", "ttl"),
    RdfFormat("nt", "N-Triples", "application/n-triples", "nt"),
    RdfFormat("json-ld", "JSON-LD", "application/ld+json", "jsonld"),
)
_BY_NAME = {f.name: f for f in RDF_FORMATS}

# What people type in ?format=, mapped to the stored names.
_ALIASES = {
    "xml": "xml", "rdf": "xml", "rdfxml": "xml", "rdf-xml": "xml", "rdf/xml": "xml", "owl": "xml",
    "turtle": "turtle", "ttl": "turtle",
    "nt": "nt", "ntriples": "nt", "n-triples": "nt", "nt11": "nt",
    "json-ld": "json-ld", "jsonld": "json-ld", "json": "json-ld",
}
_MEDIA_TYPES = {
    "application/rdf+xml": "xml", "application/owl+xml": "xml", "application/xml": "xml", "text/xml": "xml",
    "text/turtle": "turtle", "application/x-turtle": "turtle",
    "application/n-triples": "nt",
    "application/ld+json": "json-ld", "application/json": "json-ld",
}


class UnknownFormatError(ValueError):
    """A ``?format=`` value or an ``Accept`` header that names no serialisation the site offers."""

    def __init__(self, requested: str):
        offered = ", ".join(f"{f.name} ({f.label})" for f in RDF_FORMATS)
        super().__init__(f"Cannot serve the format {requested!r}; ask for one of: {offered}.")
        self.requested = requested


def rdf_format(name: str) -> RdfFormat:
    return _BY_NAME[name]


def format_from_query(value: str) -> str:
    """Map a ``?format=`` value to a stored format name, or raise :class:`UnknownFormatError`."""
    name = _ALIASES.get(value.strip().lower())
    if name is None:
        raise UnknownFormatError(value)
    return name


def format_from_accept(header: str) -> str | None:
    """The best RDF format an ``Accept`` header asks for, or None when it accepts anything/HTML.

    Media ranges are ranked by their q value (ties keep header order). A header that lists only
    types this site cannot produce raises :class:`UnknownFormatError` so the view can answer 406.
    """
    ranges: list[tuple[float, int, str]] = []
    for position, part in enumerate(p for p in header.split(",") if p.strip()):
        media, *params = [piece.strip() for piece in part.split(";")]
        quality = 1.0
        for param in params:
            key, _, value = param.partition("=")
            if key.strip() == "q":
                try:
                    quality = float(value)
                except ValueError:
                    quality = 0.0
        if quality > 0:
            ranges.append((-quality, position, media.lower()))
    if not ranges:
        return None
    for _, _, media in sorted(ranges):
        if media in _MEDIA_TYPES:
            return _MEDIA_TYPES[media]
        if media in {"*/*", "text/html", "application/xhtml+xml", "text/plain", "text/*", "application/*"}:
            return None
    raise UnknownFormatError(header)


def requested_format(*, query_value: str | None, accept: str | None) -> str | None:
    """``?format=`` wins over ``Accept``; None means the uploaded source unchanged."""
    if query_value:
        return format_from_query(query_value)
    if accept:
        return format_from_accept(accept)
    return None
