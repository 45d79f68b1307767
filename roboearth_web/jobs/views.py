"""The job dashboard: every job with its status and progress; a JSON view the page polls."""
from django.contrib.auth.decorators import login_required
from django.http import JsonResponse
from django.shortcuts import get_object_or_404, redirect, render
from django.views.decorators.http import require_POST

from . import selectors, services
from .models import Job


def _as_dict(job: Job) -> dict:
    return {
        "id": job.pk, "kind": job.kind, "status": job.status, "progress": job.progress,
        "progress_message": job.progress_message, "error": job.error, "result": job.result,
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
    return JsonResponse({"jobs": [_as_dict(j) for j in jobs]})


def job_detail(request, pk: int):
    job = get_object_or_404(Job, pk=pk)
    if request.headers.get("Accept", "").startswith("application/json") or request.GET.get("format") == "json":
        return JsonResponse(_as_dict(job))
    return render(request, "jobs/detail.html", {"job": job})


@require_POST
@login_required
def job_cancel(request, pk: int):
    job = get_object_or_404(Job, pk=pk)
    services.job_cancel(job=job)
    return redirect("jobs:detail", pk=job.pk)
