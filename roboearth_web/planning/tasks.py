"""The planning app's Celery tasks: load the job id, run the planning service's work function under the
jobs app's lifecycle (attempts, heartbeat, time limit, cancel). Nothing else lives here."""

from __future__ import annotations

from celery import Task, shared_task

from roboearth_web.jobs.tasks import JobTask, run_job

from . import services


@shared_task(base=JobTask, bind=True, name="planning.plan")
def plan_task(self: Task, job_id: int) -> str:
    return run_job(self, job_id, services.plan_job_work)


@shared_task(base=JobTask, bind=True, name="planning.simulate")
def simulate_task(self: Task, job_id: int) -> str:
    return run_job(self, job_id, services.simulation_job_work)
