"""A wrong REDIS_URL: submitting a job says at once that the job service is unavailable, and the job is
stored as failed with that reason, never left "queued" for a worker that will not come."""

from __future__ import annotations

import pytest

from roboearth_web.jobs import services
from roboearth_web.jobs.models import Job
from tests.jobs.broker import dead_broker

pytestmark = pytest.mark.django_db(transaction=True)  # on_commit runs at once, as in a request
TURTLE = "@prefix : <http://example.org/#> .\n:a :b :c .\n"


def test_a_submit_to_a_dead_broker_fails_the_job_with_the_reason():
    with dead_broker(), pytest.raises(services.JobServiceUnavailable, match="^the job service is unavailable"):
        services.owl_validate_job_create(source=TURTLE, name="t.ttl")
    job = Job.objects.get()
    assert job.status == Job.Status.FAILED and job.finished_at is not None
    assert job.error.startswith("the job service is unavailable: the message broker could not be reached")
    assert "127.0.0.1:1" not in job.error  # where the broker is, is for the operator's log
    assert not job.celery_task_id and job.attempts == 0


def test_after_the_broker_is_back_jobs_run_again():
    with dead_broker(), pytest.raises(services.JobServiceUnavailable):
        services.owl_validate_job_create(source=TURTLE)
    job = services.owl_validate_job_create(source=TURTLE)
    job.refresh_from_db()
    assert job.status == Job.Status.SUCCEEDED, job.error
