"""The embedded default runs jobs in this process, in a pool of threads off the request thread: a submit
returns before the work has begun, the job's changes are published to the live pages as they happen."""

from __future__ import annotations

import threading
import time

import pytest
from celery import shared_task
from django.db import transaction

from roboearth_web.jobs import services
from roboearth_web.jobs.models import Job
from roboearth_web.jobs.tasks import JobTask, run_job

pytestmark = pytest.mark.django_db(transaction=True)
RELEASE = threading.Event()
SEEN_THREADS: list[str] = []


def _held_work(job, progress):
    SEEN_THREADS.append(threading.current_thread().name)
    progress(0.5, "waiting for the test")
    if not RELEASE.wait(30):
        raise services.JobError("the test never released the job")
    return {"released": True}


@shared_task(base=JobTask, bind=True, name="tests.live.held")
def held_task(self, job_id: int) -> str:
    return run_job(self, job_id, _held_work)


def _wait_for(job: Job, status: str, progress: float | None = None, timeout: float = 30.0) -> Job:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        job.refresh_from_db()
        if job.status == status and (progress is None or job.progress == progress):
            return job
        time.sleep(0.05)
    raise AssertionError(f"job {job.pk} is {job.status} at {job.progress}, not {status}, after {timeout} s")


def test_a_submit_returns_before_the_job_runs_and_the_job_runs_in_a_thread_of_the_pool(settings, monkeypatch):
    settings.JOBS_IN_PROCESS_THREADS = True
    published: list[tuple[str, dict]] = []
    monkeypatch.setattr("roboearth_web.live.publish._pump.put", lambda group, msg: published.append((group, msg)))
    RELEASE.clear()
    with transaction.atomic():
        job = services.job_create(kind="held", task=held_task)
    # the submit is back; the work waits for the test, so it cannot have run inside the submit
    job = _wait_for(job, Job.Status.RUNNING, progress=0.5)
    assert job.progress_message == "waiting for the test"
    assert SEEN_THREADS and SEEN_THREADS[-1].startswith("job") and SEEN_THREADS[-1] != threading.current_thread().name
    RELEASE.set()
    job = _wait_for(job, Job.Status.SUCCEEDED)
    assert job.result == {"released": True} and job.celery_task_id == f"in-process-{job.pk}"
    # every change went to the job's page and to the dashboards: created, started, progress, finished
    assert [g for g, _ in published].count("jobs") >= 4
    assert {g for g, _ in published} == {"jobs", f"job-{job.pk}"}
    assert all(m == {"type": "job", "id": job.pk} for _, m in published)


def test_without_threads_the_job_runs_inside_the_submit(settings):
    settings.JOBS_IN_PROCESS_THREADS = False
    job = services.owl_validate_job_create(source="@prefix : <http://e.org/#> .\n:a :b :c .\n", name="t.ttl")
    job.refresh_from_db()
    assert job.status == Job.Status.SUCCEEDED and job.result == {"triples": 1, "subjects": 1}
