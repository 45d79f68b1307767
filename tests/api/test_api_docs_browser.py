"""The API docs work without internet (Debian's Chromium through Playwright): Swagger UI at /api/docs/
and ReDoc at /api/redoc/ render the schema's operations with every request that is not to the site
itself aborted."""

from __future__ import annotations

import pytest

pytestmark = [pytest.mark.browser, pytest.mark.django_db(transaction=True)]


@pytest.fixture
def offline_page(chromium, live_server):
    context = chromium.new_context(viewport={"width": 1200, "height": 900})
    page = context.new_page()
    page.blocked = []

    def only_the_site(route):
        if route.request.url.startswith(live_server.url):
            route.continue_()
        else:
            page.blocked.append(route.request.url)
            route.abort()

    page.route("**/*", only_the_site)
    yield page
    context.close()


def test_swagger_ui_renders_offline(offline_page, live_server):
    offline_page.goto(f"{live_server.url}/api/docs/")
    offline_page.wait_for_selector(".swagger-ui .opblock", timeout=30000)
    text = offline_page.locator(".swagger-ui").inner_text()
    assert "RoboEarth deliberation API" in text
    assert "/api/plans/" in text and "/api/documents/{slug}/revisions/create/" in text


def test_redoc_renders_offline(offline_page, live_server):
    offline_page.goto(f"{live_server.url}/api/redoc/")
    offline_page.wait_for_selector(".api-content h1", timeout=30000)
    assert "RoboEarth deliberation API" in offline_page.locator(".api-content h1").first.inner_text()
    menu = offline_page.locator(".menu-content").inner_text()
    assert "plans_create" in menu or "/api/plans/" in offline_page.content()
    assert offline_page.locator("text=/api/plans/{id}/reports/").count() >= 1
