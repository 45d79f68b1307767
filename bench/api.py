"""Plan-request-to-result over the REST API: POST /api/plans/ (the paper's Care-O-bot request), follow
the job until it succeeds, GET the plan run and its CPL; p50 / p95 over N requests after the first.

    .venv/bin/python bench/api.py [--requests N] [--verify] [--live N]

Embedded default: a scratch SQLite database and the in-process worker (the job runs inside the POST,
as `./dev serve` runs it), requests through Django's test client (no sockets), so the figure is the
site's own work: token check, the one plan-request check, the job lifecycle, the deliberation pipeline
(its compiled domain cached per set of revisions after the first request) and three reads.

Live frames (``--live N``, default 3 simulations): a real ASGI server (daphne, a subprocess on the same
scratch database, jobs in its threads and the in-memory channel layer: the embedded default); each
simulation of the paper's Care-O-bot plan is requested over the API and followed on its websocket
(roboearth_web/live/wsclient.py): frames per simulated second, and how far behind the worker each frame
arrives (its ``sent`` wall-clock stamp to its arrival), p50 / p95 / max. Targets: >= 10 frames per
simulated second, <= 0.5 s behind.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from machine import describe  # bench/machine.py, beside this script

REPO = Path(__file__).resolve().parent.parent
KB = "http://roboearth-deliberation.org/kb/"
REQUEST = {
    "task": KB + "transport-drink.owl#TransportADrink",
    "robot": KB + "cob3-4.owl#cob3-4-robot1",
    "environment": KB + "paper-world.owl#paper-world-map",
    "params": {"toLocation": KB + "paper-world.owl#bed1-top"},
}


def _setup(database: Path):
    sys.path.insert(0, str(REPO))
    os.environ["DATABASE_URL"] = f"sqlite:///{database}"
    os.environ.pop("REDIS_URL", None)
    os.environ["DJANGO_SETTINGS_MODULE"] = "roboearth_web.settings.test"
    import django

    django.setup()
    from django.contrib.auth import get_user_model
    from django.core.management import call_command

    from roboearth_web.api.services import robot_token_create
    from roboearth_web.knowledge.corpus import fixture_files, fixture_kind
    from roboearth_web.knowledge.services import document_import

    call_command("migrate", verbosity=0)
    user = get_user_model().objects.create_user("bench", password="bench-password-1")
    for path in fixture_files():
        document_import(owner=user, source=path.read_bytes(), file_name=path.name, kind=fixture_kind(path))
    return robot_token_create(user=user, name="bench")[1]


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def live_frames(database: Path, token: str, plan_run: int, runs: int) -> None:
    """Frames per simulated second and frame latency through a real daphne and its websocket."""
    import json
    import subprocess
    import urllib.request

    from django.conf import settings
    from django.contrib.auth import get_user_model
    from django.test import Client

    from roboearth_web.live.wsclient import WebSocket

    client = Client()
    client.force_login(get_user_model().objects.get(username="bench"))
    cookie = f"{settings.SESSION_COOKIE_NAME}={client.cookies[settings.SESSION_COOKIE_NAME].value}"
    port = _free_port()
    env = dict(
        os.environ,
        DATABASE_URL=f"sqlite:///{database}",
        DJANGO_SETTINGS_MODULE="roboearth_web.settings.test",
        JOBS_IN_PROCESS_THREADS="1",
    )
    env.pop("REDIS_URL", None)
    server = subprocess.Popen(
        [sys.executable, "-m", "daphne", "-b", "127.0.0.1", "-p", str(port), "roboearth_web.asgi:application"],
        cwd=REPO,
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                urllib.request.urlopen(base + "/jobs/", timeout=2).close()
                break
            except OSError:
                if server.poll() is not None or time.monotonic() > deadline:
                    raise SystemExit("daphne did not start") from None
                time.sleep(0.2)
        rates, latencies, walls = [], [], []
        for _ in range(runs):
            request = urllib.request.Request(
                f"{base}/api/plans/{plan_run}/simulations/",
                data=b"{}",
                method="POST",
                headers={"Authorization": f"Token {token}", "Content-Type": "application/json"},
            )
            with urllib.request.urlopen(request, timeout=30) as answer:
                job = json.loads(answer.read())
            frames = []
            started = time.monotonic()
            with WebSocket.connect(f"ws://127.0.0.1:{port}/ws/jobs/{job['id']}/", cookie=cookie) as ws:
                while True:
                    message = ws.receive_json(timeout=120)
                    arrived = time.time()
                    if message["type"] == "frames":
                        frames += [(f["time"], arrived - f["sent"]) for f in message["frames"] if "sent" in f]
                    if message["type"] == "job" and message["job"]["finished"]:
                        if message["job"]["status"] != "succeeded":
                            raise SystemExit(f"simulation job {job['id']}: {message['job']['error']}")
                        break
            walls.append(time.monotonic() - started)
            times = [t for t, _ in frames]
            rates.append((len(frames) - 1) / (times[-1] - times[0]))
            latencies += [max(0.0, lag) for _, lag in frames]
        latencies.sort()
        pct = lambda q: latencies[min(len(latencies) - 1, round(q * (len(latencies) - 1)))]  # noqa: E731
        what = f"{runs} simulations, {len(latencies)} frames"
        print(f"live frames (daphne + websocket, in-memory channel layer, {what}):")
        print(f"  {min(rates):.1f} frames per simulated second (lowest run); target >= 10")
        print(
            f"  behind the simulation: p50 {pct(0.5) * 1000:.0f} ms, p95 {pct(0.95) * 1000:.0f} ms, "
            f"max {latencies[-1] * 1000:.0f} ms; target <= 500 ms"
        )
        print(f"  (each simulation took {statistics.median(walls):.1f} s of wall clock, median)")
    finally:
        server.terminate()
        server.wait(timeout=20)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=30)
    parser.add_argument("--verify", action="store_true", help="plan and verify (simulate in the same job)")
    parser.add_argument("--live", type=int, default=3, help="simulations followed live over a websocket (0: none)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="roboearth-bench-api-") as scratch:
        token = _setup(Path(scratch) / "bench.sqlite3")
        from django.conf import settings
        from rest_framework.test import APIClient

        settings.REST_FRAMEWORK["DEFAULT_THROTTLE_RATES"]["writes"] = "100000/minute"
        client = APIClient()
        client.credentials(HTTP_AUTHORIZATION=f"Token {token}")
        times = []
        for _ in range(args.requests + 1):
            start = time.perf_counter()
            answer = client.post("/api/plans/", REQUEST | {"verify": args.verify}, format="json")
            if answer.status_code != 202:
                raise SystemExit(f"POST /api/plans/ answered {answer.status_code}: {answer.content[:300]!r}")
            job = client.get(answer["Location"]).json()
            while job["status"] not in ("succeeded", "failed", "cancelled"):
                time.sleep(0.01)
                job = client.get(answer["Location"]).json()
            if job["status"] != "succeeded":
                raise SystemExit(f"job {job['id']} {job['status']}: {job['error']}")
            plan = client.get(job["links"]["plan"]).json()
            cpl = client.get(plan["links"]["cpl"])
            if cpl.status_code != 200:
                raise SystemExit(f"plan run {plan['id']} has no CPL: executable={plan['executable']}")
            times.append(time.perf_counter() - start)
        first, warm = times[0], sorted(times[1:])
        p95 = warm[min(len(warm) - 1, round(0.95 * (len(warm) - 1)))]
        print(describe("SQLite, in-process worker (embedded default), Django test client"))
        what = "plan and verify" if args.verify else "plan"
        print(f"plan request -> result over the API ({what}, the paper's Care-O-bot request, {len(warm)} requests):")
        p50 = statistics.median(warm)
        print(f"  first {first * 1000:.0f} ms; warm p50 {p50 * 1000:.0f} ms, p95 {p95 * 1000:.0f} ms")
        if args.live:
            live_frames(Path(scratch) / "bench.sqlite3", token, plan["id"], args.live)
    return 0


if __name__ == "__main__":
    sys.exit(main())
