"""``python manage.py test`` runs the pytest suite and fails when a test fails."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from roboearth_web.test_runner import PytestTestRunner, pytest_label

REPO = Path(__file__).resolve().parents[2]


def manage_test(*args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "DJANGO_SETTINGS_MODULE" and not k.startswith("PYTEST_")}
    return subprocess.run(
        [sys.executable, "manage.py", "test", *args], cwd=REPO, env=env, capture_output=True, text=True, timeout=300
    )


def test_labels_and_options_reach_pytest():
    runner = PytestTestRunner(verbosity=2, failfast=True, test_name_patterns=["usage"], parallel=2, tags=["slow"])
    argv = runner.pytest_args(["tests.shop.test_shop_cli", "tests/owl", "tests/shop/test_shop_cli.py::test_x"])
    assert argv == [
        "-v", "--exitfirst", "-n", "2", "-k", "(usage)", "-m", "slow",
        "tests/shop/test_shop_cli.py", "tests/owl", "tests/shop/test_shop_cli.py::test_x",
    ]  # fmt: skip
    assert pytest_label("tests.shop") == "tests/shop"


def test_manage_py_test_runs_the_suite_and_passes(tmp_path):
    result = manage_test("tests.shop.test_shop_cli", "-k", "usage")
    assert result.returncode == 0, result.stdout + result.stderr
    assert " passed" in result.stdout and "deselected" in result.stdout


def test_manage_py_test_fails_when_a_test_fails(tmp_path):
    failing = tmp_path / "test_fails.py"
    failing.write_text("def test_arithmetic():\n    assert 1 + 1 == 3\n")
    result = manage_test(str(failing))
    assert result.returncode == 1, result.stdout + result.stderr
    assert "1 failed" in result.stdout
