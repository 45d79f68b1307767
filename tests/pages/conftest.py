"""Fixtures for the browser-page tests: real corpus files (located by the suite's ``corpus_dir``
fixture) and accounts."""

from __future__ import annotations

from pathlib import Path

import pytest
from pages_sources import KNOWROB, TEST_BOT_TTL


@pytest.fixture(scope="session")
def vendored_js():
    """The code editor's JavaScript packages in static/vendor/ (tools/vendor_js.py, a no-op when they
    are up to date; the registry is reachable where tests run). A failed download or integrity check
    fails the test with the script's message."""
    import importlib.util
    import sys

    script = Path(__file__).resolve().parents[2] / "tools" / "vendor_js.py"
    spec = importlib.util.spec_from_file_location("vendor_js", script)
    vendor_js = sys.modules.setdefault("vendor_js", importlib.util.module_from_spec(spec))
    spec.loader.exec_module(vendor_js)
    try:
        vendor_js.vendor(vendor_js.load_packages())
    except vendor_js.VendorError as error:
        pytest.fail(f"static/vendor/ is incomplete ({error}); run: python tools/vendor_js.py", pytrace=False)


@pytest.fixture(scope="session")
def corpus_path(corpus_dir):
    def path(name: str) -> Path:
        found = corpus_dir / "owl" / name
        if not found.is_file():
            raise FileNotFoundError(f"{found} is missing from the corpus")
        return found

    return path


@pytest.fixture(scope="session")
def knowrob_source(corpus_path) -> str:
    return corpus_path(KNOWROB).read_text(encoding="utf-8")


@pytest.fixture
def owner(django_user_model):
    return django_user_model.objects.create_user("ada", password="pw-ada-123")


@pytest.fixture
def editor(django_user_model):
    return django_user_model.objects.create_user("grace", password="pw-grace-123")


@pytest.fixture
def stranger(django_user_model):
    return django_user_model.objects.create_user("mallory", password="pw-mallory-123")


@pytest.fixture
def test_bot(db, owner):
    """A small SRDL-style robot in Turtle with one blank-node restriction and two imports."""
    from roboearth_web.knowledge import services

    return services.document_create(
        owner=owner,
        kind="robot",
        slug="test-bot",
        title="Test bot",
        source=TEST_BOT_TTL,
        format="turtle",
        message="First description",
    )
