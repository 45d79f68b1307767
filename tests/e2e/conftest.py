"""The paper's knowledge for the end-to-end tests (the planning tests' fixtures)."""

from tests.planning.conftest import owner, paper_documents  # noqa: F401 - pytest fixtures
