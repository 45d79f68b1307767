"""The paper's experiment as knowledge-base documents, shared by the planning tests."""
from pathlib import Path

import pytest
from django.contrib.auth import get_user_model

from roboearth_web.knowledge.management.commands.load_demo import fixture_kind
from roboearth_web.knowledge.services import document_import

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def owner():
    return get_user_model().objects.create_user("researcher", password="pw-researcher-1")


@pytest.fixture
def paper_documents(owner) -> dict:
    """Every file under fixtures/ imported as a document owned by ``owner`` (kinds from the
    folders), by slug."""
    docs = {}
    for path in sorted((REPO / "fixtures").rglob("*.owl")):
        result = document_import(owner=owner, source=path.read_bytes(), file_name=path.name, kind=fixture_kind(path))
        docs[result.document.slug] = result.document
    return docs
