"""The live pages' websockets at unit level (channels' WebsocketCommunicator on the site's ASGI
application, the in-memory channel layer): who may listen to what, what a job's page and the dashboard
receive, and that bad input on a socket is ignored or closed with a code, never an error."""

from __future__ import annotations

import pytest
from asgiref.sync import async_to_sync
from channels.testing import WebsocketCommunicator
from django.conf import settings
from django.contrib.auth import get_user_model
from django.test import Client

from roboearth_web.jobs.models import Job
from roboearth_web.live import publish
from roboearth_web.live.consumers import CLOSE_FORBIDDEN, CLOSE_NOT_FOUND

pytestmark = pytest.mark.django_db(transaction=True)
T = 10  # seconds a message may take (the first one imports the site)


@pytest.fixture
def users():
    make = get_user_model().objects.create_user
    return make("ada", password="pw-ada-123"), make("bob", password="pw-bob-123")


def _cookie(user) -> bytes:
    client = Client()
    client.force_login(user)
    return f"{settings.SESSION_COOKIE_NAME}={client.cookies[settings.SESSION_COOKIE_NAME].value}".encode()


def _socket(path: str, cookie: bytes | None = None) -> WebsocketCommunicator:
    """A socket to ``path``, signed in with ``cookie`` (``_cookie(user)``, made before the event loop runs)."""
    from roboearth_web.asgi import application

    headers = [(b"host", b"testserver"), (b"origin", b"http://testserver")]
    if cookie is not None:
        headers.append((b"cookie", cookie))
    return WebsocketCommunicator(application, path, headers=headers)


def _private_job(user, **fields) -> Job:
    """A job on no document: only its creator (and staff) may see it."""
    return Job.objects.create(kind="simulate", params={"robot": "http://x.org/r.owl#cob"}, created_by=user, **fields)


def run(scenario):
    async_to_sync(scenario)()


def test_a_job_page_socket_gets_the_job_then_the_scene_then_only_the_poses_that_moved(users):
    ada, _ = users
    job = _private_job(ada, status=Job.Status.RUNNING)
    cookie = _cookie(ada)

    async def scenario():
        ws = _socket(f"/ws/jobs/{job.pk}/", cookie)
        connected, _ = await ws.connect()
        assert connected
        hello = await ws.receive_json_from(timeout=T)
        assert hello["type"] == "job" and hello["job"]["id"] == job.pk and hello["job"]["status"] == "running"
        assert hello["job"]["subjects"] == [{"role": "robot", "name": "cob", "iri": "http://x.org/r.owl#cob"}]

        stream = publish.LiveSimulation(job.pk, rate=10)
        stream.scene([b"\x81\xa4type\xa3set"])
        scene = await ws.receive_json_from(timeout=T)  # where to fetch it: scenes are too big for a message
        assert scene == {"type": "scene", "job": job.pk, "url": f"/live/jobs/{job.pk}/scene/", "commands": 1}
        stream.frame({"time": 0.1, "poses": {"cob/base": [0, 0, 0, 0, 0, 0, 1], "bed": [1, 1, 0, 0, 0, 0, 1]}})
        stream.frame({"time": 0.2, "poses": {"cob/base": [0.1, 0, 0, 0, 0, 0, 1], "bed": [1, 1, 0, 0, 0, 0, 1]}})
        frames = []
        while len(frames) < 2:
            message = await ws.receive_json_from(timeout=T)
            assert message["type"] == "frames"
            frames.extend(message["frames"])
        assert [f["time"] for f in frames] == [0.1, 0.2]
        assert set(frames[0]["poses"]) == {"cob/base", "bed"}
        assert frames[1]["poses"] == {"cob/base": [0.1, 0, 0, 0, 0, 0, 1]}  # the bed did not move
        assert all(isinstance(f["sent"], float) for f in frames)
        await ws.disconnect()

    run(scenario)


def test_a_viewer_that_joins_mid_run_starts_from_the_scene_and_the_robot_as_it_is_now(users):
    ada, _ = users
    job = _private_job(ada, status=Job.Status.RUNNING)
    stream = publish.LiveSimulation(job.pk, rate=10)
    stream.scene([b"\x90"])
    stream.frame({"time": 3.0, "poses": {"cob/base": [2.0, 1.0, 0, 0, 0, 0, 1]}})
    cookie = _cookie(ada)

    async def scenario():
        ws = _socket(f"/ws/jobs/{job.pk}/", cookie)
        await ws.connect()
        assert (await ws.receive_json_from(timeout=T))["type"] == "job"
        assert (await ws.receive_json_from(timeout=T))["url"] == f"/live/jobs/{job.pk}/scene/"
        catch_up = await ws.receive_json_from(timeout=T)
        assert catch_up["frames"][0]["catch_up"] is True
        assert catch_up["frames"][0]["poses"] == {"cob/base": [2.0, 1.0, 0, 0, 0, 0, 1]}
        await ws.disconnect()

    run(scenario)


def test_a_user_who_may_not_see_the_job_is_closed_with_4403_and_an_unknown_job_with_4404(users):
    ada, bob = users
    job = _private_job(ada)
    cookies = {"ada": _cookie(ada), "bob": _cookie(bob), None: None}

    async def closed_with(path: str, user) -> int:
        ws = _socket(path, cookies[user])
        connected, _ = await ws.connect()
        assert connected  # accepted, then closed with a code the page can read
        output = await ws.receive_output(timeout=T)
        assert output["type"] == "websocket.close"
        return output["code"]

    async def scenario():
        assert await closed_with(f"/ws/jobs/{job.pk}/", "bob") == CLOSE_FORBIDDEN
        assert await closed_with(f"/ws/jobs/{job.pk}/", None) == CLOSE_FORBIDDEN  # anonymous
        assert await closed_with(f"/ws/jobs/{job.pk + 1000}/", "ada") == CLOSE_NOT_FOUND
        assert await closed_with("/ws/jobs/not-a-number/", "ada") == CLOSE_NOT_FOUND
        assert await closed_with("/ws/elsewhere/", "ada") == CLOSE_NOT_FOUND

    run(scenario)


def test_garbage_on_a_socket_is_ignored_and_the_socket_keeps_working(users):
    ada, _ = users
    job = _private_job(ada)
    cookie = _cookie(ada)

    async def scenario():
        ws = _socket(f"/ws/jobs/{job.pk}/", cookie)
        await ws.connect()
        await ws.receive_json_from(timeout=T)
        for text in ("garbage{", '{"type": "websocket.disconnect"}', '{"type": "live.message"}', "[]", "x" * 100_000):
            await ws.send_to(text_data=text)
        await ws.send_to(bytes_data=b"\x00\xff" * 5000)
        assert await ws.receive_nothing(timeout=0.3)
        publish.job_changed(job.pk)
        assert (await ws.receive_json_from(timeout=T))["job"]["id"] == job.pk  # still listening
        await ws.disconnect()

    run(scenario)


def test_the_dashboard_gets_the_jobs_its_user_may_see_and_no_other(users):
    ada, bob = users
    ada_cookie, bob_cookie = _cookie(ada), _cookie(bob)

    async def scenario():
        ada_ws, bob_ws = _socket("/ws/jobs/", ada_cookie), _socket("/ws/jobs/", bob_cookie)
        for ws in (ada_ws, bob_ws):
            await ws.connect()
            assert (await ws.receive_json_from(timeout=T))["type"] == "hello"
        from channels.db import database_sync_to_async

        job = await database_sync_to_async(_private_job)(ada)  # created: published once it commits
        publish.job_changed(job.pk)
        message = await ada_ws.receive_json_from(timeout=T)
        assert message["type"] == "job" and message["job"]["id"] == job.pk
        assert message["job"]["url"] == f"/jobs/{job.pk}/"
        assert await bob_ws.receive_nothing(timeout=0.3)  # ada's private job is not bob's to see
        await ada_ws.disconnect()
        await bob_ws.disconnect()

    run(scenario)


def test_frames_queued_while_a_send_is_under_way_go_as_one_message_in_order():
    frame = {"type": "frame", "time": 0.0, "poses": {}}
    items = [
        ("job-1", {"type": "job", "id": 1}),
        ("job-1", dict(frame, time=0.1)),
        ("job-1", dict(frame, time=0.2)),
        ("job-2", dict(frame, time=5.0)),
        ("job-1", dict(frame, time=0.3)),
        ("jobs", {"type": "job", "id": 1}),
    ]
    batched = publish._batched(items)
    assert [(g, m["type"]) for g, m in batched] == [
        ("job-1", "job"),
        ("job-1", "frames"),
        ("job-2", "frames"),
        ("job-1", "frames"),
        ("jobs", "job"),
    ]
    assert [f["time"] for f in batched[1][1]["frames"]] == [0.1, 0.2]


def test_the_scene_is_fetched_over_http_by_those_who_may_see_the_job(users):
    """A real robot's scene is megabytes (its meshes), more than a websocket message may carry (daphne:
    1 MiB): the page fetches it from ``/live/jobs/<id>/scene/``, which answers who may see the job."""
    ada, bob = users
    job = _private_job(ada, status=Job.Status.RUNNING)
    big = [bytes([0x90]) * 700_000, b"\x81\xa4type\xa3set"]  # 1.4 MB of commands
    publish.LiveSimulation(job.pk, rate=10).scene(big)
    client = Client()
    client.force_login(ada)
    answer = client.get(f"/live/jobs/{job.pk}/scene/")
    assert answer.status_code == 200 and answer["Cache-Control"].startswith("max-age=0")
    import base64

    assert [base64.b64decode(c) for c in answer.json()["commands"]] == big
    client.force_login(bob)
    assert client.get(f"/live/jobs/{job.pk}/scene/").status_code == 404  # not his job
    assert Client().get(f"/live/jobs/{job.pk}/scene/").status_code == 404  # nor anyone's who is not signed in
    other = _private_job(ada)
    client.force_login(ada)
    assert client.get(f"/live/jobs/{other.pk}/scene/").status_code == 404  # no scene (not simulating)
    assert client.get("/live/jobs/999999/scene/").status_code == 404
