"""The live pages in Debian's chromium against a real ASGI server (daphne), jobs run in-process in the
server's threads (the embedded default): executing a plan answers at once with the job's page, whose
meshcat viewer receives the scene and moves the robot while the job runs, then plays the recorded
replay; a dashboard opened before gets the new job and its progress without a reload."""

from __future__ import annotations

import time

import pytest

pytestmark = [pytest.mark.browser, pytest.mark.django_db(transaction=True)]

ROBOT_BASE = "cob3-4/base_link"

# true once the robot's base has moved in the viewer (its three.js object, not only the data) while the
# page still says the job is unfinished; remembers where the base was first seen
MOVED_WHILE_RUNNING = """(node) => {
  const v = window.liveViewer;
  if (!v || !v.ready || v.frames < 1) return false;
  const p = v.position(node);
  if (!p) return false;
  if (!window.firstBase) { window.firstBase = p; return false; }
  const d = Math.hypot(p[0] - window.firstBase[0], p[1] - window.firstBase[1]);
  const running = document.getElementById("job-page").getAttribute("data-finished") === "0";
  if (d > 0.05 && running) { window.movedWhileRunning = {d: d, frames: v.frames, time: v.time}; return true; }
  return false;
}"""


def test_live_viewer_moves_the_robot_before_the_job_ends_and_the_dashboard_gets_the_job(
    chromium, daphne_server, cob_plan_run, owner, session_cookie
):
    from roboearth_web.jobs.models import Job

    context = chromium.new_context(viewport={"width": 1200, "height": 900})
    context.add_cookies([{"name": "sessionid", "value": session_cookie(owner), "url": daphne_server.url}])
    errors: list[str] = []

    dashboard = context.new_page()
    dashboard.on("pageerror", lambda e: errors.append(f"dashboard: {e}"))
    dashboard.goto(f"{daphne_server.url}/jobs/")
    dashboard.wait_for_selector("table#jobs[data-live-state=open]", timeout=15000)
    assert dashboard.locator("tr[data-job]").count() == 0

    page = context.new_page()
    page.on("pageerror", lambda e: errors.append(f"job page: {e}"))
    page.on("console", lambda m: errors.append(f"job page: {m.text}") if "Content Security Policy" in m.text else None)
    page.goto(f"{daphne_server.url}/plan/runs/{cob_plan_run.pk}/")
    page.select_option("#sim-model-choice", "urdf")  # the real Care-O-bot, meshes and all
    started = time.monotonic()
    page.click(f"form[action='/plan/runs/{cob_plan_run.pk}/simulate/'] button")
    page.wait_for_selector("#job-page")
    answered = time.monotonic() - started
    job = Job.objects.get()
    # the submit answered with the job's page before the job was done (it runs off the request thread)
    finished = page.get_attribute("#job-page", "data-finished")
    assert finished == "0", f"the job was done when its page came ({answered:.1f} s after the submit)"

    # the dashboard, opened before, shows the new job, naming what it is about, without a reload
    row = dashboard.wait_for_selector(f'tr[data-job="{job.pk}"]', timeout=15000)
    about = row.query_selector('[data-cell="about"]').inner_text()
    assert "recipe transport a drink" in about and "robot cob3-4-robot1" in about and "paper-world-map" in about

    # the viewer moves the robot while the job runs
    page.wait_for_function(MOVED_WHILE_RUNNING, arg=ROBOT_BASE, timeout=60000, polling=50)
    moved = page.evaluate("window.movedWhileRunning")
    assert moved["frames"] >= 1 and moved["d"] > 0.05
    assert page.locator("#live-viewer canvas").count() >= 1
    assert job.params["model"] == "urdf"
    # the real robot's own links move in the viewer (the stand-in has no laser scanner link)
    page.wait_for_function("() => !!window.liveViewer.poses['cob3-4/base_laser_front_link']", timeout=30000)
    # the camera follows the robot; the overview button switches to the whole scene and says so
    assert page.evaluate("window.liveViewer.view") == "follow"
    page.click("button[data-live-view=overview]")
    assert page.evaluate("window.liveViewer.view") == "overview"
    assert page.get_attribute("button[data-live-view=overview]", "aria-pressed") == "true"
    assert page.get_attribute("button[data-live-view=follow]", "aria-pressed") == "false"

    # when it ends: the result as a table with links, and the recorded replay plays on the same page
    page.wait_for_selector("#job-status.status-succeeded", timeout=120000)
    page.wait_for_selector("#replay-section:not([hidden])", timeout=15000)
    assert page.locator("#live").is_hidden()
    rows = page.locator("#result th").all_inner_texts()
    assert "simulation run" in rows and "success" in rows
    assert page.locator("#job-result a", has_text="Open the simulation and its replay").count() == 1
    replay = page.frame_locator("iframe#replay")
    replay.locator("canvas").first.wait_for(timeout=30000)
    ready = page.frames[-1].wait_for_function("window.replayReady === true", timeout=30000)
    assert ready

    # and the dashboard got the job's end pushed too
    dashboard.wait_for_selector(f'tr[data-job="{job.pk}"] .status-succeeded', timeout=15000)
    assert dashboard.evaluate("window.liveDashboard.added") == 1
    assert not errors, errors
    context.close()
