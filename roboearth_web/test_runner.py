"""``python manage.py test`` runs the project's pytest suite (pytest-django's documented recipe).

The suite is written for pytest (fixtures, markers, the real-worker phase), so Django's own runner
would find nothing; this runner hands labels and options to pytest in a child process with the test
settings and returns its failure status, so ``manage.py test`` fails exactly when pytest does.
Labels may be paths (``tests/shop``, ``tests/shop/test_shop_cli.py::test_x``) or dotted module names
(``tests.shop.test_shop_cli``).
"""

from __future__ import annotations

import os
import subprocess
import sys
from argparse import ArgumentParser
from pathlib import Path
from typing import Any

REPO_ROOT = Path(__file__).resolve().parents[1]


def pytest_label(label: str) -> str:
    """A Django-style dotted label as the path pytest expects; paths and node ids pass unchanged."""
    if "/" in label or "::" in label or label.endswith(".py") or (REPO_ROOT / label).exists():
        return label
    dotted = REPO_ROOT.joinpath(*label.split("."))
    if dotted.with_suffix(".py").is_file():
        return str(dotted.with_suffix(".py").relative_to(REPO_ROOT))
    if dotted.is_dir():
        return str(dotted.relative_to(REPO_ROOT))
    return label  # pytest names what it cannot find


class PytestTestRunner:
    """Runs pytest with the options ``manage.py test`` was given."""

    def __init__(
        self,
        verbosity: int = 1,
        failfast: bool = False,
        keepdb: bool = False,
        test_name_patterns: list[str] | None = None,
        parallel: int = 0,
        tags: list[str] | None = None,
        **kwargs: Any,
    ) -> None:
        self.verbosity = verbosity
        self.failfast = failfast
        self.keepdb = keepdb
        self.patterns = test_name_patterns or []
        self.parallel = parallel
        self.tags = tags or []

    @classmethod
    def add_arguments(cls, parser: ArgumentParser) -> None:
        parser.add_argument("--keepdb", action="store_true", help="keep the test database (pytest --reuse-db)")
        parser.add_argument("--failfast", action="store_true", help="stop at the first failure (pytest -x)")
        parser.add_argument(
            "-k", action="append", dest="test_name_patterns", help="only tests whose name matches (pytest -k)"
        )
        parser.add_argument(
            "--parallel", type=int, default=0, metavar="N", help="run on N processes (pytest-xdist -n N)"
        )
        parser.add_argument("--tag", action="append", dest="tags", help="only tests with this marker (pytest -m)")

    def pytest_args(self, test_labels: list[str]) -> list[str]:
        argv = []
        if self.verbosity == 0:
            argv.append("--quiet")
        elif self.verbosity >= 2:
            argv.append("-" + "v" * (self.verbosity - 1))
        if self.failfast:
            argv.append("--exitfirst")
        if self.keepdb:
            argv.append("--reuse-db")
        if self.parallel:
            argv += ["-n", str(self.parallel)]
        if self.patterns:
            argv += ["-k", " or ".join(f"({p})" for p in self.patterns)]
        if self.tags:
            argv += ["-m", " or ".join(self.tags)]
        return argv + [pytest_label(label) for label in test_labels]

    def run_tests(self, test_labels: list[str], **kwargs: Any) -> int:
        env = dict(os.environ, DJANGO_SETTINGS_MODULE="roboearth_web.settings.test")
        status = subprocess.call(
            [sys.executable, "-m", "pytest", *self.pytest_args(list(test_labels))], cwd=REPO_ROOT, env=env
        )
        # Django exits with status 1 when this is non-zero; 5 is pytest's "no tests collected"
        return status
