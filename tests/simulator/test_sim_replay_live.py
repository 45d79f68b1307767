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


def _live_page(report, tmp_path, chromium):
    """A page with the site's live viewer holding the run's scene (no frames yet), and its errors."""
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
    return page, errors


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
    page, errors = _live_page(report, tmp_path, chromium)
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


@pytest.mark.browser
def test_the_live_viewer_follows_the_robot_and_has_an_overview(run, tmp_path, chromium):
    """Follow mode keeps the robot where the scene framed it while it drives across the map; the
    overview shows the whole ground slab and leaves the camera still while the robot moves."""
    report, frames = run
    page, errors = _live_page(report, tmp_path, chromium)
    base = "amigo/base"
    assert page.evaluate("() => [window.liveViewer.view, window.liveViewer.robot]") == ["follow", base]
    start = frames[0]["poses"][base]
    far = max(frames, key=lambda f: (f["poses"][base][0] - start[0]) ** 2 + (f["poses"][base][1] - start[1]) ** 2)
    moved = ((far["poses"][base][0] - start[0]) ** 2 + (far["poses"][base][1] - start[1]) ** 2) ** 0.5
    assert moved > 2.0  # the robot drives through the door: metres, not centimetres
    on_screen = f"() => window.liveViewer.onScreen({json.dumps(base)})"
    page.evaluate("(frame) => window.liveViewer.apply([frame])", frames[0])
    x0, y0 = page.evaluate(on_screen)
    assert abs(x0) < 0.5 and abs(y0) < 0.5  # framed near the middle
    page.evaluate("(frame) => window.liveViewer.apply([frame])", far)
    x1, y1 = page.evaluate(on_screen)
    assert abs(x1 - x0) < 0.05 and abs(y1 - y0) < 0.05, (x0, y0, x1, y1)  # followed

    page.evaluate("() => window.liveViewer.setView('overview')")
    assert page.evaluate("() => window.liveViewer.view") == "overview"
    page.evaluate("(frame) => window.liveViewer.apply([frame])", frames[0])
    a = page.evaluate(on_screen)
    page.evaluate("(frame) => window.liveViewer.apply([frame])", far)
    b = page.evaluate(on_screen)
    assert all(-1.0 < v < 1.0 for v in (*a, *b)), (a, b)  # both ends of the drive in view
    assert abs(a[0] - b[0]) + abs(a[1] - b[1]) > 0.1, (a, b)  # the camera stays, the robot moves in frame
    corners = page.evaluate(
        """() => {
        const v = window.liveViewer.viewer, slab = v.scene_tree.find(["meshcat", "world", "replay-ground"]).object;
        v.scene.updateMatrixWorld(true);
        v.camera.updateMatrixWorld(true);
        let box = null;
        slab.traverse((o) => { if (o.geometry && o.geometry.parameters && o.geometry.parameters.width) box = o; });
        const p = box.geometry.parameters, out = [];
        for (const sx of [-0.5, 0.5]) for (const sy of [-0.5, 0.5]) {
            const c = box.position.clone().set(sx * p.width, sy * p.height, 0);
            box.localToWorld(c);
            c.project(v.camera);
            out.push([c.x, c.y]);
        }
        return out;
    }"""
    )
    assert all(-1.05 < x < 1.05 and -1.05 < y < 1.05 for x, y in corners), corners  # the whole ground in view
    page.evaluate("() => window.liveViewer.setView('follow')")
    assert page.evaluate(on_screen) == pytest.approx([x0, y0], abs=0.05)
    assert errors == [], errors
    page.close()
