"""A replay people can read (issue 13 item 8): the camera starts on the robot (follow mode; an overview is
one click away), each step's caption shows while it plays, a time line marks the steps, meshcat's axes
marker and grid are hidden and a ground slab lies under everything. The browser test renders the page
in Debian's Chromium and measures the robot in the frame and the caption's pixels."""

from __future__ import annotations

import io

import numpy as np
import pytest
import umsgpack

from simulator.recording import Recording, StepMark
from simulator.replay import caption, scene_commands, write_replay_html


@pytest.fixture(scope="module")
def run(plan_runs):
    return plan_runs.run("amigo", "amigo-paper-plan.json")


def test_the_recording_carries_the_plans_steps_on_its_time_line(run):
    marks = run.recording.steps
    assert [m.step for m in marks] == [s.step for s in run.steps]
    assert [m.number for m in marks] == list(range(1, 14)) and {m.total for m in marks} == {13}
    for mark, step in zip(marks, run.steps):
        assert mark.started_at == pytest.approx(step.started_at, abs=1e-3)
        assert mark.ended_at == pytest.approx(step.started_at + step.sim_time, abs=1e-3)
    assert all(a.ended_at <= b.started_at + 1e-3 for a, b in zip(marks, marks[1:]))  # in order, no overlap


def test_captions_read_as_sentences():
    def mark(*step, outcome="done"):
        return StepMark(7, 14, step, 0.0, 1.0, outcome)

    assert caption(mark("!press-button", "amigo-arm-right", "button1")) == (
        "step 7 of 14: press-button button1 with the right arm"
    )
    assert caption(mark("!move-to", "amigo-robot1", "start-region", "bed1-reachable-space")) == (
        "step 7 of 14: move-to start-region to bed1-reachable-space"
    )
    assert caption(mark("!grasp", "cob-arm_left", "coke1", outcome="failed")) == (
        "step 7 of 14: grasp coke1 with the left arm (failed)"
    )
    assert caption(mark("!move-tray", "cobtray", "tray-up")) == "step 7 of 14: move-tray cobtray tray-up"


def test_the_scene_hides_meshcats_markers_lays_a_ground_and_starts_on_the_robot(run):
    commands = [umsgpack.unpackb(c) for c in scene_commands(run.recording)]
    hidden = {c["path"] for c in commands if c["type"] == "set_property" and c["property"] == "visible"}
    assert {"/Axes", "/Grid"} <= hidden  # meshcat puts both at the scene root
    objects = {c["path"] for c in commands if c["type"] == "set_object"}
    assert "/meshcat/world/replay-ground" in objects
    (shift,) = [c for c in commands if c["type"] == "set_transform" and c["path"] == "/meshcat/world"]
    base = run.recording.frames[0]["amigo/base"]
    matrix = np.array(shift["matrix"], dtype=float).reshape(4, 4, order="F")
    assert matrix[:2, 3] == pytest.approx([-base[0], -base[1]])  # the robot at the orbit's centre
    with pytest.raises(ValueError, match="follow"):
        scene_commands(run.recording, view="sideways")


def _shot(page) -> np.ndarray:
    from PIL import Image

    page.wait_for_timeout(400)
    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("RGB")).astype(int)


def _robot_height(page, shown: np.ndarray) -> int:
    """Rows of the frame that change when the robot is hidden: how tall the robot is, in pixels."""
    page.evaluate(
        """() => {
            const robot = window.meshcatViewer.scene_tree.find(["meshcat", "world", "amigo"]).object;
            robot.visible = !robot.visible;
            window.meshcatViewer.set_dirty();
        }"""
    )
    hidden = _shot(page)
    page.evaluate(
        """() => {
            const robot = window.meshcatViewer.scene_tree.find(["meshcat", "world", "amigo"]).object;
            robot.visible = !robot.visible;
            window.meshcatViewer.set_dirty();
        }"""
    )
    rows = np.flatnonzero((np.abs(shown - hidden).sum(axis=2) > 30).any(axis=1))
    return int(rows[-1] - rows[0] + 1) if rows.size else 0


@pytest.mark.browser
def test_the_replay_starts_on_the_robot_and_its_caption_follows_the_steps(run, tmp_path, chromium):
    path = tmp_path / "replay.html"
    path.write_text(write_replay_html(run.recording), encoding="utf-8")
    page = chromium.new_page(viewport={"width": 800, "height": 600})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(path.as_uri())
    page.wait_for_function("window.replayReady === true", timeout=30000)
    page.evaluate("window.replayShowTime(0)")
    start = _shot(page)
    follow_height = _robot_height(page, start)
    assert follow_height > 0.3 * 600, f"the robot is {follow_height} px tall in a 600 px frame at the start"
    first = page.evaluate("window.replayCaption()")
    assert first == "step 1 of 13: move-to start-region to cabinet1-reachable-space"

    press = next(m for m in run.recording.steps if m.step[0] == "!press-button")
    page.evaluate(f"window.replayShowTime({(press.started_at + press.ended_at) / 2})")
    during = _shot(page)
    assert page.evaluate("window.replayCaption()") == "step 7 of 13: press-button button1 with the left arm"
    box = page.locator("#replay-caption").bounding_box()
    x0, y0, x1, y1 = (int(v) for v in (box["x"], box["y"], box["x"] + box["width"], box["y"] + box["height"]))
    changed = (np.abs(start[y0:y1, x0:x1] - during[y0:y1, x0:x1]).sum(axis=2) > 30).mean()
    assert changed > 0.02, "the caption's pixels did not change with the step"
    assert follow_height > 0  # the camera followed the robot to the button: it is still in frame
    assert _robot_height(page, during) > 0.2 * 600

    assert page.locator("#replay-timeline .step").count() == 13
    page.locator("#replay-views button[data-view=overview]").click()
    page.evaluate("window.replayShowTime(0)")
    overview = _shot(page)
    overview_height = _robot_height(page, overview)
    assert 0 < overview_height < follow_height / 2  # the overview shows the whole map, the robot small
    assert errors == [], errors
    page.close()


@pytest.mark.browser
def test_a_replay_without_steps_or_robot_still_renders(tmp_path, chromium):
    empty = Recording(nodes=[], frames=[{"x": (0, 0, 0, 0, 0, 0, 1)}], times=[0.0])
    path = tmp_path / "empty.html"
    path.write_text(write_replay_html(empty), encoding="utf-8")
    page = chromium.new_page(viewport={"width": 400, "height": 300})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(path.as_uri())
    page.wait_for_function("window.replayReady === true", timeout=30000)
    assert page.evaluate("window.replayCaption()") == ""
    assert errors == [], errors
    page.close()


def _door_colour(page) -> str:
    return page.evaluate(
        """() => {
            const door = window.meshcatViewer.scene_tree.find(["meshcat", "world", "door1"]).object;
            let colour = null;
            door.traverse((o) => {
                if (colour === null && o.material && o.material.color) colour = o.material.color.getHexString();
            });
            return colour;
        }"""
    )


def _magenta(shot: np.ndarray) -> int:
    r, g, b = shot[..., 0], shot[..., 1], shot[..., 2]
    return int(((r > 200) & (g < 90) & (b > 170)).sum())


def test_the_recording_keeps_the_doors_state_and_the_grippers_contacts(run):
    rec = run.recording
    events = {e["event"]: e["time"] for e in run.door_events if e["door"] == "door1"}
    states = [(c.state, c.label) for c in rec.doors["door1"]]
    until = events["pressed"] + 45.0  # the map's staysOpenFor
    assert states[:3] == [("closed", "closed"), ("opening", "opening"), ("open", f"open until t={until:.0f} s")]
    opening = rec.doors["door1"][1]
    assert opening.time == pytest.approx(events["pressed"], abs=0.11)
    assert rec.doors["door1"][2].time == pytest.approx(events["open"], abs=0.11)
    assert len(rec.contacts) == len(rec.frames)
    grasp = next(m for m in rec.steps if m.step[0] == "!grasp")
    touching = [k for k, t in enumerate(rec.times) if rec.contacts[k] and grasp.started_at <= t <= grasp.ended_at]
    assert touching, "no contact between the gripper and the drink was recorded during the grasp"
    for k in touching:  # at the drink
        coke = np.array(rec.frames[k]["coke1"][:3])
        assert all(np.linalg.norm(np.array(p) - coke) < 0.12 for p in rec.contacts[k])
    press = next(m for m in rec.steps if m.step[0] == "!press-button")
    assert any(rec.contacts[k] for k, t in enumerate(rec.times) if press.started_at <= t <= press.ended_at)
    assert not any(rec.contacts[k] for k, t in enumerate(rec.times) if t < grasp.started_at)


@pytest.mark.browser
def test_the_replay_shows_the_doors_state_and_the_contacts(run, tmp_path, chromium):
    rec = run.recording
    events = {e["event"]: e["time"] for e in run.door_events if e["door"] == "door1"}
    path = tmp_path / "replay.html"
    path.write_text(write_replay_html(rec), encoding="utf-8")
    page = chromium.new_page(viewport={"width": 800, "height": 600})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(path.as_uri())
    page.wait_for_function("window.replayReady === true", timeout=30000)

    page.evaluate("window.replayShowTime(0)")
    start = _shot(page)
    assert page.evaluate("window.replayDoorStates()") == ["door1: closed"]
    assert page.locator("#replay-doors li[data-door=door1]").get_attribute("data-state") == "closed"
    closed_colour = _door_colour(page)
    assert page.evaluate("window.replayContacts()") == []
    assert _magenta(start) == 0  # no marker before anything is touched

    page.evaluate(f"window.replayShowTime({(events['pressed'] + events['open']) / 2})")
    assert page.evaluate("window.replayDoorStates()") == ["door1: opening"]
    opening_colour = _door_colour(page)
    page.evaluate(f"window.replayShowTime({events['open'] + 1.0})")
    until = events["pressed"] + 45.0
    assert page.evaluate("window.replayDoorStates()") == [f"door1: open until t={until:.0f} s"]
    assert page.locator("#replay-doors li[data-door=door1]").get_attribute("data-state") == "open"
    open_colour = _door_colour(page)
    assert len({closed_colour, opening_colour, open_colour}) == 3  # the leaf's colour follows its state
    label = page.locator("#replay-doors").bounding_box()
    assert label["width"] > 50 and label["height"] > 10  # the label is on the page, not hidden

    grasp = next(m for m in rec.steps if m.step[0] == "!grasp")
    k = next(k for k, t in enumerate(rec.times) if rec.contacts[k] and grasp.started_at <= t <= grasp.ended_at)
    page.evaluate(f"window.replayShowTime({rec.times[k]})")
    shown = page.evaluate("window.replayContacts()")
    assert len(shown) == len(rec.contacts[k]) > 0
    coke = page.evaluate(
        """() => {
            const o = window.meshcatViewer.scene_tree.find(["meshcat", "world", "coke1"]).object;
            return [o.position.x, o.position.y, o.position.z];
        }"""
    )
    assert all(np.linalg.norm(np.array(p) - np.array(coke)) < 0.12 for p in shown)  # at the drink
    at_grasp = _shot(page)
    assert _magenta(at_grasp) > 20, "no contact marker in the frame at the grasp"

    page.evaluate(f"window.replayShowTime({rec.steps[-1].ended_at})")
    assert page.evaluate("window.replayContacts()") == []  # let go of: the markers are gone
    assert errors == [], errors
    page.close()
