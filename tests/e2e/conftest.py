"""The paper's knowledge for the end-to-end tests (the planning tests' fixtures)."""

from tests.live.conftest import daphne_server  # noqa: F401, E402 - the real ASGI server fixture
from tests.planning.conftest import owner, paper_documents  # noqa: F401 - pytest fixtures
