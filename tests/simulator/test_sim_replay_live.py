"""The live view shows what the replay shows (issue 13 item 8): the frames a run streams carry each
door's state (with its label and colour) and the grippers' contact points, and the site's live viewer
(static/js/live-viewer.js, on meshcat's own viewer) colours the leaf and places the contact markers."""

from __future__ import annotations

import base64
import json

import pytest

from simulator.recording import DOOR_COLOURS
from simulator.replay import VIEWER_JS, scene_commands
from tests.simulator.conftest import REPO

LIVE_JS = REPO / "static" / "js" / "live-viewer.js"


@pytest.fixture(scope="module")
def run(plan_runs):
    report = plan_runs.run("amigo", "amigo-paper-plan.json")
    return report, plan_runs.frames[("amigo", "amigo-paper-plan.json")]


def test_streamed_frames_carry_the_doors_state_and_the_contacts(run):
    report, frames = run
    assert frames and all(set(f) == {"time", "poses", "doors", "contacts"} for f in frames)
    states = [f["doors"]["door1"] for f in frames]
    assert states[0] == ["closed", "closed", f"{DOOR_COLOURS['closed']:06x}"]
    assert {s[0] for s in states} >= {"closed", "opening", "open"}
    pressed = next(e["time"] for e in report.door_events if e["event"] == "pressed")
    assert f"open until t={pressed + 45.0:.0f} s" in {s[1] for s in states}
    grasp = next(s for s in report.steps if s.step[0] == "!grasp")
    during = [f for f in frames if grasp.started_at <= f["time"] <= grasp.started_at + grasp.sim_time]
    assert any(f["contacts"] for f in during)
    assert not any(f["contacts"] for f in frames if f["time"] < grasp.started_at)


@pytest.mark.browser
def test_the_live_viewer_colours_the_door_and_shows_the_contacts(run, tmp_path, chromium):
    report, frames = run
    scene = [base64.b64encode(c).decode("ascii") for c in scene_commands(report.recording, animate=False)]
    page_file = tmp_path / "live.html"
    page_file.write_text(
        f"""<!DOCTYPE html><html><head><meta charset="utf-8"></head><body>
<div id="pane" style="width: 640px; height: 480px"></div>
<script src="{LIVE_JS.as_uri()}"></script>
<script>
window.liveViewer = new LiveViewer(document.getElementById("pane"), "{VIEWER_JS.as_uri()}");
window.liveViewer.scene({json.dumps(scene)}).then(function () {{ window.sceneReady = true; }});
</script></body></html>""",
        encoding="utf-8",
    )
    page = chromium.new_page(viewport={"width": 700, "height": 520})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(page_file.as_uri())
    page.wait_for_function("window.sceneReady === true", timeout=30000)
    door_colour = """() => {
        let colour = null;
        window.liveViewer.viewer.scene_tree.find(["meshcat", "world", "door1"]).object.traverse((o) => {
            if (colour === null && o.material && o.material.color) colour = o.material.color.getHexString();
        });
        return colour;
    }"""
    visible = """() => Object.values(
        window.liveViewer.viewer.scene_tree.find(["meshcat", "world", "replay-contacts"]).children
    ).filter((n) => n.object.visible).length"""
    grasp = next(s for s in report.steps if s.step[0] == "!grasp")
    touching = next(f for f in frames if f["contacts"] and f["time"] >= grasp.started_at)
    opened = next(f for f in frames if f["doors"]["door1"][0] == "open")
    assert page.evaluate(visible) == 0  # hidden until something is touched
    for frame, colour, contacts in (
        (frames[0], DOOR_COLOURS["closed"], 0),
        (touching, DOOR_COLOURS["closed"], len(touching["contacts"])),
        (opened, DOOR_COLOURS["open"], len(opened["contacts"])),
    ):
        page.evaluate("(frame) => window.liveViewer.apply([frame])", frame)
        assert page.evaluate(door_colour) == f"{colour:06x}"
        assert page.evaluate(visible) == contacts
        assert page.evaluate("() => window.liveViewer.contacts.length") == contacts
    assert len(touching["contacts"]) > 0
    assert page.evaluate("() => window.liveViewer.doors.door1[0]") == "open"
    assert errors == [], errors
    page.close()
