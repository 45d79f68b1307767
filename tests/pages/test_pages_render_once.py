"""A revision is parsed once, and its page and other-format sources are rendered once: later requests
are served from Django's cache (speed is measured by bench/load.py; here the work is counted)."""

from __future__ import annotations

from collections import Counter

import pytest
from django.core.cache import cache
from django.urls import reverse
from pages_sources import KNOWROB

import planner.owl.cache as parse_cache
from roboearth_web.knowledge import selectors, services
from roboearth_web.pages import source_highlighting

pytestmark = pytest.mark.django_db


@pytest.fixture
def work(monkeypatch):
    """Counts of the expensive steps: parsing, summarising, colouring, serialising."""
    counts: Counter[str] = Counter()

    def counting(name, real):
        def wrapper(*args, **kwargs):
            counts[name] += 1
            return real(*args, **kwargs)

        return wrapper

    monkeypatch.setattr(parse_cache, "parse_rdf", counting("parse", parse_cache.parse_rdf))
    monkeypatch.setattr(selectors, "summarize", counting("summarize", selectors.summarize))
    monkeypatch.setattr(selectors, "serialize_graph", counting("serialize", selectors.serialize_graph))
    monkeypatch.setattr(source_highlighting, "_pygments_html", counting("colour", source_highlighting._pygments_html))
    cache.clear()
    parse_cache.clear_cache()
    return counts


def test_knowrob_is_parsed_once_and_its_page_and_turtle_rendered_once(client, owner, corpus_path, work):
    services.document_create(
        owner=owner, kind="ontology", slug="knowrob", title="KnowRob", source=corpus_path(KNOWROB).read_bytes()
    )
    assert work == {"parse": 1}  # validating the upload is the one parse
    page = reverse("pages:document-detail", args=["knowrob"])
    first = client.get(page)
    assert first.status_code == 200 and "PhysicalAction" in first.content.decode()
    assert work == {"parse": 1, "summarize": 1, "colour": 1}
    second = client.get(page)
    assert second.content == first.content
    assert work == {"parse": 1, "summarize": 1, "colour": 1}  # nothing derived again

    for url in (
        reverse("pages:document-download", args=["knowrob"]) + "?format=turtle",
        reverse("api:document-source", args=["knowrob"]) + "?format=turtle",
        reverse("api:revision-source", args=["knowrob", 1]) + "?format=turtle",
    ):
        response = client.get(url)
        assert response.status_code == 200 and response["Content-Type"].startswith("text/turtle")
        assert b"knowrob:PhysicalAction" in response.content or b"PhysicalAction" in response.content
    assert work["serialize"] == 1 and work["parse"] == 1


def test_a_new_revision_is_rendered_anew(client, owner, test_bot, work):
    page = reverse("pages:document-detail", args=["test-bot"])
    assert "test bot one" in client.get(page).content.decode()
    source = test_bot.current_revision.source.replace("test bot one", "test bot uno")
    services.revision_create(document=test_bot, author=owner, source=source, message="m", base_revision_number=1)
    shown = client.get(page).content.decode()
    assert "test bot uno" in shown and "test bot one" not in shown
    assert work["summarize"] == 2 and work["colour"] == 2
