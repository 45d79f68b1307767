"""A real ASGI server (daphne in a subprocess, on the test database) and a websocket client: a simulation
job submitted over the API answers 202 at once, runs in the server's threads (the embedded default) and
streams its scene and frames, at least ten per simulated second, to a socket of a user who may see it;
others are closed with a code; garbage on a socket is ignored, and the server logs no error."""

from __future__ import annotations

import json
import urllib.request

import pytest

from roboearth_web.live.consumers import CLOSE_FORBIDDEN, CLOSE_NOT_FOUND
from roboearth_web.live.wsclient import WebSocket, WebSocketClosed

pytestmark = pytest.mark.django_db(transaction=True)
ROBOT_BASE = "cob3-4/base_link"


def api_post(server, path: str, token: str, body: dict) -> tuple[int, dict, dict]:
    request = urllib.request.Request(
        server.url + path,
        data=json.dumps(body).encode(),
        method="POST",
        headers={"Authorization": f"Token {token}", "Content-Type": "application/json", "Accept": "application/json"},
    )
    with urllib.request.urlopen(request, timeout=30) as answer:
        return answer.status, dict(answer.headers), json.loads(answer.read())


def follow(ws: WebSocket, *, timeout: float = 120.0) -> list[dict]:
    """Every message until the job's page is told the job finished."""
    messages = []
    while True:
        message = ws.receive_json(timeout=timeout)
        messages.append(message)
        if message["type"] == "job" and message["job"]["finished"]:
            return messages


def test_a_simulation_job_streams_its_scene_and_ten_frames_per_simulated_second(
    daphne_server, cob_plan_run, owner, session_cookie, django_user_model
):
    from roboearth_web.api.services import robot_token_create

    _, token = robot_token_create(user=owner, name="live test")
    status, headers, job = api_post(daphne_server, f"/api/plans/{cob_plan_run.pk}/simulations/", token, {})
    assert status == 202 and job["status"] in ("queued", "running")  # answered before the job is done
    with WebSocket.connect(
        f"ws://{daphne_server.host}:{daphne_server.port}/ws/jobs/{job['id']}/",
        cookie=f"sessionid={session_cookie(owner)}",
    ) as ws:
        ws.send_text("garbage{")  # ignored
        ws.send_bytes(b"\x00" * 10_000)
        messages = follow(ws)
    assert messages[0]["type"] == "job" and messages[0]["job"]["id"] == job["id"]
    kinds = [m["type"] for m in messages]
    assert "scene" in kinds and kinds.index("scene") < kinds.index("frames")
    told = messages[kinds.index("scene")]
    assert told["url"] == f"/live/jobs/{job['id']}/scene/"
    fetch = urllib.request.Request(
        daphne_server.url + told["url"], headers={"Cookie": f"sessionid={session_cookie(owner)}"}
    )
    with urllib.request.urlopen(fetch, timeout=30) as answer:  # the scene itself comes over HTTP
        scene = json.loads(answer.read())["commands"]
    assert len(scene) == told["commands"] > 20  # every shape of the paper's world and the robot

    frames = [f for m in messages if m["type"] == "frames" for f in m["frames"] if not f.get("catch_up")]
    times = [f["time"] for f in frames]
    assert times == sorted(times) and len(frames) > 100
    rate = (len(frames) - 1) / (times[-1] - times[0])
    assert rate >= 10, f"{rate:.1f} frames per simulated second"
    assert any(ROBOT_BASE in f["poses"] for f in frames)  # the robot moved in the frames
    # the door's state and the grippers' contacts come with the frames (the live viewer shows them)
    states = {state[0] for f in frames for state in f.get("doors", {}).values()}
    assert {"closed", "opening"} <= states, states
    assert any(f.get("contacts") for f in frames) and not frames[0].get("contacts")

    done = messages[-1]["job"]
    assert done["status"] == "succeeded", done["error"]
    assert done["replay"].startswith("/plan/simulations/") and done["replay"].endswith("/replay.html")
    assert {"simulated time (s)", "success"} <= {label for label, _ in done["result_rows"]}
    assert done["subjects"][1] == {"role": "robot", "name": "cob3-4-robot1", "iri": cob_plan_run.robot_iri}

    # who may not see a job, or asks for one that does not exist, is closed with a code
    from roboearth_web.jobs.models import Job

    private = Job.objects.create(kind="owl.validate", created_by=owner)  # on no document: its creator's
    stranger = django_user_model.objects.create_user("eve", password="pw-eve-123")
    base = f"ws://{daphne_server.host}:{daphne_server.port}"
    for path, cookie, code in [
        (f"/ws/jobs/{private.pk}/", f"sessionid={session_cookie(stranger)}", CLOSE_FORBIDDEN),
        (f"/ws/jobs/{private.pk}/", "", CLOSE_FORBIDDEN),
        ("/ws/jobs/999999/", f"sessionid={session_cookie(owner)}", CLOSE_NOT_FOUND),
        ("/ws/nothing-here/", "", CLOSE_NOT_FOUND),
    ]:
        with WebSocket.connect(base + path, cookie=cookie) as ws, pytest.raises(WebSocketClosed) as closed:
            ws.receive(timeout=10)
        assert closed.value.code == code, path
    # a socket from another site's page is refused at the handshake (no cross-site listening)
    with pytest.raises(ConnectionError, match="403"):
        WebSocket.connect(base + "/ws/jobs/", origin="http://evil.example")
