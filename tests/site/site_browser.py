"""Helpers of the site-wide browser tests: a Chromium page of a given size, and signing in."""

from __future__ import annotations

PASSWORD = "pw-ada-123"


def open_page(chromium, *, width: int = 1200, height: int = 900):
    context = chromium.new_context(viewport={"width": width, "height": height})
    page = context.new_page()
    page.set_default_timeout(30000)
    return context, page


def sign_in(page, base: str, username: str = "ada", password: str = PASSWORD) -> None:
    page.goto(f"{base}/accounts/login/")
    page.fill("#id_username", username)
    page.fill("#id_password", password)
    page.click("form.stacked button.primary")
    page.wait_for_load_state("load")
