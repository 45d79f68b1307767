"""What each kind of job does. A handler takes the job's params, a progress reporter and the user who
asked for the job (None when nobody did), and returns a JSON-able result; it raises ``JobError`` for
failures a user caused (the message is shown as is).

Handlers call library code (``planner``, ``simulator``) or knowledge-base services; they know nothing
about Celery, so the same handler runs in a worker or in-process."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, Protocol


class JobError(Exception):
    """A failure the user can act on (bad input, no plan); stored as the job's error."""


class JobCancelled(Exception):
    """Raised by the progress reporter when the user asked to cancel the job."""


class Progress(Protocol):
    def __call__(self, fraction: float, message: str = "") -> None: ...


Handler = Callable[[dict[str, Any], Progress, Any], Any]
_HANDLERS: dict[str, Handler] = {}


def register(kind: str) -> Callable[[Handler], Handler]:
    def decorate(func: Handler) -> Handler:
        _HANDLERS[kind] = func
        return func

    return decorate


def handler_for(kind: str) -> Handler:
    try:
        return _HANDLERS[kind]
    except KeyError:
        raise JobError(f"unknown job kind {kind!r}; known kinds: {', '.join(sorted(_HANDLERS))}") from None


def known_kinds() -> list[str]:
    return sorted(_HANDLERS)


@register("owl.validate")
def validate_owl(params: dict[str, Any], progress: Progress, user=None) -> dict[str, Any]:
    """Parse an OWL source safely and summarise it: the smallest real job, used to check that the job
    machinery (queue, worker, progress, result) works end to end."""
    from planner.owl.parsing import OwlParseError, parse_rdf

    source = params.get("source")
    if not isinstance(source, str) or not source.strip():
        raise JobError("owl.validate needs a non-empty 'source' (the OWL text)")
    progress(0.1, "parsing")
    try:
        graph = parse_rdf(source, format=params.get("format"), source=params.get("name", "<job>"))
    except OwlParseError as exc:
        raise JobError(str(exc)) from exc
    progress(0.9, "summarising")
    return {"triples": len(graph), "subjects": len(set(graph.subjects()))}
