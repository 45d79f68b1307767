"""The Debian tools some tests drive (chromium for browser tests, sbcl to read CRAM plans). When one is
missing the test fails with the same message everywhere: no test skips itself because a tool is absent
(``./dev test`` installs both when it may)."""

from __future__ import annotations

import shutil

import pytest

PACKAGES = {"chromium": "chromium", "sbcl": "sbcl"}


def required_tool(name: str) -> str:
    """The path of ``name``, or a test failure that says how to install it."""
    path = shutil.which(name)
    if path is None:
        package = PACKAGES.get(name, name)
        pytest.fail(
            f"this test needs {name}, which is not installed: apt-get install -y {package} "
            "(./dev test installs it when run as root)",
            pytrace=False,
        )
    return path
