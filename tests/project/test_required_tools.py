"""A missing Debian tool is the same clear failure in every test that needs it (never a skip)."""

from __future__ import annotations

import shutil

import pytest

from tests import tools


@pytest.mark.parametrize("name", ["sbcl", "chromium"])
def test_a_missing_tool_fails_the_test_saying_how_to_install_it(monkeypatch, name):
    monkeypatch.setattr(shutil, "which", lambda _name: None)
    with pytest.raises(pytest.fail.Exception) as info:
        tools.required_tool(name)
    assert str(info.value).startswith(f"this test needs {name}, which is not installed: apt-get install -y {name}")


def test_a_present_tool_is_its_path(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: f"/usr/bin/{name}")
    assert tools.required_tool("sbcl") == "/usr/bin/sbcl"
