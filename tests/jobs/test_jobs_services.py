"""Job lifecycle in the in-process mode (the embedded default): create -> run -> progress -> result,
failures a user caused, cancellation, time limits as a job asks for them."""

from pathlib import Path

import pytest
import rdflib
from django.test import override_settings

from roboearth_web.jobs import services
from roboearth_web.jobs.models import Job
from roboearth_web.jobs.services import JobError

pytestmark = pytest.mark.django_db

SRDL_CAP = "owl/knowrob_knowrob__mod_srdl_owl_srdl2-cap.owl"


def test_job_runs_in_process_and_stores_result(corpus_dir: Path, django_capture_on_commit_callbacks):
    source = (corpus_dir / SRDL_CAP).read_text()
    expected = len(rdflib.Graph().parse(data=source, format="xml"))
    with django_capture_on_commit_callbacks(execute=True):
        job = services.owl_validate_job_create(source=source, name="srdl2-cap.owl")
    job.refresh_from_db()
    assert job.status == Job.Status.SUCCEEDED, job.error
    assert job.result["triples"] == expected
    assert job.progress == 1.0
    assert job.started_at <= job.heartbeat_at <= job.finished_at
    assert job.attempts == 1
    assert job.celery_task_id  # it went through Celery's eager path, not a direct call


def test_bad_owl_fails_the_job_with_the_line(django_capture_on_commit_callbacks):
    bad = '<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">\n<owl:Class>\n</rdf:RDF>\n'
    with django_capture_on_commit_callbacks(execute=True):
        job = services.owl_validate_job_create(source=bad, name="bad.owl")
    job.refresh_from_db()
    assert job.status == Job.Status.FAILED
    assert job.error.startswith("bad.owl:4:"), job.error  # file and line of the stray close tag
    assert "opened at line 3" in job.error
    assert job.result is None


def test_an_empty_source_is_refused_before_anything_is_stored():
    with pytest.raises(JobError, match="non-empty source"):
        services.owl_validate_job_create(source="  \n")
    assert Job.objects.count() == 0


def test_cancel_a_queued_job_stops_it_before_it_runs():
    job = services.owl_validate_job_create(source="@prefix : <http://x#> . :a :b :c .")
    services.job_cancel(job=job)  # on_commit has not fired: the job is still queued
    assert job.status == Job.Status.CANCELLED
    ran = services.job_execute(job_id=job.pk, work=services.owl_validate)
    assert ran.status == Job.Status.CANCELLED and ran.result is None and ran.attempts == 0


@override_settings(CELERY_TASK_SOFT_TIME_LIMIT=870, JOBS_TIME_LIMITS={"simulate": 300})
def test_a_job_may_ask_for_a_lower_time_limit_never_a_higher_one():
    assert services.job_time_limit("plan") == 870
    assert services.job_time_limit("simulate") == 300  # the kind's own limit
    assert services.job_time_limit("simulate", 1) == 1
    assert services.job_time_limit("plan", 10_000) == 870
    assert services.job_time_limit("plan", 0) == 1  # never "no limit"
    job = services.owl_validate_job_create(source="@prefix : <http://x#> . :a :b :c .")
    assert job.time_limit == 870
