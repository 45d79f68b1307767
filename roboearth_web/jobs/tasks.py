"""Celery tasks of the jobs app, and ``JobTask``, the base of every job's task (the planning app's too):
load the job id, call the lifecycle service with the kind's work function. Nothing else lives here."""

from __future__ import annotations

from billiard.exceptions import TimeLimitExceeded
from celery import Task, shared_task
from django.conf import settings

from . import services


class JobTask(Task):
    """Acknowledged when the job ends, and given back to the queue when the process running it dies (the
    job then runs once more, see ``services.job_execute``); the worker enforces its time limits; no
    result is kept in Celery's backend (the job's row is its state)."""

    acks_late = True
    reject_on_worker_lost = True
    ignore_result = True
    time_limit = settings.CELERY_TASK_TIME_LIMIT
    soft_time_limit = settings.CELERY_TASK_SOFT_TIME_LIMIT

    def on_failure(self, exc, task_id, args, kwargs, einfo) -> None:  # noqa: ARG002
        """In the worker's main process when the hard time limit killed the process running the job, and
        in the job's process when its task failed outside the lifecycle service (the database was gone)."""
        job_id = args[0] if args else kwargs.get("job_id")
        if job_id is None:
            return
        if isinstance(exc, TimeLimitExceeded):
            job = services.Job.objects.filter(pk=job_id).first()
            limit = job.time_limit if job is not None and job.time_limit else exc.args[0] if exc.args else "?"
            error = f"exceeded the time limit of {limit} s (the worker stopped it by force)"
        else:
            error = f"{services.INTERNAL_ERROR}: the job's task failed: {exc!r}"
        services.job_fail_unfinished(job_id=job_id, error=error)


def run_job(task: Task, job_id: int, work: services.Work) -> str:
    """The body of every job task."""
    job = services.job_execute(job_id=job_id, work=work, eager=bool(task.request.is_eager))
    return job.status if job is not None else "missing"


@shared_task(base=JobTask, bind=True, name="jobs.owl_validate")
def owl_validate_task(self: Task, job_id: int) -> str:
    return run_job(self, job_id, services.owl_validate)
