"""The job dashboard and job pages: the jobs the visitor may see (the read rules of the plan runs they
belong to), with status and progress; a JSON view the page polls. Every read first reaps the jobs whose
worker is gone, so none shows "running" for ever."""

from __future__ import annotations

from csp.decorators import csp_update
from django.contrib.auth.decorators import login_required
from django.core.exceptions import PermissionDenied
from django.http import HttpRequest, HttpResponse, JsonResponse
from django.shortcuts import redirect, render
from django.views.decorators.http import require_POST

from roboearth_web.knowledge.permissions import can_cancel_job, can_see_job_worker, check_can_view_job
from roboearth_web.live.views import LIVE_VIEWER_CSP
from roboearth_web.pages.document_access import Subject, access

from . import selectors, services
from .models import Job
from .services import JobServiceUnavailable

JOB = Subject(what="job", kwarg="pk", load=selectors.job_get, checks={"view": check_can_view_job})


def shown_error(job: Job, user) -> str:
    """A job's error as this user may see it: a bug's traceback (server paths, code) is for staff."""
    return selectors.job_error_shown(job, user)


def _as_dict(job: Job, user) -> dict:
    return selectors.job_summary(job, user)


def _listed(request: HttpRequest) -> list[Job]:
    services.jobs_reap()
    return selectors.job_list(
        user=request.user, kind=request.GET.get("kind") or None, status=request.GET.get("status") or None
    )


def dashboard(request: HttpRequest) -> HttpResponse:
    jobs = _listed(request)
    labels = selectors.subject_labels(jobs, request.user)
    return render(
        request,
        "jobs/dashboard.html",
        {
            "jobs": [(job, selectors.job_subjects(job, labels)) for job in jobs],
            "statuses": Job.Status.choices,
            "show_worker": can_see_job_worker(request.user),
        },
    )


def dashboard_json(request: HttpRequest) -> JsonResponse:
    jobs = _listed(request)
    labels = selectors.subject_labels(jobs, request.user)
    return JsonResponse({"jobs": [selectors.job_summary(j, request.user, labels) for j in jobs]})


@csp_update(LIVE_VIEWER_CSP)  # the live 3D viewer (meshcat) on a simulating job's page
@access(JOB)
def job_detail(request: HttpRequest, job: Job) -> HttpResponse:
    if not job.is_finished and services.jobs_reap():
        job.refresh_from_db()
    if request.headers.get("Accept", "").startswith("application/json") or request.GET.get("format") == "json":
        return JsonResponse(_as_dict(job, request.user))
    return render(
        request,
        "jobs/detail.html",
        {
            "job": job,
            "error": shown_error(job, request.user),
            "subjects": selectors.job_subjects(job, selectors.subject_labels([job], request.user)),
            "result_rows": selectors.job_result_rows(job),
            "replay": selectors.job_replay_url(job),
            "may_cancel": can_cancel_job(request.user, job),
            "show_worker": can_see_job_worker(request.user),
        },
    )


@require_POST
@login_required
@access(JOB)
def job_cancel(request: HttpRequest, job: Job) -> HttpResponse:
    if not can_cancel_job(request.user, job):
        raise PermissionDenied("only who started this job, or staff, may cancel it")
    services.job_cancel(job=job)
    return redirect("jobs:detail", pk=job.pk)


def unavailable(request: HttpRequest, error: JobServiceUnavailable) -> HttpResponse:
    """The answer to a submit while the broker is unreachable: 503, and what to do."""
    if request.headers.get("Accept", "").startswith("application/json"):
        return JsonResponse({"error": str(error)}, status=503, headers={"Retry-After": "30"})
    response = render(request, "jobs/unavailable.html", {"error": str(error)}, status=503)
    response["Retry-After"] = "30"
    return response
