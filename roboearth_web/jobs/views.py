"""The job dashboard and job pages: the jobs the visitor may see (the read rules of the plan runs they
belong to), with status and progress; a JSON view the page polls. Every read first reaps the jobs whose
worker is gone, so none shows "running" for ever."""

from __future__ import annotations

from django.contrib.auth.decorators import login_required
from django.core.exceptions import PermissionDenied
from django.http import HttpRequest, HttpResponse, JsonResponse
from django.shortcuts import redirect, render
from django.views.decorators.http import require_POST

from roboearth_web.knowledge.permissions import can_cancel_job, can_see_job_worker, check_can_view_job
from roboearth_web.pages.document_access import Subject, access

from . import selectors, services
from .models import Job
from .services import INTERNAL_ERROR, JobServiceUnavailable

JOB = Subject(what="job", kwarg="pk", load=selectors.job_get, checks={"view": check_can_view_job})


def shown_error(job: Job, user) -> str:
    """A job's error as this user may see it: a bug's traceback (server paths, code) is for staff."""
    if job.error.startswith(INTERNAL_ERROR) and not getattr(user, "is_staff", False):
        return INTERNAL_ERROR + " (an administrator can see the details on this job's page)"
    return job.error


def _as_dict(job: Job, user) -> dict:
    data = {
        "id": job.pk,
        "kind": job.kind,
        "status": job.status,
        "progress": job.progress,
        "progress_message": job.progress_message,
        "error": shown_error(job, user),
        "result": job.result,
        "created_by": job.created_by.get_username() if job.created_by else None,
        "created_at": job.created_at.isoformat(),
        "started_at": job.started_at.isoformat() if job.started_at else None,
        "finished_at": job.finished_at.isoformat() if job.finished_at else None,
        "attempts": job.attempts,
        "time_limit": job.time_limit,
    }
    if can_see_job_worker(user):
        data["worker"] = job.worker
        data["heartbeat_at"] = job.heartbeat_at.isoformat() if job.heartbeat_at else None
    return data


def _listed(request: HttpRequest) -> list[Job]:
    services.jobs_reap()
    return selectors.job_list(
        user=request.user, kind=request.GET.get("kind") or None, status=request.GET.get("status") or None
    )


def dashboard(request: HttpRequest) -> HttpResponse:
    return render(
        request,
        "jobs/dashboard.html",
        {"jobs": _listed(request), "statuses": Job.Status.choices, "show_worker": can_see_job_worker(request.user)},
    )


def dashboard_json(request: HttpRequest) -> JsonResponse:
    return JsonResponse({"jobs": [_as_dict(j, request.user) for j in _listed(request)]})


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
