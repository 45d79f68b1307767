"""Fixtures for the site-wide browser tests (issue 14): the paper's knowledge in the knowledge base, a
signed-in Chromium page on the live server, and where the screenshots go."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from site_browser import PASSWORD, open_page, sign_in

from roboearth_web.knowledge.corpus import fixture_files, fixture_kind
from roboearth_web.knowledge.services import document_import


@pytest.fixture
def ada(django_user_model):
    return django_user_model.objects.create_user("ada", password=PASSWORD)


@pytest.fixture
def paper_documents(ada) -> dict:
    """Every file of the paper's fixtures as a public document owned by ada, by slug."""
    docs = {}
    for path in fixture_files():
        result = document_import(owner=ada, source=path.read_bytes(), file_name=path.name, kind=fixture_kind(path))
        docs[result.document.slug] = result.document
    return docs


@pytest.fixture
def signed_in(chromium, live_server, ada):
    context, page = open_page(chromium)
    sign_in(page, live_server.url)
    yield page
    context.close()


@pytest.fixture(scope="session")
def screenshot_dir(tmp_path_factory) -> Path:
    """Where the 375 px screenshots are written (``SITE_SCREENSHOTS=DIR`` keeps them for people to look at)."""
    kept = os.environ.get("SITE_SCREENSHOTS")
    if kept:
        path = Path(kept)
        path.mkdir(parents=True, exist_ok=True)
        return path
    return tmp_path_factory.mktemp("screenshots")
