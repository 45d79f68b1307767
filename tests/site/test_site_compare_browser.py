"""Issue 14 item 1 in a real browser (Debian's Chromium through Playwright): the start page says what the
site is and leads to the paper's experiment; "compare the two robots" plans and simulates Amigo and the
Care-O-bot as jobs and shows both side by side, the tray against the two arms marked."""

from __future__ import annotations

import pytest

pytestmark = [pytest.mark.browser, pytest.mark.django_db(transaction=True)]


def test_the_start_page_leads_to_the_robots_compared(signed_in, live_server, paper_documents):
    page = signed_in
    page.goto(f"{live_server.url}/")
    assert "Robot knowledge that becomes robot plans" in page.inner_text("h1")
    # the four kinds of knowledge with their counts, and the latest changes
    shown = {
        card.get_attribute("href").split("kind=")[1]: int(card.locator(".count").inner_text())
        for card in page.locator(".kind-card a").all()
    }
    kinds = [d.kind for d in paper_documents.values()]
    assert shown == {kind: kinds.count(kind) for kind in ("recipe", "environment", "robot", "annotation", "ontology")}
    assert shown["robot"] == 2
    assert page.locator("#recent-changes tbody tr").count() >= 5

    page.click("#run-experiment")
    page.wait_for_selector("#compare-form")
    # the paper's experiment is filled in: both robots chosen, the map, the bed as the destination
    checked = page.locator("#compare-form input[name=robots]:checked")
    assert sorted(checked.evaluate_all("els => els.map(e => e.value.split('#')[1])")) == [
        "amigo-robot1",
        "cob3-4-robot1",
    ]
    # with the embedded default the jobs may run inside the request: give the submit time
    with page.expect_navigation(timeout=180000):
        page.click("#compare-submit", no_wait_after=True)

    # both jobs plan and simulate; the page reloads by itself until they have finished
    page.wait_for_selector("#difference", timeout=180000)
    page.wait_for_function("!document.querySelector('#compare-waiting')", timeout=180000)
    columns = page.locator("section.compare-column")
    assert columns.count() == 2
    amigo = page.locator("section.compare-column", has=page.locator("h2", has_text="amigo-robot1"))
    cob = page.locator("section.compare-column", has=page.locator("h2", has_text="cob3-4-robot1"))
    assert amigo.count() == 1 and cob.count() == 1
    # chosen plans: Amigo 14 actions of 2 plans (arms swapped), the Care-O-bot 17 with the tray
    assert "2 plans; chosen: plan 1, 14 actions" in amigo.inner_text()
    assert "1 plan; chosen: plan 1, 17 actions" in cob.inner_text()
    cob_marked = cob.locator("ol.steps-list li.differs").all_inner_texts()
    assert {t.split()[0] for t in cob_marked} == {"(!move-tray", "(!put-on-tray", "(!take-from-tray"}
    assert amigo.locator("ol.steps-list li.differs").count() == 0  # Amigo uses no operator the Care-O-bot lacks
    difference = page.inner_text("#difference")
    assert "raise-tray/raise-it" in difference and "put-down-object/from-tray" in difference
    assert "put-down-object/from-hand" in difference
    # the decompositions, with the tray branches marked in the Care-O-bot's tree only
    assert cob.locator("svg.plan-tree g.node.differs", has_text="raise-tray").count() >= 1
    assert amigo.locator("svg.plan-tree g.node.differs", has_text="raise-tray").count() == 0
    # both chosen plans were executed in the simulator, and succeeded
    for column in (amigo, cob):
        assert "success" in column.locator("dd.simulation").inner_text()
    cob.locator("dd.simulation a").click()
    assert "success" in page.inner_text("h1")


def test_the_compare_form_keeps_what_was_typed_and_says_what_is_wrong(signed_in, live_server, paper_documents):
    page = signed_in
    page.goto(f"{live_server.url}/plan/compare/")
    page.locator("#compare-form input[name=robots]").nth(1).uncheck()
    page.fill("#id_params", "toLocation bed1-top")
    page.click("#compare-submit")
    errors = page.locator("#compare-form .field-error").all_inner_texts()
    assert any("choose two to 4 robots" in e for e in errors), errors
    assert any("expected PROPERTY=IRI, got 'toLocation bed1-top'" in e for e in errors), errors
    assert page.input_value("#id_params") == "toLocation bed1-top"
