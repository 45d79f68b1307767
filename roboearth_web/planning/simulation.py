"""Simulation runs: execute a stored plan in PyBullet on the exact environment revision it was
planned on, keep the report and the replay."""

from __future__ import annotations

from collections.abc import Callable

from planner.deliberation.namespaces import local_name
from planner.owl.parsing import parse_rdf
from roboearth_web.knowledge.models import Revision
from simulator.errors import SimulatorError
from simulator.execution import run_plan
from simulator.replay import write_replay_html
from simulator.semantic_map import semantic_map_from_graph

from . import selectors
from .models import PlanRun, SimulationRun
from .services import PlanRequestError


def _environment_revision(plan_run: PlanRun) -> Revision:
    document = selectors.document_defining(iri=plan_run.environment_iri)
    for used in plan_run.revisions:
        if used["slug"] == document.slug:
            return Revision.objects.select_related("document").get(document=document, number=used["number"])
    raise PlanRequestError(f"plan run {plan_run.pk} did not read the environment document {document.slug}")


def simulation_run_create(
    *,
    plan_run: PlanRun,
    plan_index: int | None = None,
    user=None,
    progress: Callable[[int, int, tuple], None] | None = None,
) -> SimulationRun:
    """Execute plan ``plan_index`` (default: the chosen one) of ``plan_run`` and store the outcome. A
    plan that fails in simulation is a stored result; a plan that cannot be simulated at all (no plan,
    a robot without a simulator model) raises ``PlanRequestError``."""
    if not plan_run.plans:
        raise PlanRequestError(f"plan run {plan_run.pk} has no plan to simulate")
    index = plan_run.chosen if plan_index is None else plan_index
    if not 0 <= index < len(plan_run.plans):
        raise PlanRequestError(f"plan run {plan_run.pk} has plans 1..{len(plan_run.plans)}, not {index + 1}")
    revision = _environment_revision(plan_run)
    graph = parse_rdf(
        revision.source_bytes, format=revision.format, source=f"{revision.document.slug}@{revision.number}"
    )
    try:
        report = run_plan(
            semantic_map_from_graph(graph, f"{revision.document.slug}@{revision.number}"),
            local_name(plan_run.robot_iri),
            [tuple(s) for s in plan_run.plans[index]["steps"]],
            progress=progress,
        )
    except SimulatorError as exc:
        raise PlanRequestError(f"cannot simulate plan run {plan_run.pk}: {exc}") from exc
    return SimulationRun.objects.create(
        plan_run=plan_run,
        plan_index=index,
        success=report.success,
        report=report.to_dict(),
        replay_html=write_replay_html(report.recording, title=f"Plan run {plan_run.pk}, plan {index + 1}")
        if report.recording is not None
        else "",
        created_by=user if getattr(user, "pk", None) else None,
    )
