"""Planning and simulation jobs through the real parts: committed rows, Redis, a separate worker."""

import os
import time

import pytest

from roboearth_web.jobs.models import Job
from roboearth_web.planning.models import PlanRun, SimulationRun
from roboearth_web.planning.services import plan_job_create, plan_run_create, simulation_job_create
from tests.paper import AMIGO, COB, KB, TASK, WORLD

pytestmark = [pytest.mark.worker, pytest.mark.django_db(transaction=True)]
DROP_OFF = {"toLocation": KB + "paper-world.owl#bed1-top"}


def _wait(job: Job, timeout: float = 120.0) -> Job:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        job.refresh_from_db()
        if job.is_finished:
            return job
        time.sleep(0.1)
    raise AssertionError(f"job {job.pk} still {job.status} ({job.progress_message}) after {timeout} s")


def test_worker_plans_and_simulates_amigo(celery_worker, paper_documents, owner):
    plan = _wait(plan_job_create(task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner))
    assert plan.status == Job.Status.SUCCEEDED, plan.error
    assert int(plan.worker.rsplit(":", 1)[1]) != os.getpid()
    run = PlanRun.objects.get(pk=plan.result["plan_run"])
    assert run.executable and len(run.plans) == 2
    assert sorted(plan.documents) == sorted(r["slug"] for r in run.revisions)  # the job reads what the run names

    sim_job = _wait(simulation_job_create(plan_run=run, user=owner))
    assert sim_job.status == Job.Status.SUCCEEDED, sim_job.error
    assert sim_job.progress == 1.0
    sim = SimulationRun.objects.get(pk=sim_job.result["simulation_run"])
    assert sim.success and sim.replay_html


def test_the_worker_stops_a_job_at_its_time_limit(celery_worker, paper_documents, owner):
    """The Care-O-bot's paper plan takes about two seconds of simulation (BENCHMARKS.md: 1.7 s of
    execution alone, plus building the world and writing the replay); with a 1 s limit the worker
    stops it and nothing is stored."""
    run = plan_run_create(task_iri=TASK, robot_iri=COB, environment_iri=WORLD, params=DROP_OFF, user=owner)
    job = _wait(simulation_job_create(plan_run=run, user=owner, time_limit=1), timeout=60)
    assert job.status == Job.Status.FAILED
    assert job.error.startswith("exceeded the time limit of 1 s"), job.error
    assert job.progress < 1.0 and job.result is None
    assert not SimulationRun.objects.exists()
