"""The source editor in a real browser (Debian's Chromium through Playwright): CodeMirror 6 (vendored by
tools/vendor_js.py, loaded through the page's import map) with line numbers and RDF/XML or Turtle
highlighting; a parse error's "Show line N" puts the cursor on that line and scrolls it into view; a
text typed into CodeMirror is what the form saves; without JavaScript the plain textarea still works.
Long entity lists filter as one types."""

from __future__ import annotations

import pytest
from django.contrib.auth.models import User
from pages_sources import TEST_BOT_TTL
from playwright.sync_api import TimeoutError as PlaywrightTimeout

from roboearth_web.knowledge import services
from roboearth_web.knowledge.models import Document

pytestmark = [pytest.mark.browser, pytest.mark.django_db(transaction=True), pytest.mark.usefixtures("vendored_js")]

TEST_MAP_XML = """<?xml version="1.0"?>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#"
         xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#"
         xmlns:owl="http://www.w3.org/2002/07/owl#">
  <owl:Ontology rdf:about="http://example.org/kb/xml-doc.owl"/>
  <owl:Class rdf:about="http://example.org/kb/xml-doc.owl#Cup">
    <rdfs:label>cup</rdfs:label>
  </owl:Class>
</rdf:RDF>
"""


def _sign_in(chromium, live_server, **context_options):
    context = chromium.new_context(**context_options)
    page = context.new_page()
    page.console_errors = []
    page.on("console", lambda message: page.console_errors.append(message.text) if message.type == "error" else None)
    page.on("pageerror", lambda error: page.console_errors.append(str(error)))
    page.goto(f"{live_server.url}/accounts/login/")
    page.fill("#id_username", "ada")
    page.fill("#id_password", "pw-ada-123")
    page.click("form.stacked button.primary")
    page.wait_for_load_state("load")
    return context, page


@pytest.fixture
def ada(django_user_model):
    """Ada, owner of the small test robot (Turtle)."""
    user = django_user_model.objects.create_user("ada", password="pw-ada-123")
    services.document_create(
        owner=user, kind="robot", slug="test-bot", title="Test bot", source=TEST_BOT_TTL, format="turtle"
    )
    return user


@pytest.fixture
def browser_page(chromium, live_server, ada):
    """A signed-in page on the live server, with the small test robot in the knowledge base."""
    context, page = _sign_in(chromium, live_server, viewport={"width": 1200, "height": 900})
    yield page
    context.close()


def _editor(page):
    try:
        page.wait_for_selector(".cm-editor .cm-content", timeout=10000)
    except PlaywrightTimeout:
        pytest.fail(f"CodeMirror did not start; the page's errors: {page.console_errors}")
    return page.locator(".cm-editor")


PASTE = """(text) => {
    const data = new DataTransfer();
    data.setData("text/plain", text);
    const event = new ClipboardEvent("paste", {clipboardData: data, bubbles: true, cancelable: true});
    document.querySelector(".cm-editor .cm-content").dispatchEvent(event);
}"""


def _paste(page, text: str) -> None:
    """Paste ``text`` at the cursor, as a user would (CodeMirror handles the paste event itself)."""
    page.evaluate(PASTE, text)


def _replace_text(page, text: str) -> None:
    """Paste ``text`` into the CodeMirror editor in place of what it holds."""
    page.click(".cm-editor .cm-content")
    page.keyboard.press("Control+a")
    _paste(page, text)


def _cursor_line(page) -> int:
    """The line number the gutter marks as the cursor's (0 when the editor does not have the focus)."""
    return page.evaluate("""() => {
        const editor = document.querySelector('.cm-editor');
        if (!editor.contains(document.activeElement)) return 0;
        const marked = editor.querySelector('.cm-lineNumbers .cm-activeLineGutter');
        return marked ? parseInt(marked.textContent, 10) : 0;
    }""")


def _cursor_line_in_view(page) -> bool:
    """Whether the cursor's line is drawn inside the editor's visible (scrolled) area."""
    return page.evaluate("""() => {
        const line = document.querySelector('.cm-editor .cm-activeLine');
        const scroller = document.querySelector('.cm-editor .cm-scroller');
        if (!line) return false;
        const a = line.getBoundingClientRect(), b = scroller.getBoundingClientRect();
        return a.top >= b.top && a.bottom <= b.bottom;
    }""")


def test_the_edit_page_has_codemirror_with_line_numbers_and_turtle_highlighting(browser_page, live_server):
    page = browser_page
    page.goto(f"{live_server.url}/documents/test-bot/edit/")
    editor = _editor(page)
    assert page.locator("#id_source").is_hidden()  # still in the form, CodeMirror in front of it
    numbers = editor.locator(".cm-lineNumbers .cm-gutterElement:visible").all_inner_texts()
    lines = TEST_BOT_TTL.count("\n") + 1  # the empty line after the last newline is numbered too
    assert [int(n) for n in numbers if n.strip()] == list(range(1, lines + 1))
    assert editor.locator(".cm-content .cm-line").first.inner_text() == TEST_BOT_TTL.splitlines()[0]
    # the legacy Turtle mode's tokens: directives and "a" are meta, IRIs atoms, literals strings
    meta = editor.locator(".cm-content span.tok-meta").all_inner_texts()
    assert "@prefix" in meta and "a" in meta
    assert "<http://example.org/kb/test-bot.owl>" in editor.locator(".cm-content span.tok-atom").all_inner_texts()
    assert '"test bot one"' in editor.locator(".cm-content span.tok-string").all_inner_texts()
    assert page.console_errors == []


def test_rdf_xml_is_highlighted_as_xml(browser_page, live_server, ada):
    services.document_create(
        owner=ada, kind="ontology", slug="xml-doc", title="XML doc", source=TEST_MAP_XML, format="xml"
    )
    page = browser_page
    page.goto(f"{live_server.url}/documents/xml-doc/edit/")
    editor = _editor(page)
    tags = editor.locator(".cm-content span.tok-typeName").all_inner_texts()
    assert "rdf:RDF" in tags and "owl:Class" in tags
    assert "rdfs:label" in tags
    assert page.console_errors == []


def test_an_invalid_upload_shows_its_line_and_the_link_jumps_there(browser_page, live_server):
    page = browser_page
    page.goto(f"{live_server.url}/documents/new/")
    _editor(page)
    # long enough that the broken line is far below the editor's first screen
    filler = "".join(f"bot:Part{i} a owl:Class .\n" for i in range(150))
    broken = TEST_BOT_TTL + filler + "bot:Wheel a owl:Class ;\n    bot:weight 12 kg .\n"
    page.select_option("#id_kind", "robot")
    page.select_option("#id_format", "turtle")
    page.fill("#id_title", "Broken bot")
    page.fill("#id_slug", "broken-bot")
    _replace_text(page, broken)
    assert page.console_errors == []
    page.click("#upload-form button.primary")
    page.wait_for_selector("#parse-error")
    error_line = int(page.get_attribute("#parse-error", "data-line"))
    assert error_line == broken.splitlines().index("    bot:weight 12 kg .") + 1
    _editor(page)
    # the text came back exactly as sent (into the hidden textarea and the editor)
    assert page.input_value("#id_source") == broken
    # on load the cursor is already on the error's line ...
    assert _cursor_line(page) == error_line and _cursor_line_in_view(page)
    # ... and after moving away (top of the text), the error's link brings it back
    page.keyboard.press("Control+Home")
    page.wait_for_function("() => document.querySelector('.cm-scroller').scrollTop === 0")
    assert _cursor_line(page) == 1
    page.click(f"#parse-error [data-goto-line='{error_line}']")
    assert _cursor_line(page) == error_line
    assert _cursor_line_in_view(page)
    assert not Document.objects.filter(slug="broken-bot").exists()


def test_an_edit_typed_into_codemirror_is_saved_as_a_revision(browser_page, live_server):
    page = browser_page
    page.goto(f"{live_server.url}/documents/test-bot/edit/")
    _editor(page)
    page.click(".cm-editor .cm-content")
    page.keyboard.press("Control+End")
    _paste(page, "bot:Gripper a owl:Class ;\n")
    page.keyboard.type('    rdfs:label "gripper" .')  # typed key by key, Enter included
    page.keyboard.press("Enter")
    page.fill("#id_message", "a gripper class")
    assert page.console_errors == []  # no CSP refusal while editing
    page.click("#edit-form button.primary")
    page.wait_for_url(f"{live_server.url}/documents/test-bot/")
    revision = Document.objects.get(slug="test-bot").current_revision
    assert revision.number == 2 and revision.message == "a gripper class"
    assert 'bot:Gripper a owl:Class ;\n    rdfs:label "gripper" .' in revision.source
    assert revision.source.startswith(TEST_BOT_TTL)


def test_without_javascript_the_plain_textarea_still_saves(chromium, live_server, ada):
    context, page = _sign_in(chromium, live_server, java_script_enabled=False)
    try:
        page.goto(f"{live_server.url}/documents/test-bot/edit/")
        assert page.locator(".cm-editor").count() == 0
        page.fill("#id_source", TEST_BOT_TTL + "bot:Arm a owl:Class .\n")
        page.fill("#id_message", "an arm class")
        page.click("#edit-form button.primary")
        page.wait_for_load_state("load")
        revision = Document.objects.get(slug="test-bot").current_revision
        assert revision.number == 2 and revision.source.endswith("bot:Arm a owl:Class .\n")
    finally:
        context.close()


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
