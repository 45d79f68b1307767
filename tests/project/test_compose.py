"""docker-compose.yml, the Dockerfile and .dockerignore, checked by structure (no Docker engine runs
on the CI machine): one image for web and worker, nothing mounted from outside the repository, a secret
that is never a default, cookie security by setting, healthchecks, and no local state in the image."""

from __future__ import annotations

import fnmatch
from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def compose() -> dict:
    return yaml.safe_load((REPO / "docker-compose.yml").read_text())


def test_web_and_worker_run_one_image_built_once(compose):
    web, worker = compose["services"]["web"], compose["services"]["worker"]
    assert web["image"] == worker["image"]
    assert "build" in web and "build" not in worker
    assert worker.get("pull_policy") == "never"
    assert (REPO / web["build"] / "Dockerfile").is_file()


def test_nothing_is_mounted_from_outside_the_repository(compose):
    named = set(compose.get("volumes") or {})
    for name, service in compose["services"].items():
        for volume in service.get("volumes", []):
            source = volume.split(":", 1)[0]
            assert source in named, f"{name} mounts {source!r}, which is not a named volume"


def test_the_secret_is_never_a_default_and_cookies_follow_a_setting(compose):
    for name in ("web", "worker"):
        env = compose["services"][name]["environment"]
        assert "DJANGO_SECRET_KEY" not in env, f"{name} has a fixed secret key"
        assert env["DJANGO_SECRET_KEY_FILE"].startswith("/run/roboearth/")
        assert env["DJANGO_SETTINGS_MODULE"] == "roboearth_web.settings.production"
        assert env["DJANGO_SECURE_COOKIES"] in ("0", "1")
    assert "DJANGO_SECRET_KEY_FILE" in compose["services"]["web"]["command"]


def test_every_service_has_a_healthcheck_and_waits_for_what_it_needs(compose):
    services = compose["services"]
    for name, service in services.items():
        assert service.get("healthcheck", {}).get("test"), f"{name} has no healthcheck"
    for name, service in services.items():
        for needed, condition in (service.get("depends_on") or {}).items():
            assert needed in services
            assert condition["condition"] == "service_healthy", f"{name} does not wait for {needed} to be healthy"


def test_the_image_ships_no_local_state():
    patterns = [
        line.strip() for line in (REPO / ".dockerignore").read_text().splitlines() if line.strip() and line[0] != "#"
    ]

    def ignored(path: str) -> bool:
        return any(fnmatch.fnmatch(path, p) or path.split("/")[0] == p for p in patterns)

    for local_state in (".venv", "db.sqlite3", ".git", "roboearth_web/__pycache__/x.pyc", ".env"):
        assert ignored(local_state), local_state
    for shipped in ("manage.py", "fixtures/corpus/owl", "requirements.lock", "roboearth_web/settings/base.py"):
        assert not ignored(shipped), shipped
    dockerfile = (REPO / "Dockerfile").read_text()
    assert "--require-hashes -r requirements.lock" in dockerfile


def test_production_settings_refuse_to_start_without_a_secret(tmp_path):
    import os
    import subprocess
    import sys

    def start(**env):
        base = {k: v for k, v in os.environ.items() if not k.startswith("DJANGO_")}
        code = "import django; django.setup()"
        return subprocess.run(
            [sys.executable, "-c", code],
            cwd=REPO,
            env=base | {"DJANGO_SETTINGS_MODULE": "roboearth_web.settings.production"} | env,
            capture_output=True,
            text=True,
        )

    refused = start()
    assert refused.returncode != 0 and "production needs DJANGO_SECRET_KEY" in refused.stderr
    key = tmp_path / "secret_key"
    key.write_text("k" * 50)
    assert start(DJANGO_SECRET_KEY_FILE=str(key)).returncode == 0
    key.write_text("short")
    assert "at least 32 characters" in start(DJANGO_SECRET_KEY_FILE=str(key)).stderr
