"""The planning API robots use: request a plan (a background job), follow and cancel the job, read the
plan run (plans, tree, revisions, CPL, SHOP2 export), check feasibility, simulate, and report how their
own execution went. One view per operation, each calling one planning service or selector; the read
rules are the pages' (``roboearth_web.knowledge.permissions``): what a caller may not see does not
exist (404, the same body as for an id nobody has)."""

from __future__ import annotations

from django.http import HttpResponse
from django.urls import reverse
from django.utils import timezone
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import OpenApiParameter, OpenApiResponse, extend_schema
from rest_framework import status
from rest_framework.exceptions import NotFound, PermissionDenied
from rest_framework.parsers import JSONParser
from rest_framework.permissions import IsAuthenticated, IsAuthenticatedOrReadOnly
from rest_framework.response import Response
from rest_framework.views import APIView

from roboearth_web.jobs import selectors as job_selectors
from roboearth_web.jobs import services as job_services
from roboearth_web.jobs.models import Job
from roboearth_web.jobs.services import JobServiceUnavailable
from roboearth_web.jobs.views import shown_error
from roboearth_web.knowledge import selectors as knowledge_selectors
from roboearth_web.knowledge.models import Document
from roboearth_web.knowledge.permissions import can_cancel_job, can_view, can_view_job, can_view_plan_run
from roboearth_web.planning import selectors, services
from roboearth_web.planning.learned import execution_report_create_saving_facts
from roboearth_web.planning.models import ExecutionReport, PlanRun, SimulationRun
from roboearth_web.planning.services import PlanRequestError

from .planning_serializers import (
    ExecutionReportInputSerializer,
    ExecutionReportSerializer,
    FeasibilitySerializer,
    JobSerializer,
    PlanRequestInputSerializer,
    PlanRunSerializer,
    SimulationInputSerializer,
    SimulationRunSerializer,
    UnavailableSerializer,
)
from .serializers import DetailSerializer, ThrottledSerializer
from .throttling import WriteThrottle
from .views import _AnyAccept

REPORT_MAX_BYTES = 256 * 1024
RETRY_AFTER = "30"

_FIELD_MESSAGES = {
    "type": "object",
    "description": "validation errors: each field (or non_field_errors) with its messages",
    "additionalProperties": True,
}
_PLANNING_ERROR = {
    "type": "object",
    "required": ["detail"],
    "properties": {"detail": {"type": "string"}, "field": {"type": "string", "nullable": True}},
}
BAD_REQUEST = OpenApiResponse(
    {"anyOf": [_PLANNING_ERROR, _FIELD_MESSAGES]},
    description="the request cannot be planned or stored as given (detail says why; field, which part)",
)
NOT_FOUND = OpenApiResponse(DetailSerializer, description="no such id, or one made from documents you may not read")
UNAUTHENTICATED = OpenApiResponse(DetailSerializer, description="no or an invalid token (send Authorization: Token)")
FORBIDDEN = OpenApiResponse(DetailSerializer, description="you may see it but not do this (what to ask for)")
THROTTLED = OpenApiResponse(ThrottledSerializer, description="too many writes; Retry-After says when to retry")
UNAVAILABLE = OpenApiResponse(UnavailableSerializer, description="the job service is unavailable; retry later")
TOO_LARGE = OpenApiResponse(DetailSerializer, description="the request body is larger than accepted")
LOCATION = [
    OpenApiParameter(
        "Location", OpenApiTypes.URI, OpenApiParameter.HEADER, response=[202], description="the job to follow"
    )
]


def _absolute(request, name: str, *args) -> str:
    return request.build_absolute_uri(reverse(name, args=args))


def _seconds(start, end) -> float | None:
    return round((end - start).total_seconds(), 3) if start and end else None


def job_data(request, job: Job) -> dict:
    """A job as the API shows it: status, progress, timings, and links to what it made."""
    result = job.shown_result
    links = {"self": _absolute(request, "api:job", job.pk), "page": _absolute(request, "jobs:detail", job.pk)}
    if isinstance(result, dict):
        if result.get("plan_run"):
            links["plan"] = _absolute(request, "api:plan-detail", result["plan_run"])
        sim = result.get("simulation_run") or (result.get("verification") or {}).get("simulation_run")
        if sim:
            links["simulation"] = _absolute(request, "api:simulation-detail", sim)
    return {
        "id": job.pk,
        "kind": job.kind,
        "status": job.status,
        "progress": job.progress,
        "progress_message": job.progress_message,
        "error": shown_error(job, request.user),
        "cancel_requested": job.cancel_requested,
        "result": result,
        "created_at": job.created_at,
        "started_at": job.started_at,
        "finished_at": job.finished_at,
        "queued_seconds": _seconds(job.created_at, job.started_at or job.finished_at),
        "run_seconds": _seconds(job.started_at, job.finished_at or (timezone.now() if job.started_at else None)),
        "time_limit": job.time_limit,
        "links": links,
    }


def _count(count) -> dict[str, int]:
    return {"total": count.total if count else 0, "succeeded": count.succeeded if count else 0}


def _accepted(request, job: Job) -> Response:
    data = JobSerializer(job_data(request, job)).data
    return Response(data, status=status.HTTP_202_ACCEPTED, headers={"Location": data["links"]["self"]})


class PlanningApi(APIView):
    """Maps the planning services' typed errors to answers a robot can act on."""

    permission_classes = [IsAuthenticatedOrReadOnly]
    throttle_classes = [WriteThrottle]
    parser_classes = [JSONParser]

    def handle_exception(self, exc):
        if isinstance(exc, JobServiceUnavailable):
            return Response({"detail": str(exc)}, status=503, headers={"Retry-After": RETRY_AFTER})
        if isinstance(exc, PlanRequestError):
            return Response({"detail": str(exc), "field": getattr(exc, "field", None)}, status=400)
        return super().handle_exception(exc)

    def visible_run(self, request, pk: int) -> PlanRun:
        try:
            run = selectors.plan_run_get(pk)
        except PlanRun.DoesNotExist:
            run = None
        if run is None or not can_view_plan_run(request.user, run):
            raise NotFound(f"no plan run {pk} that you may see")
        return run

    def visible_simulation(self, request, pk: int) -> SimulationRun:
        try:
            sim = selectors.simulation_run_get(pk)
        except SimulationRun.DoesNotExist:
            sim = None
        if sim is None or not can_view_plan_run(request.user, sim.plan_run):
            raise NotFound(f"no simulation {pk} that you may see")
        return sim

    def visible_job(self, request, pk: int) -> Job:
        try:
            job = job_selectors.job_get(pk)
        except Job.DoesNotExist:
            job = None
        if job is None or not can_view_job(request.user, job):
            raise NotFound(f"no job {pk} that you may see")
        if not job.is_finished and job_services.jobs_reap():
            job.refresh_from_db()
        return job


class PlanCreateApi(PlanningApi):
    permission_classes = [IsAuthenticated]

    @extend_schema(
        operation_id="plans_create",
        request=PlanRequestInputSerializer,
        parameters=LOCATION,
        responses={
            202: OpenApiResponse(JobSerializer, description="queued; follow the job in Location"),
            400: BAD_REQUEST,
            401: UNAUTHENTICATED,
            429: THROTTLED,
            503: UNAVAILABLE,
        },
    )
    def post(self, request):
        serializer = PlanRequestInputSerializer(data=request.data)
        serializer.is_valid(raise_exception=True)
        data = serializer.validated_data
        job = services.plan_job_create(
            user=request.user,
            task_iri=data["task"],
            robot_iri=data["robot"],
            environment_iri=data["environment"],
            params=data["params"],
            use=dict(data["use"]),
            verify=data["verify"],
        )
        return _accepted(request, job)


class JobDetailApi(PlanningApi):
    @extend_schema(operation_id="jobs_retrieve", responses={200: JobSerializer, 404: NOT_FOUND})
    def get(self, request, pk: int):
        return Response(JobSerializer(job_data(request, self.visible_job(request, pk))).data)


class JobCancelApi(PlanningApi):
    @extend_schema(
        operation_id="jobs_cancel",
        responses={
            200: OpenApiResponse(JobSerializer, description="cancelled, or asked to stop at its next heartbeat"),
            401: UNAUTHENTICATED,
            403: FORBIDDEN,
            404: NOT_FOUND,
            429: THROTTLED,
        },
    )
    def delete(self, request, pk: int):
        job = self.visible_job(request, pk)
        if not can_cancel_job(request.user, job):
            raise PermissionDenied("only who started this job, or staff, may cancel it")
        return Response(JobSerializer(job_data(request, job_services.job_cancel(job=job))).data)


class JobApi(JobDetailApi, JobCancelApi):
    """``/api/jobs/{id}/``: GET is ``JobDetailApi``, DELETE ``JobCancelApi`` (one URL, two operations)."""


def plan_run_data(request, run: PlanRun) -> dict:
    executions = selectors.execution_report_counts(user=request.user, task_iris=[run.task_iri])
    count = executions.get((run.task_iri, run.robot_iri))
    result = run.result or {}
    return {
        "id": run.pk,
        "task": run.task_iri,
        "robot": run.robot_iri,
        "environment": run.environment_iri,
        "params": run.params,
        "executable": run.executable,
        "missing": run.missing,
        "plans": run.plans,
        "chosen": run.chosen,
        "tree": result.get("tree"),
        "explanation": "" if run.plans else str(result.get("explanation_text") or ""),
        "revisions": [r for r in run.revisions if isinstance(r, dict)],
        "timings": result.get("timings") or {},
        "created_at": run.created_at,
        "simulations": [
            {"id": sim.pk, "success": sim.success, "url": _absolute(request, "api:simulation-detail", sim.pk)}
            for sim in run.simulations.all()
        ],
        "executions": _count(count),
        "links": {
            "self": _absolute(request, "api:plan-detail", run.pk),
            "page": _absolute(request, "planning:run-detail", run.pk),
            "cpl": _absolute(request, "api:plan-cpl", run.pk),
            "shop_domain": _absolute(request, "api:plan-shop-domain", run.pk),
            "shop_problem": _absolute(request, "api:plan-shop-problem", run.pk),
            "simulations": _absolute(request, "api:plan-simulate", run.pk),
            "reports": _absolute(request, "api:plan-report", run.pk),
        },
    }


class PlanDetailApi(PlanningApi):
    @extend_schema(operation_id="plans_retrieve", responses={200: PlanRunSerializer, 404: NOT_FOUND})
    def get(self, request, pk: int):
        return Response(PlanRunSerializer(plan_run_data(request, self.visible_run(request, pk))).data)


class _PlanTextApi(PlanningApi):
    """One of a plan run's texts, as a file a robot stores."""

    content_negotiation_class = _AnyAccept
    field = ""
    content_type = ""
    what = ""
    suffix = ""

    def get(self, request, pk: int):
        run = self.visible_run(request, pk)
        text = getattr(run, self.field)
        if not text:
            raise NotFound(
                f"plan run {pk} has no {self.what} (the robot could not execute the task or no plan was found)"
            )
        response = HttpResponse(text, content_type=f"{self.content_type}; charset=utf-8")
        response["Content-Disposition"] = f'inline; filename="plan{run.pk}-{self.suffix}"'
        return response


def _text_schema(operation_id: str, content_type: str, what: str):
    return extend_schema(
        operation_id=operation_id,
        description=what,
        responses={(200, content_type): OpenApiTypes.STR, (404, "application/json"): NOT_FOUND},
    )


class PlanCplApi(_PlanTextApi):
    field, content_type, what, suffix = "cpl", "text/x-lisp", "CRAM plan", "plan.lisp"

    @_text_schema("plans_cpl", "text/x-lisp", "the chosen plan as a CRAM plan (def-cram-function)")
    def get(self, request, pk: int):
        return super().get(request, pk)


class PlanShopDomainApi(_PlanTextApi):
    field, content_type, what, suffix = "domain_text", "text/plain", "SHOP2 domain", "domain.lisp"

    @_text_schema("plans_shop_domain", "text/plain", "the SHOP2 domain the plan was searched in")
    def get(self, request, pk: int):
        return super().get(request, pk)


class PlanShopProblemApi(_PlanTextApi):
    field, content_type, what, suffix = "problem_text", "text/plain", "SHOP2 problem", "problem.lisp"

    @_text_schema("plans_shop_problem", "text/plain", "the SHOP2 problem (initial state and task network)")
    def get(self, request, pk: int):
        return super().get(request, pk)


class PlanSimulateApi(PlanningApi):
    permission_classes = [IsAuthenticated]

    @extend_schema(
        operation_id="plans_simulate",
        request=SimulationInputSerializer,
        parameters=LOCATION,
        responses={
            202: OpenApiResponse(JobSerializer, description="queued; follow the job in Location"),
            400: BAD_REQUEST,
            401: UNAUTHENTICATED,
            404: NOT_FOUND,
            429: THROTTLED,
            503: UNAVAILABLE,
        },
    )
    def post(self, request, pk: int):
        run = self.visible_run(request, pk)
        serializer = SimulationInputSerializer(data=request.data)
        serializer.is_valid(raise_exception=True)
        job = services.simulation_job_create(
            plan_run=run,
            plan_index=serializer.validated_data.get("plan_index"),
            user=request.user,
            model=serializer.validated_data.get("model"),
        )
        return _accepted(request, job)


class SimulationDetailApi(PlanningApi):
    @extend_schema(operation_id="simulations_retrieve", responses={200: SimulationRunSerializer, 404: NOT_FOUND})
    def get(self, request, pk: int):
        sim = self.visible_simulation(request, pk)
        report = sim.report or {}
        data = {
            "id": sim.pk,
            "plan": _absolute(request, "api:plan-detail", sim.plan_run_id),
            "plan_index": sim.plan_index,
            "success": sim.success,
            "sim_time": report.get("sim_time", 0.0),
            "steps": report.get("steps", []),
            "checks": report.get("checks", {}),
            "replay": _absolute(request, "planning:simulation-replay", sim.pk) if sim.replay_html else None,
            "page": _absolute(request, "planning:simulation-detail", sim.pk),
            "created_at": sim.created_at,
        }
        return Response(SimulationRunSerializer(data).data)


def report_data(request, report: ExecutionReport) -> dict:
    count = selectors.execution_report_counts(user=request.user, task_iris=[report.task_iri]).get(
        (report.task_iri, report.robot_iri)
    )
    return {
        "id": report.pk,
        "plan": _absolute(request, "api:plan-detail", report.plan_run_id),
        "plan_index": report.plan_index,
        "task": report.task_iri,
        "robot": report.robot_iri,
        "outcome": report.outcome,
        "steps": report.steps,
        "observed_facts": report.observed_facts,
        "duration": report.duration,
        "notes": report.notes,
        "created_at": report.created_at,
        "executions": _count(count),
    }


class PlanReportCreateApi(PlanningApi):
    permission_classes = [IsAuthenticated]

    @extend_schema(
        operation_id="plans_report",
        request=ExecutionReportInputSerializer,
        responses={
            201: ExecutionReportSerializer,
            400: BAD_REQUEST,
            401: UNAUTHENTICATED,
            404: NOT_FOUND,
            413: TOO_LARGE,
            429: THROTTLED,
        },
    )
    def post(self, request, pk: int):
        run = self.visible_run(request, pk)
        length = request.META.get("CONTENT_LENGTH") or "0"
        if not length.isdigit() or int(length) > REPORT_MAX_BYTES:
            return Response(
                {"detail": f"an execution report is at most {REPORT_MAX_BYTES:,} bytes of JSON, not {length} bytes"},
                status=status.HTTP_413_REQUEST_ENTITY_TOO_LARGE,
            )
        serializer = ExecutionReportInputSerializer(data=request.data)
        serializer.is_valid(raise_exception=True)
        data = serializer.validated_data
        report, overlay = execution_report_create_saving_facts(  # planning/learned.py: the opt-in save_facts
            save_facts=data.get("save_facts", False),
            plan_run=run,
            steps=data["steps"],
            observed_facts=data["observed_facts"],
            plan_index=data.get("plan_index"),
            outcome=data.get("outcome"),
            notes=data["notes"],
            user=request.user,
        )
        body = dict(ExecutionReportSerializer(report_data(request, report)).data)
        if overlay is not None:
            body["overlay_revision"] = {"document": overlay.document.slug, "number": overlay.number}
        return Response(body, status=status.HTTP_201_CREATED)


class RecipeFeasibilityApi(PlanningApi):
    @extend_schema(
        operation_id="recipes_feasibility",
        parameters=[OpenApiParameter("robot", str, description="a robot individual IRI; default: every robot")],
        responses={200: FeasibilitySerializer, 404: NOT_FOUND},
    )
    def get(self, request, slug: str):
        try:
            document = knowledge_selectors.document_get(slug=slug)
        except Document.DoesNotExist:
            document = None
        if document is None or not can_view(request.user, document):
            raise NotFound(f"no document {slug!r} that you may read")
        robot = request.query_params.get("robot") or None
        feasibility = selectors.recipe_feasibility(document=document, user=request.user)
        counts = selectors.execution_report_counts(user=request.user, task_iris=feasibility)
        verdicts = []
        for recipe, rows in feasibility.items():
            for row in rows:
                if robot is not None and row.robot_iri != robot:
                    continue
                count = counts.get((recipe, row.robot_iri))
                report = row.report.to_dict()
                verdicts.append(
                    {
                        "recipe": recipe,
                        "robot": row.robot_iri,
                        "robot_document": row.robot_document.slug if row.robot_document else None,
                        "executable": report["executable"],
                        "required_capabilities": report["required_capabilities"],
                        "required_components": report["required_components"],
                        "missing_capabilities": report["missing_capabilities"],
                        "missing_components": report["missing_components"],
                        "executions": _count(count),
                    }
                )
        if robot is not None and not verdicts and feasibility:
            raise NotFound(f"no robot {robot} in the documents you may read")
        return Response(FeasibilitySerializer({"document": document.slug, "verdicts": verdicts}).data)
