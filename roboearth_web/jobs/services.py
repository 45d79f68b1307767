"""Job writes: create (and enqueue once the transaction commits), run, report progress, cancel."""

from __future__ import annotations

import os
import socket
import traceback
from typing import Any

from django.db import transaction
from django.utils import timezone

from . import handlers
from .models import Job

INTERNAL_ERROR = "internal error"


def job_create(*, kind: str, params: dict[str, Any] | None = None, user=None) -> Job:
    """Store a queued job and hand it to the queue after commit (a worker must see the row)."""
    handlers.handler_for(kind)  # unknown kinds fail here, before anything is stored
    job = Job.objects.create(kind=kind, params=params or {}, created_by=user if getattr(user, "pk", None) else None)
    transaction.on_commit(lambda: _enqueue(job.pk))
    return job


def _enqueue(job_id: int) -> None:
    from .tasks import job_run_task

    async_result = job_run_task.delay(job_id)
    # In-process mode the job has already run inside delay(); only record the id if still queued.
    Job.objects.filter(pk=job_id, celery_task_id="").update(celery_task_id=async_result.id or "")


def job_report_progress(*, job_id: int, fraction: float, message: str = "") -> None:
    """Record progress; raise JobCancelled if the user asked to stop (checked at every report)."""
    fraction = min(max(float(fraction), 0.0), 1.0)
    Job.objects.filter(pk=job_id).update(progress=fraction, progress_message=message[:255])
    if Job.objects.filter(pk=job_id, cancel_requested=True).exists():
        raise handlers.JobCancelled()


def job_run(*, job_id: int) -> Job:
    """Run a job's handler, recording start, progress, result or error. Safe to call twice: a job
    that already finished is left alone."""
    job = Job.objects.get(pk=job_id)
    if job.is_finished:
        return job
    if job.cancel_requested:
        return _finish(job, Job.Status.CANCELLED, error="cancelled before it started")
    job.status = Job.Status.RUNNING
    job.started_at = timezone.now()
    job.worker = f"{socket.gethostname()}:{os.getpid()}"
    job.save(update_fields=["status", "started_at", "worker"])

    def progress(fraction: float, message: str = "") -> None:
        job_report_progress(job_id=job.pk, fraction=fraction, message=message)

    try:
        result = handlers.handler_for(job.kind)(job.params, progress, job.created_by)
    except handlers.JobCancelled:
        return _finish(job, Job.Status.CANCELLED, error="cancelled by the user")
    except handlers.JobError as exc:
        return _finish(job, Job.Status.FAILED, error=str(exc))
    except Exception:  # a bug, not the user's fault: keep the traceback for the operator
        return _finish(job, Job.Status.FAILED, error=INTERNAL_ERROR + ":\n" + traceback.format_exc(limit=20))
    job.result = result
    return _finish(job, Job.Status.SUCCEEDED, progress=1.0)


def _finish(job: Job, status: str, *, error: str = "", progress: float | None = None) -> Job:
    job.refresh_from_db(fields=["progress", "progress_message"])
    job.status = status
    job.error = error
    job.finished_at = timezone.now()
    if progress is not None:
        job.progress = progress
    job.save(update_fields=["status", "error", "finished_at", "result", "progress"])
    return job


def job_cancel(*, job: Job) -> Job:
    """Ask a job to stop. A queued job is cancelled at once; a running one stops at its next progress
    report."""
    if job.is_finished:
        return job
    Job.objects.filter(pk=job.pk).update(cancel_requested=True)
    Job.objects.filter(pk=job.pk, status=Job.Status.QUEUED).update(
        status=Job.Status.CANCELLED, finished_at=timezone.now(), error="cancelled before it started"
    )
    job.refresh_from_db()
    return job
