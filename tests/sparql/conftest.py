"""SPARQL tests run against the embedded pyoxigraph store (a fresh directory per test) and, for the tests
that take the ``backend`` fixture, also against a real Oxigraph server (``oxigraph serve`` from the
``oxigraph`` package) started on 127.0.0.1 for the session: the same tests, the same assertions."""

from __future__ import annotations

import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from rest_framework.authtoken.models import Token

from roboearth_web.sparql import services
from roboearth_web.sparql.store import EmbeddedStore


def _oxigraph_binary() -> str:
    beside = Path(sys.executable).with_name("oxigraph")
    found = str(beside) if beside.exists() else shutil.which("oxigraph")
    if not found:
        pytest.fail("the Oxigraph server is missing: pip install oxigraph (it ships the `oxigraph` command)")
    return found


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="session")
def oxigraph_server():
    """A real Oxigraph server, in memory, on a free port of 127.0.0.1; its query URL."""
    port = _free_port()
    process = subprocess.Popen(
        [_oxigraph_binary(), "serve", "--bind", f"127.0.0.1:{port}"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    url = f"http://127.0.0.1:{port}/query"
    deadline = time.monotonic() + 30
    while True:
        try:
            with urllib.request.urlopen(f"{url}?query=ASK%7B%7D", timeout=2) as response:  # noqa: S310
                response.read()
            break
        except OSError:
            if process.poll() is not None or time.monotonic() > deadline:
                process.kill()
                pytest.fail(f"oxigraph serve did not start: {process.stderr.read().decode()[-2000:]}")
            time.sleep(0.1)
    yield url
    process.terminate()
    try:
        process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()


@pytest.fixture(autouse=True)
def sparql_store_dir(settings, tmp_path):
    """Every test its own embedded store; closed afterwards."""
    settings.SPARQL_STORE_DIR = tmp_path / "sparql"
    settings.SPARQL_ENDPOINT = ""
    yield settings.SPARQL_STORE_DIR
    for key, store in list(services._STORES.items()):
        if isinstance(store, EmbeddedStore):
            store.close()
        services._STORES.pop(key, None)


@pytest.fixture(params=["embedded", "oxigraph-server"])
def backend(request, settings, sparql_store_dir):
    """The store the test runs against: the embedded one, or the Oxigraph server (emptied first)."""
    if request.param == "oxigraph-server":
        settings.SPARQL_ENDPOINT = request.getfixturevalue("oxigraph_server")
        services.get_store().clear()
    return request.param


@pytest.fixture
def token_for():
    def make(user) -> str:
        return Token.objects.get_or_create(user=user)[0].key

    return make
