"""Download-format negotiation for the pages: re-exported from ``planner.owl.formats``, the one home of
the format table and of ``Accept``-header parsing (shared with uploads and the REST API)."""

from __future__ import annotations

from planner.owl.formats import FORMATS, RdfFormat, UnknownFormatError, format_from_accept, requested_format

RDF_FORMATS: tuple[RdfFormat, ...] = FORMATS

__all__ = ["RDF_FORMATS", "RdfFormat", "UnknownFormatError", "format_from_accept", "requested_format"]
