"""The editor's small JavaScript in a real browser (Debian's Chromium through Playwright): after a
parse error the caret lands on the line the error names, and long entity lists filter as one types."""

from __future__ import annotations

import pytest
from django.contrib.auth.models import User
from pages_sources import TEST_BOT_TTL

from roboearth_web.knowledge import services
from roboearth_web.knowledge.models import Document

pytestmark = [pytest.mark.browser, pytest.mark.django_db(transaction=True)]


@pytest.fixture
def browser_page(chromium, live_server, django_user_model):
    """A signed-in page on the live server, with the small test robot in the knowledge base."""
    user = django_user_model.objects.create_user("ada", password="pw-ada-123")
    services.document_create(
        owner=user, kind="robot", slug="test-bot", title="Test bot", source=TEST_BOT_TTL, format="turtle"
    )
    context = chromium.new_context()
    page = context.new_page()
    page.goto(f"{live_server.url}/accounts/login/")
    page.fill("#id_username", "ada")
    page.fill("#id_password", "pw-ada-123")
    page.click("form.stacked button.primary")
    page.wait_for_load_state("load")
    yield page
    context.close()


def test_parse_error_puts_the_caret_on_the_named_line(browser_page, live_server):
    page = browser_page
    page.goto(f"{live_server.url}/documents/test-bot/edit/")
    broken = TEST_BOT_TTL.replace('rdfs:label "test bot one" .', 'rdfs:label "test bot one" ;\n    bot:weight 12 kg .')
    page.fill("#id_source", broken)
    page.fill("#id_message", "add the weight")
    page.click("#edit-form button.primary")
    page.wait_for_load_state("load")
    error_line = int(page.get_attribute("#parse-error", "data-line"))
    assert error_line == broken.splitlines().index("    bot:weight 12 kg .") + 1
    assert page.input_value("#id_source") == broken
    caret_line = page.evaluate("""() => {
        const editor = document.querySelector('#id_source');
        return document.activeElement === editor ? editor.value.slice(0, editor.selectionStart).split('\\n').length : 0;
    }""")
    assert caret_line == error_line


def test_entity_list_filters_as_one_types(browser_page, live_server):
    page = browser_page
    many = TEST_BOT_TTL + "".join(f"bot:Part{i} a owl:Class .\n" for i in range(20))  # 21 classes: filterable
    services.revision_create(
        document=Document.objects.get(slug="test-bot"),
        author=User.objects.get(username="ada"),
        source=many,
        format="turtle",
        message="parts",
        base_revision_number=1,
    )
    page.goto(f"{live_server.url}/documents/test-bot/")
    page.fill("input[data-filter-list='#classes-list']", "part1")
    visible = page.locator("#classes-list > li:visible")
    names = sorted(visible.locator(".iri").all_inner_texts())
    assert names == ["Part1"] + [f"Part1{i}" for i in range(10)]
