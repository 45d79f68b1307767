"""Planning and simulation jobs through the real parts: committed rows, Redis, a separate worker."""

import os
import time

import pytest

from roboearth_web.jobs.models import Job
from roboearth_web.jobs.services import job_create
from roboearth_web.planning.models import PlanRun, SimulationRun

pytestmark = [pytest.mark.worker, pytest.mark.django_db(transaction=True)]
KB = "http://roboearth-deliberation.org/kb/"


def _wait(job: Job, timeout: float = 120.0) -> Job:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        job.refresh_from_db()
        if job.is_finished:
            return job
        time.sleep(0.1)
    raise AssertionError(f"job {job.pk} still {job.status} ({job.progress_message}) after {timeout} s")


def test_worker_plans_and_simulates_amigo(celery_worker, paper_documents, owner):
    plan = _wait(
        job_create(
            kind="plan",
            user=owner,
            params={
                "task": KB + "transport-drink.owl#TransportADrink",
                "robot": KB + "amigo.owl#amigo-robot1",
                "environment": KB + "paper-world.owl#paper-world-map",
                "params": {"toLocation": KB + "paper-world.owl#bed1-top"},
            },
        )
    )
    assert plan.status == Job.Status.SUCCEEDED, plan.error
    assert int(plan.worker.rsplit(":", 1)[1]) != os.getpid()
    run = PlanRun.objects.get(pk=plan.result["plan_run"])
    assert run.executable and len(run.plans) == 2

    sim_job = _wait(job_create(kind="simulate", user=owner, params={"plan_run": run.pk}))
    assert sim_job.status == Job.Status.SUCCEEDED, sim_job.error
    assert sim_job.progress == 1.0
    sim = SimulationRun.objects.get(pk=sim_job.result["simulation_run"])
    assert sim.success and sim.replay_html
