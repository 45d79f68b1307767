"""Test-suite wiring shared by every area.

- ``corpus_dir``: the real material (``fixtures/corpus``, or ``$ROBOEARTH_SHARED/corpus``): ``owl/``, ``robots/``.
- Tests marked ``worker`` need Redis and a real Celery worker. Without ``REDIS_URL`` they are not run
  (deselected, and named at the end of the run); with ``CI=true`` a missing service is an error, never
  a silent skip.
- ``celery_worker``: a real ``celery worker`` process on Redis whose database is this run's test
  database, started here unless ``CELERY_EXTERNAL_WORKER`` says one is already running (``.ci/run``).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from roboearth_web.knowledge import corpus
from tests.tools import required_tool

REPO = Path(__file__).resolve().parent.parent
_NOT_RUN: list[str] = []


@pytest.fixture(scope="session")
def corpus_dir() -> Path:
    return corpus.corpus_dir()


def _in_ci() -> bool:
    return os.environ.get("CI", "").lower() in {"1", "true", "yes"}


def pytest_configure(config: pytest.Config) -> None:
    config.addinivalue_line("markers", "worker: needs Redis and a real Celery worker (run in CI)")
    if _in_ci():
        missing = []
        if not os.environ.get("DATABASE_URL", "").startswith(("postgres://", "postgresql://")):
            missing.append("DATABASE_URL (PostgreSQL)")
        if not os.environ.get("REDIS_URL"):
            missing.append("REDIS_URL")
        if missing:
            raise pytest.UsageError("CI=true but these are not configured: " + ", ".join(missing))


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if os.environ.get("REDIS_URL"):
        return
    keep, drop = [], []
    for item in items:
        (drop if item.get_closest_marker("worker") else keep).append(item)
    if drop:
        _NOT_RUN.extend(item.nodeid for item in drop)
        config.hook.pytest_deselected(items=drop)
        items[:] = keep


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:  # noqa: ARG001
    if _NOT_RUN:
        tr = terminalreporter
        tr.section("integration tests not run")
        tr.write_line(
            f"{len(_NOT_RUN)} test(s) need Redis and a real Celery worker and were NOT run "
            "(set REDIS_URL, and DATABASE_URL for PostgreSQL; CI runs them):"
        )
        for nodeid in _NOT_RUN:
            tr.write_line(f"  {nodeid}")
    if os.environ.get("DATABASE_URL", "").startswith(("postgres://", "postgresql://")):
        return
    terminalreporter.write_line("database: SQLite (set DATABASE_URL to run the suite on PostgreSQL, as CI does)")


# Debian's chromium through Playwright, never a downloaded browser; without the background-networking
# flags it floods the closed network with refused connections; swiftshader gives WebGL headless.
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]


@pytest.fixture(scope="module")
def chromium():
    """A headless Chromium browser for the module's tests."""
    from playwright.sync_api import sync_playwright

    # Playwright's sync API keeps an event loop running in this thread while it is open, and Django
    # refuses ORM calls (test setup and the database flush after each test) when it sees one.
    previous = os.environ.get("DJANGO_ALLOW_ASYNC_UNSAFE")
    os.environ["DJANGO_ALLOW_ASYNC_UNSAFE"] = "true"
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=required_tool("chromium"), args=CHROMIUM_ARGS)
            yield browser
            browser.close()
    finally:
        if previous is None:
            os.environ.pop("DJANGO_ALLOW_ASYNC_UNSAFE", None)
        else:
            os.environ["DJANGO_ALLOW_ASYNC_UNSAFE"] = previous


@pytest.fixture(scope="session")
def celery_worker(django_db_setup, django_db_blocker):  # noqa: ARG001
    """A real Celery worker process consuming this run's queue, on this run's test database."""
    from django.db import connection

    from roboearth_web.celery import app

    if not os.environ.get("REDIS_URL"):
        raise RuntimeError("celery_worker needs REDIS_URL")
    proc = None
    if not os.environ.get("CELERY_EXTERNAL_WORKER"):
        s = connection.settings_dict
        if connection.vendor != "postgresql":
            raise RuntimeError("a separate worker process needs a server database (DATABASE_URL=postgres://...)")
        db_url = f"postgres://{s['USER'] or 'postgres'}@{s['HOST'] or '127.0.0.1'}:{s['PORT'] or 5432}/{s['NAME']}"
        env = dict(os.environ, DATABASE_URL=db_url, DJANGO_SETTINGS_MODULE="roboearth_web.settings.base")
        celery = shutil.which("celery", path=str(Path(sys.executable).parent)) or "celery"
        proc = subprocess.Popen(
            [
                celery,
                "-A",
                "roboearth_web",
                "worker",
                "--pool=solo",
                "--concurrency=1",
                "--without-gossip",
                "--without-mingle",
                "-Q",
                app.conf.task_default_queue,
                "-n",
                f"pytest-{os.getpid()}@%h",
                "--loglevel=WARNING",
            ],
            cwd=REPO,
            env=env,
        )
    deadline = time.monotonic() + 60
    while True:
        replies = app.control.ping(timeout=1.0)
        if replies:
            break
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"the Celery worker exited with status {proc.returncode} before answering")
        if time.monotonic() > deadline:
            raise RuntimeError("no Celery worker answered a ping within 60 s")
    yield replies
    if proc is not None:
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
