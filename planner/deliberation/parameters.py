"""Recipe parameters as people write them: ``PROPERTY=IRI`` (``knowrob:objectActedOn=world:coke1``).

The one parser for the command line (``--param``), the ``plan`` management command and the site's plan
form, so all three accept and refuse the same text.
"""

from __future__ import annotations

from collections.abc import Iterable

from .errors import DeliberationError


class ParameterSyntaxError(DeliberationError):
    """A parameter assignment that is not ``PROPERTY=IRI``; ``position`` is its 1-based place."""

    def __init__(self, text: str, position: int) -> None:
        self.text = text
        self.position = position
        super().__init__(f"parameter {position} {text!r}: expected PROPERTY=IRI, e.g. objectActedOn=world:coke1")


def parse_assignments(items: Iterable[str]) -> dict[str, str]:
    """``["p=v", ...]`` -> ``{"p": "v"}``; blank items are skipped, a later value for a property wins."""
    out: dict[str, str] = {}
    for position, item in enumerate(items, start=1):
        if not item.strip():
            continue
        prop, sep, value = item.partition("=")
        if not sep or not prop.strip() or not value.strip():
            raise ParameterSyntaxError(item.strip(), position)
        out[prop.strip()] = value.strip()
    return out
