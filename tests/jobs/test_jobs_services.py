"""Job lifecycle in the in-process mode (the embedded default): create -> run -> progress -> result,
failures a user caused, unknown kinds, cancellation."""

from pathlib import Path

import pytest
import rdflib

from roboearth_web.jobs import services
from roboearth_web.jobs.handlers import JobError
from roboearth_web.jobs.models import Job

pytestmark = pytest.mark.django_db

SRDL_CAP = "owl/knowrob_knowrob__mod_srdl_owl_srdl2-cap.owl"


def test_job_runs_in_process_and_stores_result(corpus_dir: Path, django_capture_on_commit_callbacks):
    source = (corpus_dir / SRDL_CAP).read_text()
    expected = len(rdflib.Graph().parse(data=source, format="xml"))
    with django_capture_on_commit_callbacks(execute=True):
        job = services.job_create(kind="owl.validate", params={"source": source, "name": "srdl2-cap.owl"})
    job.refresh_from_db()
    assert job.status == Job.Status.SUCCEEDED, job.error
    assert job.result["triples"] == expected
    assert job.progress == 1.0
    assert job.started_at <= job.finished_at
    assert job.celery_task_id  # it went through Celery's eager path, not a direct call


def test_bad_owl_fails_the_job_with_the_line(django_capture_on_commit_callbacks):
    bad = '<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">\n<owl:Class>\n</rdf:RDF>\n'
    with django_capture_on_commit_callbacks(execute=True):
        job = services.job_create(kind="owl.validate", params={"source": bad, "name": "bad.owl"})
    job.refresh_from_db()
    assert job.status == Job.Status.FAILED
    assert job.error.startswith("bad.owl:4:"), job.error  # file and line of the stray close tag
    assert "opened at line 3" in job.error
    assert job.result is None


def test_unknown_kind_is_refused_before_anything_is_stored():
    with pytest.raises(JobError, match="unknown job kind 'teleport'"):
        services.job_create(kind="teleport", params={})
    assert Job.objects.count() == 0


def test_cancel_a_queued_job_stops_it_before_it_runs():
    job = services.job_create(kind="owl.validate", params={"source": "@prefix : <http://x#> . :a :b :c ."})
    services.job_cancel(job=job)  # on_commit has not fired: the job is still queued
    assert job.status == Job.Status.CANCELLED
    ran = services.job_run(job_id=job.pk)
    assert ran.status == Job.Status.CANCELLED and ran.result is None
