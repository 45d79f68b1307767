"""Finding the document an ``owl:imports`` means.

Real KnowRob and RoboEarth files import by whatever worked on their author's machine:
``package://ias_knowledge_base/owl/knowrob.owl`` (a ROS package path),
``file:///home/flavio/.../roboearth.owl``, or an ontology IRI that is not quite the one the
imported file declares (``http://ias.cs.tum.edu/kb/roboearth.owl`` for
``http://www.roboearth.org/kb/roboearth.owl``). Inside the knowledge base an import resolves by
ontology IRI first (ignoring a trailing '#' or '/'), then by file name: the last path segment of
the import against the last path segment of each document's ontology IRI.
"""

from __future__ import annotations

from dataclasses import dataclass
from urllib.parse import unquote, urlsplit

BY_IRI = "iri"
BY_FILE_NAME = "file name"


def normalize_iri(iri: str) -> str:
    """The form ontology IRIs are compared in: no fragment marker or trailing slash."""
    return iri.strip().rstrip("#/")


def file_name(iri: str) -> str:
    """The file an IRI names, lower-cased: ``package://ias_knowledge_base/owl/knowrob.owl`` ->
    ``knowrob.owl``; empty when the IRI's path has no last segment."""
    path = unquote(urlsplit(iri.strip()).path or "")
    if not path and "://" in iri:  # e.g. package://knowrob.owl, whose "host" is the file
        path = iri.split("://", 1)[1]
    name = path.rstrip("/").rsplit("/", 1)[-1]
    name = name.split("#", 1)[0]
    return name.lower()


def is_local_path(iri: str) -> bool:
    """True for the machine-specific forms (``package://``, ``file://``) that only name a file."""
    return iri.strip().lower().startswith(("package://", "file:"))


@dataclass(frozen=True)
class ImportTarget:
    """An ontology that an import could resolve to (a document's id and ontology IRI)."""

    key: object
    ontology_iri: str


def resolve_import(iri: str, targets: list[ImportTarget]) -> tuple[ImportTarget | None, str]:
    """The target ``iri`` means and how it was found (BY_IRI or BY_FILE_NAME); (None, "") if none.

    ``targets`` is in order of preference; the first match wins, so ties are deterministic.
    """
    wanted = normalize_iri(iri)
    for target in targets:
        if normalize_iri(target.ontology_iri) == wanted:
            return target, BY_IRI
    name = file_name(iri)
    if name:
        for target in targets:
            if target.ontology_iri and file_name(target.ontology_iri) == name:
                return target, BY_FILE_NAME
    return None, ""
