"""Which document revisions a plan request reads, and which robots can execute a recipe.

The planner gets exactly the knowledge a request names -- the documents that define the task, the
robot and the environment, every HTN annotation document, and everything those import (resolved
inside the knowledge base) -- always at their current revisions, and the run records which."""
from __future__ import annotations

from dataclasses import dataclass

from django.db.models import F, Q

from planner.deliberation.capabilities import CapabilityReport, match, recipes_in, robots_in
from planner.deliberation.pipeline import DEFAULT as DELIBERATION
from planner.deliberation.sources import Source
from roboearth_web.knowledge.models import DefinedEntity, Document, Revision
from roboearth_web.knowledge.selectors import document_imports


class UnknownKnowledgeError(LookupError):
    """An identifier of a plan request is defined by no document of the knowledge base."""


def document_defining(*, iri: str) -> Document:
    """The document whose current revision defines ``iri`` (as an entity or as its ontology IRI)."""
    entity = (
        DefinedEntity.objects.filter(iri=iri, document__current_revision=F("revision"))
        .select_related("document")
        .order_by("document__kind", "document__slug")
        .first()
    )
    if entity is not None:
        return entity.document
    doc = Document.objects.filter(ontology_iri=iri).order_by("slug").first()
    if doc is None:
        raise UnknownKnowledgeError(
            f"no document in the knowledge base defines {iri}; upload the recipe, robot or map that "
            f"defines it, or check the IRI (search the site for its local name)"
        )
    return doc


def import_closure(documents: list[Document]) -> list[Revision]:
    """Current revisions of ``documents`` and of everything they import, transitively, in a stable
    order (the given documents first, then imports breadth first)."""
    seen: dict[int, Revision] = {}
    queue = [d for d in documents if d.current_revision_id]
    while queue:
        doc = queue.pop(0)
        if doc.pk in seen:
            continue
        revision = doc.current_revision
        seen[doc.pk] = revision
        for _iri, target in document_imports(revision=revision):
            if target is not None and target.pk not in seen and target.current_revision_id:
                queue.append(target)
    return list(seen.values())


def planning_revisions(*, task_iri: str, robot_iri: str, environment_iri: str) -> list[Revision]:
    named = [document_defining(iri=iri) for iri in (task_iri, robot_iri, environment_iri)]
    annotations = list(Document.objects.filter(kind="annotation", current_revision__isnull=False).order_by("slug"))
    ordered = list(dict.fromkeys(named + annotations))
    return import_closure(ordered)


def revision_sources(revisions: list[Revision]) -> tuple[Source, ...]:
    return tuple(Source(f"{r.document.slug}@{r.number}", r.source_bytes, r.format) for r in revisions)


@dataclass(frozen=True)
class RobotFeasibility:
    robot_iri: str
    robot_document: Document | None
    report: CapabilityReport


def recipe_feasibility(*, document: Document) -> dict[str, list[RobotFeasibility]]:
    """For each recipe class the document defines: every robot in the knowledge base, whether it can
    execute the recipe, and what it misses (capabilities and components, like KnowRob's
    ``action_feasible_on_robot``)."""
    robots = list(Document.objects.filter(kind="robot", current_revision__isnull=False).order_by("slug"))
    revisions = import_closure([document, *robots])
    kb = DELIBERATION.knowledge(revision_sources(revisions))
    defined = set(
        DefinedEntity.objects.filter(revision=document.current_revision, entity_kind="class").values_list("iri", flat=True)
    )
    robot_docs = {
        e.iri: e.document
        for e in DefinedEntity.objects.filter(
            Q(document__kind="robot"), document__current_revision=F("revision")
        ).select_related("document")
    }
    out: dict[str, list[RobotFeasibility]] = {}
    for recipe in recipes_in(kb):
        if str(recipe) not in defined:
            continue
        out[str(recipe)] = [
            RobotFeasibility(str(robot), robot_docs.get(str(robot)), match(kb, recipe, robot)) for robot in robots_in(kb)
        ]
    return out
