"""Plan runs: resolve the knowledge a request names, run the deliberation pipeline, store the answer."""

from __future__ import annotations

from collections.abc import Callable

from django.core.exceptions import PermissionDenied

from planner.deliberation.errors import DeliberationError
from planner.deliberation.pipeline import DEFAULT as DELIBERATION
from roboearth_web.knowledge.permissions import can_view

from . import selectors
from .models import PlanRun

Progress = Callable[[str, dict], None]


class PlanRequestError(ValueError):
    """A plan request a person must fix (unknown identifier, unreadable knowledge, bad parameter)."""


def private_documents(user, documents) -> list[str]:
    """Slugs of the documents among ``documents`` that ``user`` may not read."""
    return sorted({d.slug for d in documents if not can_view(user, d)})


def check_can_plan(user, revisions) -> None:
    """A plan request may read only documents the user may read (named, imported or annotations)."""
    private = private_documents(user, [r.document for r in revisions])
    if private:
        raise PlanRequestError(
            f"the planner would read {len(private)} private document(s) you may not read "
            f"({', '.join(private)}); ask their owners for a viewer role"
        )


def check_can_view_run(user, run: PlanRun) -> None:
    """A plan run shows (and its downloads contain) the knowledge of every document it read."""
    private = private_documents(user, selectors.plan_run_documents(run=run))
    if private:
        raise PermissionDenied(
            f"this shows the private document(s) {', '.join(private)}, which you may not "
            "read; ask their owners for a viewer role"
        )


def plan_request_check(*, user, task_iri: str, robot_iri: str, environment_iri: str) -> None:
    """Refuse, before anything is queued, a request the user may not make or that names unknown
    knowledge (``PlanRequestError``)."""
    try:
        revisions = selectors.planning_revisions(
            task_iri=task_iri, robot_iri=robot_iri, environment_iri=environment_iri, user=user
        )
    except selectors.UnknownKnowledgeError as exc:
        raise PlanRequestError(str(exc)) from exc
    check_can_plan(user, revisions)


def plan_run_create(
    *,
    task_iri: str,
    robot_iri: str,
    environment_iri: str,
    params: dict[str, str] | None = None,
    user=None,
    progress: Progress | None = None,
    time_limit: float | None = 60.0,
) -> PlanRun:
    """Plan ``task`` for ``robot`` in ``environment`` on the knowledge base's current revisions and
    store the run. "The robot cannot" and "no plan" are stored results; input errors raise
    ``PlanRequestError`` and store nothing. With ``user`` (the site, jobs), only knowledge the user may
    read is used: private HTN annotations of others are left out, and a request that names (or imports)
    a document the user may not read is refused. Without it (the ``plan`` command, run by an
    operator) everything is read."""
    params = dict(params or {})
    try:
        revisions = selectors.planning_revisions(
            task_iri=task_iri, robot_iri=robot_iri, environment_iri=environment_iri, user=user
        )
        if user is not None:
            check_can_plan(user, revisions)
        result = DELIBERATION.instantiate(
            task_iri,
            robot_iri,
            environment_iri,
            selectors.revision_sources(revisions),
            params=params,
            progress=progress,
            time_limit=time_limit,
        )
    except selectors.UnknownKnowledgeError as exc:
        raise PlanRequestError(str(exc)) from exc
    except DeliberationError as exc:
        raise PlanRequestError(str(exc)) from exc
    data = result.to_dict()
    return PlanRun.objects.create(
        task_iri=result.task,
        robot_iri=result.robot,
        environment_iri=result.environment,
        params=params,
        revisions=[{"slug": r.document.slug, "number": r.number, "sha256": r.sha256} for r in revisions],
        executable=result.executable,
        missing=list(result.report.missing),
        result=data | {"tree": result.tree},
        domain_text=result.domain_text,
        problem_text=result.problem_text,
        cpl=result.cpl,
        created_by=user if getattr(user, "pk", None) else None,
    )
