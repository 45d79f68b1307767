"""Plan runs: resolve the knowledge a request names, run the deliberation pipeline, store the answer."""
from __future__ import annotations

from typing import Callable

from planner.deliberation.errors import DeliberationError
from planner.deliberation.pipeline import DEFAULT as DELIBERATION

from . import selectors
from .models import PlanRun

Progress = Callable[[str, dict], None]


class PlanRequestError(ValueError):
    """A plan request a person must fix (unknown identifier, unreadable knowledge, bad parameter)."""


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
    ``PlanRequestError`` and store nothing."""
    params = dict(params or {})
    try:
        revisions = selectors.planning_revisions(
            task_iri=task_iri, robot_iri=robot_iri, environment_iri=environment_iri
        )
        result = DELIBERATION.instantiate(
            task_iri, robot_iri, environment_iri, selectors.revision_sources(revisions),
            params=params, progress=progress, time_limit=time_limit,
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
