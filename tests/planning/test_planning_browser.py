"""The paper's experiment as a researcher does it in the browser (Debian's Chromium through
Playwright): from the recipe page, plan for the Care-O-bot, execute the chosen plan in the simulator
and watch the replay."""

import re

import pytest

from tests.paper import KB

pytestmark = [pytest.mark.browser, pytest.mark.django_db(transaction=True)]


def test_plan_simulate_and_replay_in_the_browser(chromium, live_server, django_user_model, paper_documents):
    django_user_model.objects.create_user("ada", password="pw-ada-123")
    page = chromium.new_page(viewport={"width": 1200, "height": 900})
    page.goto(f"{live_server.url}/accounts/login/")
    page.fill("#id_username", "ada")
    page.fill("#id_password", "pw-ada-123")
    page.click("form button[type=submit]")

    page.goto(f"{live_server.url}/documents/transport-drink/")
    page.click("a[href='/plan/recipe/transport-drink/']")
    cob_row = page.locator("table.feasibility tr", has_text="cob3-4-robot1")
    assert "yes" in cob_row.inner_text()
    cob_row.locator("text=plan for this robot").click()
    assert page.input_value("#id_robot") == KB + "cob3-4.owl#cob3-4-robot1"
    page.select_option("#id_environment", KB + "paper-world.owl#paper-world-map")  # the plan form's lists
    page.select_option("#id_param_toLocation", f"{KB}paper-world.owl#bed1-top")
    page.click("#plan-form button.primary")

    page.wait_for_selector("#plans")
    chosen = page.locator("details.plan.chosen").inner_text()
    assert "(!put-on-tray cobarm coke1 cobtray)" in chosen and "(!take-from-tray cobarm coke1 cobtray)" in chosen
    assert "(def-cram-function" in page.locator("pre.source").inner_text()

    page.click("text=Execute the chosen plan in the simulator")
    page.wait_for_selector(".status-succeeded", timeout=60000)
    page.click("text=Open the simulation and its replay")
    page.wait_for_url(re.compile(r"/plan/simulations/\d+/$"))  # a click does not wait for the page it opens
    assert "success" in page.locator("h1").inner_text()
    assert page.locator("#steps tr.cannot").count() == 0
    replay = page.wait_for_selector("iframe[title=replay]").content_frame()
    replay.wait_for_load_state("load", timeout=30000)
    replay.wait_for_function("window.replayReady === true", timeout=30000)
    assert replay.locator("canvas").count() >= 1
