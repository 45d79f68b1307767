"""No job stays "running" without a live worker. The rows here are in the state a killed worker leaves
them (status "running", the host:pid that ran it, its last heartbeat); what happens next is the
service's: a read of the dashboard reaps them, a redelivered task runs a lost job once more, cancel
ends an orphan at once."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from datetime import timedelta

import pytest
from django.contrib.auth import get_user_model
from django.core.management import call_command
from django.urls import reverse
from django.utils import timezone

from roboearth_web.jobs import services
from roboearth_web.jobs.models import Job

pytestmark = pytest.mark.django_db
TURTLE = "@prefix : <http://example.org/#> .\n:a :b :c .\n"
HOST = socket.gethostname()


@pytest.fixture
def staff():
    return get_user_model().objects.create_user("ops", password="pw-ops-1", is_staff=True)


@pytest.fixture(scope="module")
def dead_pid() -> int:
    """The pid of a process of this host that has exited."""
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def _left_running(*, worker: str, silent_for: float, attempts: int = 1, created_by=None) -> Job:
    beat = timezone.now() - timedelta(seconds=silent_for)
    return Job.objects.create(
        kind="owl.validate",
        params={"source": TURTLE, "name": "t.ttl"},
        status=Job.Status.RUNNING,
        worker=worker,
        attempts=attempts,
        started_at=beat - timedelta(seconds=1),
        heartbeat_at=beat,
        created_by=created_by,
    )


def test_a_job_whose_worker_went_silent_is_failed_by_the_next_dashboard_read(client, staff):
    lost = _left_running(worker="worker-7:4242", silent_for=services.heartbeat_timeout() + 15, created_by=staff)
    alive = _left_running(worker="worker-7:4243", silent_for=1, created_by=staff)
    client.force_login(staff)
    listing = client.get(reverse("jobs:dashboard-json")).json()["jobs"]
    status = {j["id"]: j["status"] for j in listing}
    assert status == {lost.pk: "failed", alive.pk: "running"}
    lost.refresh_from_db()
    assert "stopped answering" in lost.error and lost.finished_at is not None
    assert "worker-7" not in lost.error  # host and pid are for staff, not in the error everyone sees


def test_a_job_whose_process_on_this_host_is_gone_is_failed_soon(dead_pid):
    """No need to wait for the heartbeat timeout when this host can tell the process is gone; but a
    few heartbeats' grace first, for the queue to hand the job to another process."""
    gone = _left_running(worker=f"{HOST}:{dead_pid}", silent_for=3 * services.heartbeat_interval())
    just_now = _left_running(worker=f"{HOST}:{dead_pid}", silent_for=0)
    assert services.jobs_reap() == [gone.pk]
    gone.refresh_from_db()
    just_now.refresh_from_db()
    assert gone.status == Job.Status.FAILED and "process running this job is gone" in gone.error
    assert just_now.status == Job.Status.RUNNING
    assert services.jobs_reap(grace=0) == [just_now.pk]  # what a worker does when it starts


def test_the_reap_jobs_command_output(capsys):
    lost = _left_running(worker="w:1", silent_for=services.heartbeat_timeout() + 1)
    call_command("reap_jobs")
    assert capsys.readouterr().out.strip() == f"failed 1 job(s) whose worker was gone: {lost.pk}"
    call_command("reap_jobs")
    assert capsys.readouterr().out.strip() == "no running job without a live worker"


def test_a_lost_job_given_back_to_the_queue_runs_once_more(dead_pid):
    """The worker process died mid-job and the broker gave the task back (late ack, reject on worker
    loss): the next delivery runs the job again, in this process."""
    job = _left_running(worker=f"{HOST}:{dead_pid}", silent_for=1, attempts=1)
    ran = services.job_execute(job_id=job.pk, work=services.owl_validate)
    assert ran.status == Job.Status.SUCCEEDED, ran.error
    assert ran.attempts == 2 and ran.worker == f"{HOST}:{os.getpid()}"
    assert ran.result == {"triples": 1, "subjects": 1}


def test_a_job_that_lost_its_worker_twice_is_not_run_a_third_time(dead_pid):
    job = _left_running(worker=f"{HOST}:{dead_pid}", silent_for=1, attempts=services.MAX_ATTEMPTS)
    ran = services.job_execute(job_id=job.pk, work=services.owl_validate)
    assert ran.status == Job.Status.FAILED
    assert ran.error == services._lost_error(services.MAX_ATTEMPTS)
    assert ran.result is None and ran.attempts == services.MAX_ATTEMPTS


def test_a_second_delivery_while_the_first_run_is_alive_leaves_it_alone():
    parent = f"{HOST}:{os.getppid()}"  # a live process that is not this one
    job = _left_running(worker=parent, silent_for=1)
    ran = services.job_execute(job_id=job.pk, work=services.owl_validate)
    assert (ran.status, ran.worker, ran.attempts, ran.result) == (Job.Status.RUNNING, parent, 1, None)


def test_a_run_that_was_reaped_meanwhile_does_not_overwrite_the_outcome():
    job = _left_running(worker=f"{HOST}:{os.getpid()}", silent_for=services.heartbeat_timeout() + 1)
    services.jobs_reap()
    with pytest.raises(services.JobCancelled):  # its next progress report tells the lost run to stop
        services.job_report_progress(job_id=job.pk, fraction=0.5, worker=job.worker)
    assert services.job_heartbeat(job_id=job.pk, worker=job.worker) is True
    job.refresh_from_db()
    assert job.status == Job.Status.FAILED and job.progress == 0.0


def test_cancel_ends_an_orphaned_job_at_once_and_asks_a_live_one_to_stop(client, staff, dead_pid):
    orphan = _left_running(worker=f"{HOST}:{dead_pid}", silent_for=3 * services.heartbeat_interval(), created_by=staff)
    live = _left_running(worker="worker-7:4243", silent_for=1, created_by=staff)
    client.force_login(staff)
    for job in (orphan, live):
        assert client.post(reverse("jobs:cancel", args=[job.pk])).status_code == 302
    orphan.refresh_from_db()
    live.refresh_from_db()
    assert orphan.status == Job.Status.CANCELLED and "already gone" in orphan.error
    assert live.status == Job.Status.RUNNING and live.cancel_requested
    with pytest.raises(services.JobCancelled):  # it stops at its next progress report
        services.job_report_progress(job_id=live.pk, fraction=0.5, worker=live.worker)
    assert services.job_heartbeat(job_id=live.pk, worker=live.worker) is True  # or its next heartbeat
