"""The live tests' real ASGI server: daphne in a subprocess on a free port, on this run's test database.

A server in another process must see the test database, so an SQLite test database is a file here
(Django's default for SQLite tests is in memory); PostgreSQL (DATABASE_URL) is shared as it is."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path

import pytest
from django.conf import settings

REPO = Path(__file__).resolve().parents[2]

_db = settings.DATABASES["default"]
if _db["ENGINE"].endswith("sqlite3"):
    _test = _db.setdefault("TEST", {})
    if not _test.get("NAME") or ":memory:" in str(_test.get("NAME")) or "mode=memory" in str(_test.get("NAME")):
        import tempfile

        _test["NAME"] = str(Path(tempfile.mkdtemp(prefix="roboearth-live-db-")) / "test.sqlite3")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@dataclass
class Server:
    url: str
    host: str
    port: int
    process: subprocess.Popen
    log: Path

    def log_text(self) -> str:
        return self.log.read_text(errors="replace") if self.log.exists() else ""


def _database_url() -> str:
    from django.db import connection

    s = connection.settings_dict
    if connection.vendor == "sqlite":
        name = str(s["NAME"])
        assert ":memory:" not in name and "mode=memory" not in name, "the live server needs a file database"
        return f"sqlite:///{name}"
    user = s["USER"] or "postgres"
    password = f":{s['PASSWORD']}" if s.get("PASSWORD") else ""
    return f"postgres://{user}{password}@{s['HOST'] or '127.0.0.1'}:{s['PORT'] or 5432}/{s['NAME']}"


@pytest.fixture
def daphne_server(transactional_db, tmp_path):
    """A real daphne serving roboearth_web.asgi on 127.0.0.1:<free port>, on the test database."""
    port = free_port()
    log = tmp_path / "daphne.log"
    env = dict(
        os.environ,
        DATABASE_URL=_database_url(),
        DJANGO_SETTINGS_MODULE="tests.live.server_settings",
        PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""),
    )
    with log.open("wb") as out:
        process = subprocess.Popen(
            [sys.executable, "-m", "daphne", "-b", "127.0.0.1", "-p", str(port), "roboearth_web.asgi:application"],
            cwd=REPO,
            env=env,
            stdout=out,
            stderr=subprocess.STDOUT,
        )
    server = Server(f"http://127.0.0.1:{port}", "127.0.0.1", port, process, log)
    deadline = time.monotonic() + 60
    while True:
        if process.poll() is not None:
            raise RuntimeError(f"daphne exited with {process.returncode}:\n{server.log_text()}")
        try:
            with urllib.request.urlopen(server.url + "/jobs/", timeout=2) as answer:
                if answer.status == 200:
                    break
        except OSError:
            pass
        if time.monotonic() > deadline:
            process.kill()
            raise RuntimeError(f"daphne did not answer within 60 s:\n{server.log_text()}")
        time.sleep(0.2)
    yield server
    process.terminate()
    try:
        process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()
    assert "Traceback" not in server.log_text(), server.log_text()[-4000:]


@pytest.fixture
def session_cookie():
    """``session_cookie(user)``: the session cookie value of ``user`` logged in (for sockets and browsers)."""
    from django.test import Client

    def make(user) -> str:
        client = Client()
        client.force_login(user)
        return client.cookies[settings.SESSION_COOKIE_NAME].value

    return make


from tests.planning.conftest import owner, paper_documents  # noqa: E402, F401 - pytest fixtures


@pytest.fixture
def cob_plan_run(paper_documents, owner):  # noqa: F811 - the fixtures imported above
    """The paper's plan for the Care-O-bot, planned now (a stored plan run the owner may simulate)."""
    from roboearth_web.planning.services import plan_run_create
    from tests.paper import COB, KB, TASK, WORLD

    to_bed = {"toLocation": KB + "paper-world.owl#bed1-top"}
    run = plan_run_create(task_iri=TASK, robot_iri=COB, environment_iri=WORLD, params=to_bed, user=owner)
    assert run.executable and run.plans
    return run
