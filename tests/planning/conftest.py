"""The paper's experiment as knowledge-base documents, shared by the planning tests."""

import pytest
from django.contrib.auth import get_user_model

from roboearth_web.knowledge.corpus import fixture_files, fixture_kind
from roboearth_web.knowledge.services import document_import


@pytest.fixture
def owner():
    return get_user_model().objects.create_user("researcher", password="pw-researcher-1")


@pytest.fixture
def paper_documents(owner) -> dict:
    """Every file of the paper's fixtures imported as a document owned by ``owner`` (kinds from the
    folders), by slug."""
    docs = {}
    for path in fixture_files():
        result = document_import(owner=owner, source=path.read_bytes(), file_name=path.name, kind=fixture_kind(path))
        docs[result.document.slug] = result.document
    return docs
