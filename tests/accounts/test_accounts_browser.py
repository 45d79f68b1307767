"""Issue 14 item 8 in a real browser (Debian's Chromium through Playwright): sign up, log in, make a robot
token, watch a document, see its change in the watched list and in recent changes, at 375 px with
nothing of the navigation cut off."""

from __future__ import annotations

import pytest

from roboearth_web.knowledge import services as knowledge_services
from tests.factories import ROBOT_TTL, UserFactory, make_document
from tests.site.site_browser import open_page

pytestmark = [pytest.mark.browser, pytest.mark.django_db(transaction=True)]

PASSWORD = "a-long-unusual-passphrase-42"
NARROW = 375


def test_sign_up_token_watch_and_recent_changes(chromium, live_server, settings):
    settings.KB_SIGNUP = "open"
    owner = UserFactory(username="owner")
    document = make_document(owner=owner, title="TIAGo robot")
    base = live_server.url
    context, page = open_page(chromium, width=NARROW, height=800)
    try:
        page.goto(f"{base}/")
        page.click(".site-nav >> text=Sign up")
        # bad input first: a message, and what was typed is kept
        page.fill("#id_username", "grace")
        page.fill("#id_email", "grace@example.org")
        page.fill("#id_password", PASSWORD)
        page.fill("#id_password_again", "another one")
        page.click("#signup-form button.primary")
        assert "the two passwords differ" in page.inner_text("#error")
        assert page.input_value("#id_username") == "grace" and page.input_value("#id_email") == "grace@example.org"
        page.fill("#id_password", PASSWORD)
        page.fill("#id_password_again", PASSWORD)
        page.click("#signup-form button.primary")
        assert "is ready" in page.inner_text("#signup-done")
        page.click("#signup-done a")
        page.fill("#id_username", "grace")
        page.fill("#id_password", PASSWORD)
        page.click("form.stacked button.primary")
        page.wait_for_load_state("load")
        assert page.locator(".site-nav", has_text="grace").count() == 1
        # a robot token, reached from the profile
        page.click(".site-nav >> text=Profile")
        page.click("text=Make or revoke robot tokens")
        page.fill("#id_name", "cob3-4 in the lab")
        page.click("#token-form button.primary")
        assert len(page.inner_text("#new-token pre").strip()) > 20
        # watch the document, then it changes
        page.goto(f"{base}/changes/{document.slug}/")
        page.click("#watch-form button")
        assert page.locator("#watch-form button", has_text="Stop watching").count() == 1
        document.refresh_from_db()
        knowledge_services.revision_create(
            document=document,
            author=owner,
            source=ROBOT_TTL.replace("move_base", "move_arm"),
            message="an arm instead of a base",
            base_revision_number=document.current_revision.number,
        )
        page.click(".site-nav >> text=Profile")
        assert "1 change since you looked" in page.inner_text("#profile-watches")
        page.click("text=What changed in watched documents")
        section = page.locator(f"#watch-{document.slug}")
        assert "an arm instead of a base" in section.inner_text()
        for link in page.locator(".site-nav a, .site-nav button").all():
            box = link.bounding_box()
            assert box and box["x"] >= 0 and box["x"] + box["width"] <= NARROW, link.inner_text()
        assert page.evaluate("document.documentElement.scrollWidth") <= NARROW
        section.locator("button", has_text="Mark seen").click()
        assert "Nothing new" in page.locator(f"#watch-{document.slug}").inner_text()
        page.click(".site-nav >> text=Changes")
        assert "an arm instead of a base" in page.inner_text("table.changes")
    finally:
        context.close()
