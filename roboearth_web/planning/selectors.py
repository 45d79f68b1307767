"""Which document revisions a plan request reads, and which robots can execute a recipe.

The planner gets exactly the knowledge a request names -- the documents that define the task, the
robot and the environment, every HTN annotation document, and everything those import (resolved
inside the knowledge base) -- always at their current revisions, and the run records which."""

from __future__ import annotations

from dataclasses import dataclass

from django.db.models import F, Q

from planner.deliberation.capabilities import CapabilityReport, match, recipes_in, robots_in
from planner.deliberation.namespaces import KNOWROB
from planner.deliberation.pipeline import DEFAULT as DELIBERATION
from planner.deliberation.sources import Source
from roboearth_web.knowledge.models import DefinedEntity, Document, Revision
from roboearth_web.knowledge.permissions import can_view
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


def planning_revisions(*, task_iri: str, robot_iri: str, environment_iri: str, user=None) -> list[Revision]:
    """What a plan request reads. With ``user``, the HTN annotation documents are those the user may
    read (someone's private annotations never shape another person's plans); the named documents and
    their imports are returned regardless, for ``check_can_plan`` to judge."""
    named = [document_defining(iri=iri) for iri in (task_iri, robot_iri, environment_iri)]
    annotations = [
        d
        for d in Document.objects.filter(kind="annotation", current_revision__isnull=False).order_by("slug")
        if user is None or can_view(user, d)
    ]
    ordered = list(dict.fromkeys(named + annotations))
    return import_closure(ordered)


def plan_run_documents(*, run) -> list[Document]:
    """The documents a plan run read (its downloads are made of their knowledge)."""
    slugs = {r["slug"] for r in run.revisions if isinstance(r, dict) and r.get("slug")}
    return list(Document.objects.filter(slug__in=slugs))


def revision_sources(revisions: list[Revision]) -> tuple[Source, ...]:
    return tuple(Source(f"{r.document.slug}@{r.number}", r.source_bytes, r.format) for r in revisions)


@dataclass(frozen=True)
class RobotFeasibility:
    robot_iri: str
    robot_document: Document | None
    report: CapabilityReport


def recipe_feasibility(*, document: Document, user=None) -> dict[str, list[RobotFeasibility]]:
    """For each recipe class the document defines: every robot in the knowledge base (that ``user``
    may read), whether it can execute the recipe, and what it misses (capabilities and components,
    like KnowRob's ``action_feasible_on_robot``). Documents the user may not read take no part, so a
    private axiom never decides a verdict someone else sees."""
    robots = [
        d
        for d in Document.objects.filter(kind="robot", current_revision__isnull=False).order_by("slug")
        if user is None or can_view(user, d)
    ]
    revisions = [r for r in import_closure([document, *robots]) if user is None or can_view(user, r.document)]
    kb = DELIBERATION.knowledge(revision_sources(revisions))
    defined = set(
        DefinedEntity.objects.filter(revision=document.current_revision, entity_kind="class").values_list(
            "iri", flat=True
        )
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
            RobotFeasibility(str(robot), robot_docs.get(str(robot)), match(kb, recipe, robot))
            for robot in robots_in(kb)
        ]
    return out


def plan_form_choices(*, user) -> dict[str, list[str]]:
    """Robots and environments the knowledge base describes, from documents ``user`` may read: the
    plan form's suggestions."""
    docs = [
        d
        for d in Document.objects.filter(kind__in=("robot", "environment"), current_revision__isnull=False)
        if can_view(user, d)
    ]
    revisions = [r for r in import_closure(docs) if can_view(user, r.document)]
    kb = DELIBERATION.knowledge(revision_sources(revisions))
    return {
        "robot_choices": [str(r) for r in robots_in(kb)],
        "environment_choices": [str(e) for e in kb.instances(KNOWROB.SemanticEnvironmentMap)],
    }


def plan_run_list(*, user, limit: int = 200) -> list:
    """Recent plan runs whose documents ``user`` may all read."""
    from .models import PlanRun

    runs = list(PlanRun.objects.select_related("created_by")[:limit])
    slugs = {r["slug"] for run in runs for r in run.revisions if isinstance(r, dict) and r.get("slug")}
    readable = {d.slug: can_view(user, d) for d in Document.objects.filter(slug__in=slugs)}
    return [
        run
        for run in runs
        if all(readable.get(r["slug"], True) for r in run.revisions if isinstance(r, dict) and r.get("slug"))
    ]
