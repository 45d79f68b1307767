"""The job path through the real parts: the row is committed to the database, the task goes to Redis,
a separate `celery worker` process runs it and writes status, progress and result back."""

import os
import time
from pathlib import Path

import pytest
import rdflib

from roboearth_web.jobs import services
from roboearth_web.jobs.models import Job

pytestmark = [pytest.mark.worker, pytest.mark.django_db(transaction=True)]


def _wait_finished(job: Job, timeout: float = 60.0) -> Job:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        job.refresh_from_db()
        if job.is_finished:
            return job
        time.sleep(0.05)
    raise AssertionError(f"job {job.pk} still {job.status} after {timeout} s")


def test_a_real_worker_runs_the_job(celery_worker, corpus_dir: Path):
    source = (corpus_dir / "owl" / "knowrob_knowrob__mod_srdl_owl_srdl2-comp.owl").read_text()
    expected = len(rdflib.Graph().parse(data=source, format="xml"))
    job = services.owl_validate_job_create(source=source, name="srdl2-comp.owl")
    job = _wait_finished(job)
    assert job.status == Job.Status.SUCCEEDED, job.error
    assert job.result["triples"] == expected
    host, pid = job.worker.rsplit(":", 1)
    assert int(pid) != os.getpid()  # it ran in the worker process, not here
    assert job.celery_task_id and job.attempts == 1 and job.heartbeat_at is not None


def test_a_real_worker_reports_a_users_error(celery_worker):
    job = services.owl_validate_job_create(source="@prefix : <http://x#> .\n:a :b ", name="t.ttl")
    job = _wait_finished(job)
    assert job.status == Job.Status.FAILED
    assert "t.ttl" in job.error
