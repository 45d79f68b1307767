"""Errors a user of the knowledge base can cause, each with a message they can act on.

Views and API views catch these by type: DocumentParseError -> 400 with line and column,
StaleRevisionError -> 409 / conflict page, Django's PermissionDenied -> 403.
"""

from __future__ import annotations

from django.core.exceptions import PermissionDenied  # noqa: F401  (re-exported: the services raise it)

from planner.owl.parsing import OwlParseError


class KnowledgeBaseError(Exception):
    """Base of the knowledge base's user-facing errors; ``str()`` is the message to show."""


class InvalidInputError(KnowledgeBaseError, ValueError):
    """A value that is not acceptable (unknown kind, role, status, format, slug taken...)."""

    def __init__(self, message: str, *, field: str = "") -> None:
        self.field = field
        super().__init__(message)


class SlugTakenError(InvalidInputError):
    def __init__(self, slug: str) -> None:
        self.slug = slug
        super().__init__(
            f"a document with the identifier {slug!r} already exists; choose another slug "
            "or upload a new revision of that document",
            field="slug",
        )


class UnchangedSourceError(InvalidInputError):
    """A new revision would be identical to the current one (same bytes, same format): nothing stored."""

    def __init__(self, document, current) -> None:
        self.document = document
        self.current = current
        super().__init__(
            f"the source is identical to revision {current.number} of {document.slug!r}, the current one; "
            "there is nothing to save",
            field="source",
        )


class DocumentParseError(KnowledgeBaseError):
    """The source did not parse; nothing was stored. Wraps the OwlParseError with line/column."""

    def __init__(self, parse_error: OwlParseError) -> None:
        self.parse_error = parse_error
        self.line = parse_error.line
        self.column = parse_error.column
        self.message = parse_error.message
        super().__init__(str(parse_error))


class StaleRevisionError(KnowledgeBaseError):
    """An edit was based on a revision that is no longer the current one: it would overwrite."""

    def __init__(self, document, base_number: int | None, current) -> None:
        self.document = document
        self.base_number = base_number
        self.current = current  # the current Revision (or None)
        self.current_number = getattr(current, "number", None)
        super().__init__(
            f"document {document.slug!r} is at revision {self.current_number}, but the edit was based on "
            f"revision {base_number}; merge your change into revision {self.current_number} and save again"
        )


class RevisionNotFoundError(KnowledgeBaseError, LookupError):
    def __init__(self, document, number: int) -> None:
        self.document = document
        self.number = number
        super().__init__(f"document {document.slug!r} has no revision {number}")
