"""Issue 14 items 4 and 9 in a real browser (Debian's Chromium through Playwright): the plan page draws
the decomposition tree as SVG (foldable, methods and branches named, actions numbered as the plan counts
them, internal operators dimmed and hideable); the start, document and plan pages at 375 px with nothing
cut off (the PNGs are written for people to look at); axe-core (bundled with axe-playwright-python and
injected from the local file, no CDN) finds no serious or critical violation on the main pages."""

from __future__ import annotations

import pytest
from site_browser import open_page, sign_in

from roboearth_web.planning import services
from tests.paper import COB, TASK, WORLD

pytestmark = [pytest.mark.browser, pytest.mark.django_db(transaction=True)]


@pytest.fixture
def cob_run(ada, paper_documents):
    return services.plan_run_create(
        user=ada, task_iri=TASK, robot_iri=COB, environment_iri=WORLD, params={"knowrob:toLocation": "world:bed1-top"}
    )


def _visible_nodes(page, selector: str = "svg.plan-tree g.node") -> int:
    return page.locator(selector).evaluate_all("els => els.filter(e => e.style.display !== 'none').length")


def test_the_plan_page_draws_the_decomposition_tree(signed_in, live_server, cob_run):
    page = signed_in
    page.goto(f"{live_server.url}/plan/runs/{cob_run.pk}/")
    tree = page.locator("svg#plan-tree")
    assert tree.count() == 1
    plan = cob_run.plans[cob_run.chosen]
    steps = plan["steps"]
    internal = [s for s in steps if s[0].startswith("!!")]
    # actions numbered as the plan counts them: 1..actions, internal operators not counted
    numbers = [int(t) for t in tree.locator("g.node.action text.number").all_text_contents()]
    assert numbers == list(range(1, plan["actions"] + 1)) and plan["actions"] == len(steps) - len(internal)
    assert tree.locator("g.node.internal").count() == len(internal) > 0
    assert tree.locator("g.node.internal text.number").count() == 0
    # methods and branches named
    root = tree.locator("g.node.compound").first
    assert "(pick-up-object cob3-4-robot1 coke1)" in root.text_content()
    assert "method pick-up-object, branch reach-free-arm-grasp" in root.text_content()
    assert tree.locator("g.node.compound", has_text="branch put-held-object-on-tray").count() == 1
    # the plan's own list counts the same way
    listed = page.locator("details.plan.chosen ol.steps-list li:not(.internal)")
    assert listed.count() == plan["actions"]
    assert listed.last.get_attribute("value") == str(plan["actions"])

    # fold the first top-level task: its subtree disappears, the rows below move up; unfold again
    everything = _visible_nodes(page)
    assert everything == len(tree.locator("g.node").all())
    height = float(tree.get_attribute("height"))
    root.click()
    assert root.get_attribute("aria-expanded") == "false"
    folded = _visible_nodes(page)
    assert folded < everything and float(tree.get_attribute("height")) < height
    root.focus()
    page.keyboard.press("Enter")  # by keyboard too
    assert root.get_attribute("aria-expanded") == "true" and _visible_nodes(page) == everything

    # hide the internal operators
    page.check("input[data-tree-internal=plan-tree]")
    assert _visible_nodes(page) == everything - len(internal)
    assert _visible_nodes(page, "svg.plan-tree g.node.internal") == 0
    page.click("button[data-tree-fold=plan-tree][data-depth='1']")
    assert _visible_nodes(page) == len(cob_run.result["tree"]["roots"])


NARROW = 375

# every element is inside the viewport, or inside a scrolling container that is (a table or a source view
# scrolls within its box; the page itself never scrolls sideways)
OVERFLOWING = """() => {
  const width = document.documentElement.clientWidth;
  const inScroller = (el) => {
    for (let p = el.parentElement; p; p = p.parentElement) {
      const style = getComputedStyle(p);
      const clips = ["auto", "scroll", "hidden"].includes(style.overflowX);
      if (clips && p.getBoundingClientRect().right <= width + 1 && p.getBoundingClientRect().left >= -1) return true;
    }
    return false;
  };
  const bad = [];
  for (const el of document.querySelectorAll("body *")) {
    const box = el.getBoundingClientRect();
    if (box.width === 0 || box.height === 0) continue;
    if ((box.right > width + 1 || box.left < -1) && !inScroller(el) && !el.closest(".visually-hidden, .skip-link")) {
      bad.push(`${el.tagName.toLowerCase()}.${el.className} right=${Math.round(box.right)}`);
    }
  }
  return {scrollWidth: document.documentElement.scrollWidth, width, bad: bad.slice(0, 20)};
}"""


def test_at_375_px_nothing_is_cut_off(chromium, live_server, cob_run, screenshot_dir):
    context, page = open_page(chromium, width=NARROW, height=800)
    try:
        sign_in(page, live_server.url)
        for name, path in (
            ("start", "/"),
            ("document", "/documents/transport-drink/"),
            ("plan", f"/plan/runs/{cob_run.pk}/"),
            ("recipe", "/plan/recipe/transport-drink/"),
            ("documents", "/documents/"),
            ("recipe-editor", "/documents/transport-drink/recipe/edit/"),
            ("source-editor", "/documents/transport-drink/edit/"),
        ):
            assert page.goto(live_server.url + path).status == 200, path
            page.wait_for_load_state("load")
            page.screenshot(path=str(screenshot_dir / f"{name}-375.png"), full_page=True)
            found = page.evaluate(OVERFLOWING)
            assert found["scrollWidth"] <= NARROW and found["bad"] == [], (path, found)
            # the whole navigation is on the screen: nothing of it is cut off
            for link in page.locator(".site-nav a, .site-nav button").all():
                box = link.bounding_box()
                assert box and box["x"] >= 0 and box["x"] + box["width"] <= NARROW, (path, link.inner_text())
        assert page.locator(".site-nav", has_text="Log out").count() == 1
    finally:
        context.close()


def test_a_skip_link_and_keyboard_reachable_discuss_links(signed_in, live_server, paper_documents):
    page = signed_in
    page.goto(f"{live_server.url}/documents/transport-drink/")
    page.keyboard.press("Tab")
    skip = page.locator("a.skip-link")
    assert page.evaluate("document.activeElement.className") == "skip-link"
    assert skip.bounding_box()["y"] >= 0  # shown when focused
    page.keyboard.press("Enter")
    assert page.evaluate("document.activeElement.id") == "main"
    discuss = page.locator(".entity-list a.discuss").first
    assert discuss.is_visible()  # not only on mouse hover: touch and keyboard reach it
    discuss.focus()
    assert page.evaluate("document.activeElement.classList.contains('discuss')")


SERIOUS = {"serious", "critical"}


def test_axe_finds_no_serious_violation_on_the_main_pages(signed_in, live_server, cob_run):
    from axe_playwright_python.sync_playwright import Axe

    axe = Axe()
    page = signed_in
    pages = (
        "/",
        "/documents/",
        "/documents/transport-drink/",
        "/plan/recipe/transport-drink/",
        f"/plan/runs/{cob_run.pk}/",
        "/plan/compare/",
        f"/plan/compare/?runs={cob_run.pk}",
        "/jobs/",
        "/documents/transport-drink/recipe/edit/",
        "/documents/transport-drink/edit/",
        "/does-not-exist/",
    )
    problems = {}
    for path in pages:
        page.goto(live_server.url + path)
        page.wait_for_load_state("load")
        results = axe.run(page)
        serious = [
            f"{v['id']} ({v['impact']}): {v['help']} at {[n['target'] for n in v['nodes']][:3]}"
            for v in results.response["violations"]
            if v.get("impact") in SERIOUS
        ]
        if serious:
            problems[path] = serious
    assert problems == {}, "\n".join(f"{k}: {v}" for k, vs in problems.items() for v in vs)
