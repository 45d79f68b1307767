"""Planning reads: the documents that define an IRI, import closures, the revisions a plan run read,
which robots can execute a recipe, the plan runs a user may see.

Which documents a plan request reads is decided (and checked) by ``services.plan_request_resolve``."""

from __future__ import annotations

from dataclasses import dataclass

from django.db.models import F, Q

from planner.deliberation.capabilities import CapabilityReport, match, recipes_in, robots_in
from planner.deliberation.namespaces import KNOWROB
from planner.deliberation.pipeline import DEFAULT as DELIBERATION
from planner.deliberation.sources import Source
from roboearth_web.knowledge import derived
from roboearth_web.knowledge import selectors as knowledge_selectors
from roboearth_web.knowledge.models import DefinedEntity, Document, Revision
from roboearth_web.knowledge.permissions import can_view, visible_plan_runs


def documents_defining(*, iri: str) -> list[Document]:
    """Every document whose current revision defines ``iri`` (as a class, individual or property, or as
    its ontology IRI), by slug. More than one is an ambiguity the plan request must settle."""
    defined = set(
        DefinedEntity.objects.filter(iri=iri, document__current_revision=F("revision")).values_list(
            "document_id", flat=True
        )
    )
    return list(
        Document.objects.filter(Q(pk__in=defined) | Q(ontology_iri=iri), current_revision__isnull=False)
        .select_related("current_revision", "owner")
        .order_by("slug")
    )


def documents_by_slug(slugs) -> dict[str, Document]:
    return {
        d.slug: d
        for d in Document.objects.filter(slug__in=list(slugs), current_revision__isnull=False).select_related(
            "current_revision", "owner"
        )
    }


def annotation_documents() -> list[Document]:
    """Every HTN annotation document with a revision, by slug."""
    return list(
        Document.objects.filter(kind="annotation", current_revision__isnull=False)
        .select_related("current_revision", "owner")
        .order_by("slug")
    )


def shared_definitions(documents: list[Document]) -> dict[str, list[str]]:
    """IRIs defined by more than one of ``documents`` (their current revisions), each with the slugs of
    the documents that define it."""
    rows = DefinedEntity.objects.filter(
        revision_id__in=[d.current_revision_id for d in documents if d.current_revision_id]
    ).values_list("iri", "document__slug")
    by_iri: dict[str, set[str]] = {}
    for iri, slug in rows:
        by_iri.setdefault(iri, set()).add(slug)
    return {iri: sorted(slugs) for iri, slugs in sorted(by_iri.items()) if len(slugs) > 1}


def imported_documents(documents: list[Document]) -> set[int]:
    """Ids of the documents ``documents`` import, transitively (not counting themselves)."""
    start = {d.pk for d in documents}
    return {r.document_id for r in import_closure(documents)} - start


# Current revisions of documents and of everything they import, transitively (the knowledge base's
# stored import resolution, one query per level of imports).
import_closure = knowledge_selectors.import_closure


def revisions_by_pk(pks: list[int]) -> list[Revision]:
    """The revisions ``pks``, in that order (missing ones left out)."""
    found = Revision.objects.select_related("document").in_bulk(pks)
    return [found[pk] for pk in pks if pk in found]


def plan_run_revision(*, run, role: str, iri: str) -> Revision | None:
    """The revision a plan run read in ``role`` ("environment", ...). Runs made before roles were
    recorded: the revision among those it read that defines ``iri``."""
    entries = [r for r in run.revisions if isinstance(r, dict) and r.get("slug")]
    for entry in entries:
        if entry.get("role") == role:
            return (
                Revision.objects.select_related("document")
                .filter(document__slug=entry["slug"], number=entry["number"])
                .first()
            )
    numbers = {(e["slug"], e["number"]) for e in entries}
    for entity in DefinedEntity.objects.filter(iri=iri).select_related("revision__document"):
        if (entity.revision.document.slug, entity.revision.number) in numbers:
            return entity.revision
    return None


def revision_sources(revisions: list[Revision]) -> tuple[Source, ...]:
    return tuple(Source(f"{r.document.slug}@{r.number}", r.source_bytes, r.format) for r in revisions)


@dataclass(frozen=True)
class ExecutionCount:
    total: int
    succeeded: int


@dataclass(frozen=True)
class RobotFeasibility:
    robot_iri: str
    robot_document: Document | None
    report: CapabilityReport
    executed: ExecutionCount | None = None  # robots' execution reports, when the caller counted them


def recipe_feasibility(*, document: Document, user=None) -> dict[str, list[RobotFeasibility]]:
    """For each recipe class the document defines: every robot in the knowledge base (that ``user``
    may read), whether it can execute the recipe, and what it misses (capabilities and components,
    like KnowRob's ``action_feasible_on_robot``). Documents the user may not read take no part, so a
    private axiom never decides a verdict someone else sees."""
    robots = [
        d
        for d in Document.objects.filter(
            kind="robot", current_revision__isnull=False, archived_at__isnull=True
        ).order_by("slug")
        if user is None or can_view(user, d)
    ]
    closure = import_closure([document, *robots], with_source=False)  # sources are read only to derive
    revisions = [r for r in closure if user is None or can_view(user, r.document)]
    # the verdicts depend on these revisions alone: derived once per set of revisions (derived.py)
    verdicts = derived.cached(
        "recipe-feasibility",
        f"{document.pk}|{derived.revisions_key(revisions)}",
        lambda: _feasibility_verdicts(document, revisions),
    )
    robot_iris = {robot for reports in verdicts.values() for robot, _ in reports}
    robot_docs = {
        e.iri: e.document
        for e in DefinedEntity.objects.filter(
            Q(document__kind="robot"), iri__in=robot_iris, document__current_revision=F("revision")
        ).select_related("document")
    }
    return {
        recipe: [RobotFeasibility(robot, robot_docs.get(robot), report) for robot, report in reports]
        for recipe, reports in verdicts.items()
    }


def _feasibility_verdicts(
    document: Document, revisions: list[Revision]
) -> dict[str, list[tuple[str, CapabilityReport]]]:
    kb = DELIBERATION.knowledge(revision_sources(revisions))
    defined = set(
        DefinedEntity.objects.filter(revision=document.current_revision, entity_kind="class").values_list(
            "iri", flat=True
        )
    )
    return {
        str(recipe): [(str(robot), match(kb, recipe, robot)) for robot in robots_in(kb)]
        for recipe in recipes_in(kb)
        if str(recipe) in defined
    }


def plan_form_choices(*, user) -> dict[str, list[str]]:
    """Robots and environments the knowledge base describes, from documents ``user`` may read: the
    plan form's suggestions."""
    docs = [
        d
        for d in Document.objects.filter(
            kind__in=("robot", "environment"), current_revision__isnull=False, archived_at__isnull=True
        )
        if can_view(user, d)
    ]
    revisions = [r for r in import_closure(docs, with_source=False) if can_view(user, r.document)]

    def choices() -> dict[str, list[str]]:
        kb = DELIBERATION.knowledge(revision_sources(revisions))
        return {
            "robot_choices": [str(r) for r in robots_in(kb)],
            "environment_choices": [str(e) for e in kb.instances(KNOWROB.SemanticEnvironmentMap)],
        }

    return derived.cached("plan-form-choices", derived.revisions_key(revisions), choices)


def plan_run_list(*, user, limit: int = 200) -> list:
    """Recent plan runs whose documents ``user`` may all read."""
    from .models import PlanRun

    return visible_plan_runs(user, list(PlanRun.objects.select_related("created_by")[:limit]))


def plan_run_get(pk: int):
    """The plan run ``pk`` (``PlanRun.DoesNotExist`` when there is none); visibility is the caller's check."""
    from .models import PlanRun

    return PlanRun.objects.select_related("created_by").get(pk=pk)


def simulation_run_get(pk: int):
    from .models import SimulationRun

    return SimulationRun.objects.select_related("plan_run", "created_by").get(pk=pk)


def execution_report_list(*, run) -> list:
    """The robots' execution reports of plan run ``run``, newest first."""
    return list(run.execution_reports.select_related("created_by"))


def execution_report_counts(*, user, task_iris) -> dict[tuple[str, str], ExecutionCount]:
    """How often each (recipe, robot) was executed by real robots, and how often it succeeded, from the
    reports on plan runs ``user`` may see (a run made from private documents counts for its readers)."""
    from .models import ExecutionReport, PlanRun

    rows = list(
        ExecutionReport.objects.filter(task_iri__in=list(task_iris)).values_list(
            "plan_run_id", "task_iri", "robot_iri", "outcome"
        )
    )
    runs = list(PlanRun.objects.filter(pk__in={row[0] for row in rows}).only("pk", "revisions"))
    visible = {run.pk for run in visible_plan_runs(user, runs)}
    totals: dict[tuple[str, str], list[int]] = {}
    for run_id, task, robot, outcome in rows:
        if run_id in visible:
            count = totals.setdefault((task, robot), [0, 0])
            count[0] += 1
            count[1] += outcome == ExecutionReport.Outcome.SUCCEEDED
    return {key: ExecutionCount(total, ok) for key, (total, ok) in totals.items()}


def execution_report_stamp() -> str:
    """Changes whenever a robot reports an execution (reports are never edited, only added or deleted)."""
    from django.db.models import Count, Max

    from .models import ExecutionReport

    stamp = ExecutionReport.objects.aggregate(last=Max("pk"), count=Count("pk"))
    return f"{stamp['last']}:{stamp['count']}"


def plan_form_options(*, user, task_iri: str) -> dict | None:
    """What the plan form offers for recipe ``task_iri``, from the documents ``user`` may read: the robots
    whose capabilities match the recipe (KnowRob's ``action_feasible_on_robot``), every semantic map, and
    per map the recipe's typed parameters with the map's candidates (``Deliberation.parameters``), each
    with its ``rdfs:label``. None when no readable document defines the recipe."""
    from rdflib import URIRef
    from rdflib.namespace import RDFS

    from planner.deliberation.errors import DeliberationError
    from planner.owl.names import local_name

    recipe_docs = [d for d in documents_defining(iri=task_iri) if can_view(user, d)] if task_iri else []
    if not recipe_docs:
        return None
    docs = [
        d
        for d in Document.objects.filter(
            kind__in=("robot", "environment", "annotation"), current_revision__isnull=False, archived_at__isnull=True
        ).order_by("slug")
        if can_view(user, d)
    ]
    revisions = [r for r in import_closure([*recipe_docs, *docs], with_source=False) if can_view(user, r.document)]

    def options() -> dict:
        sources = revision_sources(revisions)
        kb = DELIBERATION.knowledge(sources)
        task = URIRef(task_iri)

        def label(iri) -> str:
            return str(kb.graph.value(URIRef(str(iri)), RDFS.label) or local_name(str(iri)))

        robots = []
        for robot in robots_in(kb):
            report = match(kb, task, robot)
            robots.append({"iri": str(robot), "label": label(robot), "executable": report.executable})
        environments, parameters = [], {}
        for env in kb.instances(KNOWROB.SemanticEnvironmentMap):
            environments.append({"iri": str(env), "label": label(env)})
            try:
                specs = DELIBERATION.parameters(task_iri, str(env), sources)
            except DeliberationError:
                specs = []
            parameters[str(env)] = [s.to_dict() for s in specs if s.fixed is None and s.types]
        return {"task": task_iri, "robots": robots, "environments": environments, "parameters": parameters}

    return derived.cached("plan-form-options", f"{task_iri}|{derived.revisions_key(revisions)}", options)
