"""Learned facts back into the map: what a simulation or a robot measured, saved to the map's overlay.

``simulation_facts_save`` (the simulation page's "save measured facts to the map's overlay") and
``execution_report_facts_save`` (a robot's execution report, opt-in) turn a run into facts with
``simulator.learned_facts`` and save them with ``knowledge.overlays.map_overlay_save``, the one home of
overlay documents: a new revision of the map's overlay, with the run's provenance. The next plan request
for the map reads the overlay (``services.plan_request_resolve``), and its simulation builds the world
from the map and that overlay revision (``plan_run_environment_graph``)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import rdflib
from django.conf import settings
from django.core.exceptions import PermissionDenied
from django.db import transaction

from planner.owl.names import local_name
from roboearth_web.knowledge.exceptions import InvalidInputError
from roboearth_web.knowledge.models import Document, Revision
from roboearth_web.knowledge.overlays import map_overlay_for, map_overlay_namespace, map_overlay_save
from roboearth_web.knowledge.permissions import can_edit, can_view
from roboearth_web.knowledge.services import revision_graph

from .models import ExecutionReport, PlanRun, SimulationRun

RUN_BASE_IRI = "http://roboearth-deliberation.org/kb/runs/"


def run_iri(kind: str, pk: int) -> str:
    """The IRI provenance names a run by: ``.../kb/runs/simulation/7`` (``KB_RUN_BASE_IRI`` overrides the base)."""
    return f"{getattr(settings, 'KB_RUN_BASE_IRI', RUN_BASE_IRI)}{kind}/{pk}"


def plan_run_overlay_revision(plan_run: PlanRun) -> Revision | None:
    """The overlay revision a plan run read (role ``overlay``), if it read one and it still exists."""
    for entry in plan_run.revisions or ():
        if isinstance(entry, dict) and entry.get("role") == "overlay" and entry.get("slug"):
            return (
                Revision.objects.select_related("document")
                .filter(document__slug=entry["slug"], number=entry["number"])
                .first()
            )
    return None


def plan_run_environment_graph(plan_run: PlanRun, environment: Revision) -> rdflib.Graph:
    """The world a plan run was planned in: its map revision, with the overlay revision it read merged
    in (a new graph; without an overlay the map's shared cached graph, which callers must not modify)."""
    graph = revision_graph(environment, slug=environment.document.slug)
    overlay = plan_run_overlay_revision(plan_run)
    if overlay is None:
        return graph
    merged = rdflib.Graph()
    for triple in graph:
        merged.add(triple)
    for triple in revision_graph(overlay, slug=overlay.document.slug):
        merged.add(triple)
    return merged


def plan_run_semantic_map(plan_run: PlanRun, environment: Revision):
    """The simulator's semantic map of :func:`plan_run_environment_graph`. How sizes are read (KnowRob's
    depth along x, or the project's ``core:`` contract) is decided by the map's own document, not by the
    overlay's derived ``core:`` facts merged into it."""
    from simulator.semantic_map import semantic_map_from_graph, uses_knowrob_axes

    own = revision_graph(environment, slug=environment.document.slug)
    return semantic_map_from_graph(
        plan_run_environment_graph(plan_run, environment),
        f"{environment.document.slug}@{environment.number}",
        knowrob_axes=uses_knowrob_axes(own),
    )


def _map_of(plan_run: PlanRun) -> tuple[Revision, Document]:
    from .services import PlanRequestError, _environment_revision

    try:
        revision = _environment_revision(plan_run)
    except PlanRequestError as exc:
        raise InvalidInputError(str(exc), field="plan_run") from None
    document = Document.objects.select_related("current_revision", "owner").get(pk=revision.document_id)
    return revision, document


def _learn(
    plan_run: PlanRun,
    plan_index: int,
    data: Any,
    *,
    observed_at: float,
    map_document: Document,
    revision: Revision,
    include: Iterable[str] | None = None,
):
    from simulator.errors import SimulatorError
    from simulator.learned_facts import learned_facts, map_symbols

    graph = plan_run_environment_graph(plan_run, revision)
    try:
        facts = learned_facts(
            data,
            map_symbols(graph),
            # the executed steps name regions as planned (a real robot's renamed parts are arms, and a
            # monitored run's replans make step k of the run another plan's step): no plan_steps here
            robot_iri=plan_run.robot_iri,
            semantic_map=plan_run_semantic_map(plan_run, revision),
        )
        if include is not None:
            include = list(include)
            if not include:
                raise InvalidInputError(
                    "choose what to save: drive times, doors' open times, object poses", field="include"
                )
            facts = facts.only(include)
    except SimulatorError as exc:  # LearnedFactsError, or a map the simulator cannot read
        raise InvalidInputError(str(exc), field="report") from None
    if facts.empty:
        why = "; ".join(facts.notes) or "no drive, door window or moved object"
        raise InvalidInputError(f"the run measured nothing to save ({why})", field="report")
    return facts, facts.turtle(map_overlay_namespace(map_document), observed_at=observed_at)


def _facts_save(
    *,
    user,
    plan_run: PlanRun,
    plan_index: int,
    data: Any,
    run: tuple[str, int, Any],
    label: str,
    message: str,
    default_message: str,
    include: Iterable[str] | None = None,
) -> Revision:
    """What a run measured (``data``: a simulator report's shape), as a new revision of its map's
    overlay with the run's provenance (``run``: kind, pk, when). The one home of both saves below."""
    if user is None or not user.is_authenticated:
        raise PermissionDenied("log in to save measured facts")
    revision, map_document = _map_of(plan_run)
    if not can_view(user, map_document):
        raise PermissionDenied(f"document {map_document.slug!r} is private; ask its owner for a viewer role")
    kind, pk, when = run
    facts, turtle = _learn(
        plan_run,
        plan_index,
        data,
        observed_at=when.timestamp(),
        map_document=map_document,
        revision=revision,
        include=include,
    )
    return map_overlay_save(
        user=user,
        map_document=map_document,
        turtle=turtle,
        provenance={"run": run_iri(kind, pk), "label": label, "time": when},
        message=(message or "").strip() or f"{default_message}: {facts.summary()}",
    )


def simulation_facts_save(
    *, user, simulation_run: SimulationRun, message: str = "", include: Iterable[str] | None = None
) -> Revision:
    """Save what ``simulation_run`` measured (drive times, the door's open time, objects seen at rest
    somewhere new; ``include``: some of ``"durations"``, ``"doors"``, ``"poses"``, default all) as a
    new revision of its map's overlay; returns it. PermissionDenied for who may
    not read the run or may not change the map / its overlay; InvalidInputError when there is nothing
    to save or the facts do not fit the map (nothing stored)."""
    plan_run = simulation_run.plan_run
    robot = local_name(plan_run.robot_iri)
    return _facts_save(
        user=user,
        plan_run=plan_run,
        plan_index=simulation_run.plan_index,
        data=simulation_run.report,
        run=("simulation", simulation_run.pk, simulation_run.created_at),
        label=f"simulation run {simulation_run.pk} of plan run {plan_run.pk} ({robot})",
        message=message,
        default_message=f"Measured in simulation run {simulation_run.pk}",
        include=include,
    )


def execution_report_facts_save(*, user, report: ExecutionReport, message: str = "") -> Revision:
    """Save what a robot's execution report measured (its drives' durations; observed facts
    ``["object-pose", OBJECT, x, y, z, qx, qy, qz, qw]`` and ``["door-open-for", DOOR, seconds]``) as a
    new revision of the map's overlay. Errors as for ``simulation_facts_save``."""
    from simulator.learned_facts import LearnedFactsError, robot_report_data

    plan_run = report.plan_run
    if user is None or not user.is_authenticated:
        raise PermissionDenied("log in to save measured facts")
    try:
        data = robot_report_data(report.steps, report.observed_facts)
    except LearnedFactsError as exc:
        raise InvalidInputError(str(exc), field="observed_facts") from None
    robot = local_name(plan_run.robot_iri)
    return _facts_save(
        user=user,
        plan_run=plan_run,
        plan_index=report.plan_index,
        data=data,
        run=("execution-report", report.pk, report.created_at),
        label=f"execution report {report.pk} of plan run {plan_run.pk} ({robot})",
        message=message,
        default_message=f"Measured by {robot} (execution report {report.pk})",
    )


def execution_report_create_saving_facts(*, save_facts: bool = False, **report: Any):
    """``services.execution_report_create(**report)`` and, when ``save_facts``, the report's measured
    facts saved to the map's overlay in the same transaction: facts that cannot be saved store no
    report either (``ReportError`` naming ``save_facts``; PermissionDenied for who may not change the
    map). Returns ``(report, overlay revision or None)``."""
    from .services import ReportError, execution_report_create

    with transaction.atomic():
        stored = execution_report_create(**report)
        if not save_facts:
            return stored, None
        try:
            revision = execution_report_facts_save(user=report.get("user"), report=stored)
        except InvalidInputError as exc:
            raise ReportError(
                f"the report's facts cannot be saved to the map's overlay: {exc}", field="save_facts"
            ) from None
    return stored, revision


def simulation_facts_offer(*, user, simulation_run: SimulationRun) -> dict[str, Any]:
    """What the simulation page shows about saving its measured facts: whether ``user`` may (signed in,
    may change the map's overlay, or the map when there is none yet), the overlay (if any) and a summary
    of what would be saved (or why nothing would)."""
    from simulator.errors import SimulatorError
    from simulator.learned_facts import learned_facts, map_symbols

    offer: dict[str, Any] = {"can_save": False, "overlay": None, "summary": "", "notes": []}
    try:
        revision, map_document = _map_of(simulation_run.plan_run)
    except InvalidInputError as exc:
        offer["notes"] = [str(exc)]
        return offer
    overlay = map_overlay_for(map_document)
    offer["overlay"] = overlay if overlay is not None and can_view(user, overlay) else None
    offer["map"] = map_document
    offer["can_save"] = bool(
        user is not None
        and user.is_authenticated
        and map_document.kind == "environment"
        and can_edit(user, overlay if overlay is not None else map_document)
    )
    try:
        graph = plan_run_environment_graph(simulation_run.plan_run, revision)
        facts = learned_facts(simulation_run.report, map_symbols(graph), robot_iri=simulation_run.plan_run.robot_iri)
    except SimulatorError as exc:
        offer["notes"] = [str(exc)]
        offer["can_save"] = False
        return offer
    offer["summary"] = facts.summary()
    offer["notes"] = list(facts.notes)
    offer["can_save"] = offer["can_save"] and not facts.empty
    return offer
