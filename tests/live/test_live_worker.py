"""At scale: a real Celery worker process runs the simulation job and publishes through the Redis channel
layer; a real daphne (another process) delivers the frames to the job's websocket. CI runs it (phase 2
of ./dev test, with REDIS_URL and PostgreSQL)."""

from __future__ import annotations

import os

import pytest

from roboearth_web.live.wsclient import WebSocket
from tests.live.test_live_server import ROBOT_BASE, api_post, follow

pytestmark = [pytest.mark.worker, pytest.mark.django_db(transaction=True)]


def test_a_worker_streams_the_simulation_through_redis_to_the_asgi_server(
    celery_worker, daphne_server, cob_plan_run, owner, session_cookie
):
    from django.conf import settings

    from roboearth_web.api.services import robot_token_create
    from roboearth_web.jobs.models import Job

    assert "channels_redis" in settings.CHANNEL_LAYERS["default"]["BACKEND"]
    _, token = robot_token_create(user=owner, name="live worker test")
    status, _, job = api_post(daphne_server, f"/api/plans/{cob_plan_run.pk}/simulations/", token, {})
    assert status == 202
    url = f"ws://{daphne_server.host}:{daphne_server.port}/ws/jobs/{job['id']}/"
    with WebSocket.connect(url, cookie=f"sessionid={session_cookie(owner)}") as ws:
        messages = follow(ws, timeout=180)
    assert messages[-1]["job"]["status"] == "succeeded", messages[-1]["job"]["error"]
    kinds = [m["type"] for m in messages]
    assert "scene" in kinds  # live, or from the store a late joiner starts from (Redis)
    frames = [f for m in messages if m["type"] == "frames" for f in m["frames"] if not f.get("catch_up")]
    assert frames and any(ROBOT_BASE in f["poses"] for f in frames)
    times = [f["time"] for f in frames]
    if len(frames) > 20:
        assert (len(frames) - 1) / (times[-1] - times[0]) >= 10
    # the job ran in the worker, neither in this process nor in the server's
    worker = Job.objects.get(pk=job["id"]).worker
    assert int(worker.rsplit(":", 1)[1]) not in (os.getpid(), daphne_server.process.pid)
