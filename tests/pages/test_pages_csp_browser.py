"""The site's own pages pass its Content-Security-Policy in a real browser (Debian's Chromium through
Playwright): no inline script or style is refused on the main pages, a plan run and the API docs, and
the pages still work (their scripts come from static files)."""

from __future__ import annotations

import pytest
from pages_sources import TEST_BOT_TTL

from roboearth_web.knowledge import services
from roboearth_web.knowledge.corpus import fixture_files, fixture_kind
from tests.paper import KB

pytestmark = [pytest.mark.browser, pytest.mark.django_db(transaction=True), pytest.mark.usefixtures("vendored_js")]

WATCH_CSP = """
window.__cspViolations = [];
document.addEventListener("securitypolicyviolation", (e) => {
  const where = `${e.sourceFile}:${e.lineNumber}`;
  window.__cspViolations.push(`${e.violatedDirective} blocked ${e.blockedURI || "inline"} at ${where}`);
});
"""


@pytest.fixture
def site(chromium, live_server, django_user_model):
    """A signed-in browser page on the live server with the paper's knowledge and a small robot; every
    console error and CSP violation it sees is collected."""
    user = django_user_model.objects.create_user("ada", password="pw-ada-123")
    for path in fixture_files():
        services.document_import(owner=user, source=path.read_bytes(), file_name=path.name, kind=fixture_kind(path))
    services.document_create(
        owner=user, kind="robot", slug="test-bot", title="Test bot", source=TEST_BOT_TTL, format="turtle"
    )
    context = chromium.new_context(viewport={"width": 1200, "height": 900})
    context.add_init_script(WATCH_CSP)
    page = context.new_page()
    page.console_errors = []
    page.on("console", lambda message: page.console_errors.append(message.text) if message.type == "error" else None)
    page.goto(f"{live_server.url}/accounts/login/")
    page.fill("#id_username", "ada")
    page.fill("#id_password", "pw-ada-123")
    page.click("form.stacked button.primary")
    page.wait_for_load_state("load")
    yield page
    context.close()


def _visit(page, url: str) -> list[str]:
    page.console_errors.clear()
    response = page.goto(url)
    assert response.status == 200, url
    page.wait_for_load_state("load")
    return _problems(page)


def _problems(page) -> list[str]:
    return page.evaluate("window.__cspViolations") + [
        text for text in page.console_errors if "Content Security Policy" in text or "Refused to" in text
    ]


def test_the_main_pages_pass_the_csp(site, live_server):
    page, base = site, live_server.url
    for path in (
        "/",
        "/?q=bot&kind=robot",
        "/documents/test-bot/",
        "/documents/test-bot/history/",
        "/documents/test-bot/edit/",
        "/documents/new/",
        "/plan/recipe/transport-drink/",
        "/plan/new/",
        "/plan/runs/",
        "/jobs/",
    ):
        assert _visit(page, base + path) == [], path
    # the plan form's suggestions are wired by static/js/kb.js, not an inline script
    page.goto(f"{base}/plan/new/")
    assert page.get_attribute("#id_robot", "list") == "robot-choices"


def test_a_plan_run_page_passes_the_csp(site, live_server):
    page = site
    _visit(page, f"{live_server.url}/plan/recipe/transport-drink/")
    page.locator("table.feasibility tr", has_text="cob3-4-robot1").locator("text=plan for this robot").click()
    page.select_option("#id_environment", KB + "paper-world.owl#paper-world-map")  # the plan form's lists
    page.select_option("#id_param_toLocation", f"{KB}paper-world.owl#bed1-top")
    page.click("#plan-form button.primary")
    page.wait_for_selector("#plans")
    assert "/plan/runs/" in page.url
    assert _problems(page) == []


def test_the_api_docs_render_under_the_csp(site, live_server):
    page = site
    assert _visit(page, f"{live_server.url}/api/docs/") == []
    page.wait_for_selector(".swagger-ui .info .title", timeout=30000)
    assert "RoboEarth deliberation API" in page.inner_text(".swagger-ui .info .title")
    page.wait_for_selector("text=/api/documents/", timeout=30000)
    assert _problems(page) == []
