"""Entity tags of documents: a read carries its revision's tag, a write names the revision it is based
on with ``If-Match`` (412 when that is no longer the current one, 428 when a write names no base).

The tag is the revision's number and SHA-256, ``"3-<sha256>"``; a source in another format than the
uploaded one adds it, ``"3-<sha256>.turtle"`` (a different representation, so a different strong tag).
Any of them names revision 3 in ``If-Match``."""

from __future__ import annotations

import re

from django.utils.http import parse_etags

_TAG = re.compile(r'^(?:W/)?"(\d{1,10})-([0-9a-f]{64})(?:\.[a-z0-9-]{1,32})?"$')


class PreconditionFailed(Exception):
    """``If-Match`` names no current revision of the document (someone saved since): 412."""

    def __init__(self, document, current) -> None:
        self.current_number = getattr(current, "number", None)
        self.etag = revision_etag(current) if current is not None else None
        super().__init__(
            f"If-Match does not name the current revision of {document.slug!r} (revision {self.current_number}); "
            "fetch it again (its ETag), merge your change and send it with that ETag"
        )


class PreconditionRequired(Exception):
    """A write that names no base revision: 428."""

    def __init__(self, document) -> None:
        super().__init__(
            f"say which revision of {document.slug!r} your edit is based on: send If-Match with the ETag of "
            f"GET /api/documents/{document.slug}/ (or base_revision in the body; null replaces whatever is current)"
        )


def revision_etag(revision, format_name: str | None = None) -> str:
    suffix = f".{format_name}" if format_name and format_name != revision.format else ""
    return f'"{revision.number}-{revision.sha256}{suffix}"'


def if_match_base(document, header: str) -> int | None:
    """The revision number an ``If-Match`` header names, when it is the document's current revision
    (``*``: whatever is current); else ``PreconditionFailed``."""
    current = document.current_revision
    tags = parse_etags(header)
    if current is not None:
        if "*" in tags:
            return current.number
        for tag in tags:
            match = _TAG.match(tag.strip())
            if match and int(match.group(1)) == current.number and match.group(2) == current.sha256:
                return current.number
    raise PreconditionFailed(document, current)
