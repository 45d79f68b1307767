"""Celery tasks: load the job id, call the service. Nothing else lives here."""

from celery import shared_task

from . import services


@shared_task(name="jobs.run", acks_late=True)
def job_run_task(job_id: int) -> str:
    return services.job_run(job_id=job_id).status
