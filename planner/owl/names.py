"""Names of RDF terms as people and SHOP see them: the one home of ``local_name`` and ``symbol``.

Every layer (planner, simulator, pages) uses these, so one IRI never gets two names.
"""

from __future__ import annotations

from rdflib.term import Node


def local_name(iri: str | Node) -> str:
    """The part after the last ``#``, else after the last ``/``, ignoring a trailing ``#`` or ``/``:
    ``.../knowrob.owl#Drink`` -> ``Drink``, ``http://example.org/kb/`` -> ``kb``; the text itself when
    it has no such part (a blank node's id, a plain name)."""
    text = str(iri)
    stripped = text.rstrip("#/")
    for sep in ("#", "/"):
        head, found, tail = stripped.rpartition(sep)
        if found and tail and head:
            return tail
    return stripped or text


def symbol(iri: str | Node) -> str:
    """The SHOP symbol of an individual: its local name, lower-cased (SHOP is case-insensitive)."""
    return local_name(iri).lower()
