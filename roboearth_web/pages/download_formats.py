"""Which RDF serialisation a download asks for: ``?format=`` first, then the ``Accept`` header.

The formats themselves (names, media types, extensions, aliases) are ``planner.owl.formats``' one
table, shared with uploads and the REST API. ``None`` means "the source exactly as it was
uploaded", which is what a plain link or a browser's ``Accept: text/html, */*`` gets.
"""

from __future__ import annotations

from planner.owl.formats import FORMATS, RdfFormat, UnknownFormatError, format_for_content_type, format_named

RDF_FORMATS: tuple[RdfFormat, ...] = FORMATS

# Media ranges that accept anything: answered with the source as uploaded.
_ANYTHING = {"*/*", "text/*", "application/*", "text/html", "application/xhtml+xml", "text/plain"}

__all__ = ["RDF_FORMATS", "RdfFormat", "UnknownFormatError", "format_from_accept", "requested_format"]


def format_from_accept(header: str) -> str | None:
    """The best RDF format an ``Accept`` header asks for, or None when it accepts anything or HTML.

    Media ranges are ranked by q value (ties keep header order). A header that lists only types
    this site cannot produce raises :class:`UnknownFormatError` so the view can answer 406.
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
    for _, _, media in sorted(ranges):
        if media in _ANYTHING:
            return None
        fmt = format_for_content_type(media)
        if fmt is not None:
            return fmt.name
    if not ranges:
        return None
    raise UnknownFormatError(
        f"cannot serve any of {header!r}; ask for one of: "
        + ", ".join(f"{f.content_type} ({f.label})" for f in RDF_FORMATS)
    )


def requested_format(*, query_value: str | None, accept: str | None) -> str | None:
    """``?format=`` (a name, alias or media type) wins over ``Accept``; None means the uploaded source."""
    if query_value:
        return format_named(query_value).name
    if accept:
        return format_from_accept(accept)
    return None
