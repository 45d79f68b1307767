"""The job dashboard: every job with its status and progress; a JSON view the page polls."""

from django.contrib.auth.decorators import login_required
from django.core.exceptions import PermissionDenied
from django.http import JsonResponse
from django.shortcuts import get_object_or_404, redirect, render
from django.views.decorators.http import require_POST

from . import selectors, services
from .models import Job
from .services import INTERNAL_ERROR


def shown_error(job: Job, user) -> str:
    """A job's error as this user may see it: a bug's traceback (server paths, code) is for staff."""
    if job.error.startswith(INTERNAL_ERROR) and not getattr(user, "is_staff", False):
        return INTERNAL_ERROR + " (an administrator can see the details on this job's page)"
    return job.error


def _as_dict(job: Job, user=None) -> dict:
    return {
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
        "worker": job.worker,
    }


def dashboard(request):
    jobs = selectors.job_list(kind=request.GET.get("kind") or None, status=request.GET.get("status") or None)
    return render(request, "jobs/dashboard.html", {"jobs": jobs, "statuses": Job.Status.choices})


def dashboard_json(request):
    jobs = selectors.job_list(kind=request.GET.get("kind") or None, status=request.GET.get("status") or None)
    return JsonResponse({"jobs": [_as_dict(j, request.user) for j in jobs]})


def job_detail(request, pk: int):
    job = get_object_or_404(Job, pk=pk)
    if request.headers.get("Accept", "").startswith("application/json") or request.GET.get("format") == "json":
        return JsonResponse(_as_dict(job, request.user))
    return render(
        request,
        "jobs/detail.html",
        {
            "job": job,
            "error": shown_error(job, request.user),
            "may_cancel": may_cancel(request.user, job),
        },
    )


@require_POST
@login_required
def job_cancel(request, pk: int):
    job = get_object_or_404(Job, pk=pk)
    if not may_cancel(request.user, job):
        raise PermissionDenied(
            f"job {job.pk} was started by {job.created_by or 'nobody'}; only they (or staff) may cancel it"
        )
    services.job_cancel(job=job)
    return redirect("jobs:detail", pk=job.pk)


def may_cancel(user, job: Job) -> bool:
    """Who started a job may cancel it; so may staff (an operator stopping a runaway job)."""
    return user.is_authenticated and (
        user.is_staff or user.is_superuser or (job.created_by_id is not None and job.created_by_id == user.pk)
    )
