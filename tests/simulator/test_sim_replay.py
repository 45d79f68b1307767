"""Recording and replay: every run records every body's pose; the replay is one self-contained HTML file
(meshcat's viewer inlined, no server, no network) that headless Chromium renders as the scene."""

from __future__ import annotations

import io
import re

import numpy as np
import pytest
import umsgpack

from simulator.recording import Recording
from simulator.replay import scene_commands, write_replay_html


@pytest.fixture(scope="module")
def recording(plan_runs) -> Recording:
    return plan_runs.run("amigo", "amigo-paper-plan.json").recording


def test_recording_has_every_body_and_link_over_the_whole_run(recording, plan_runs):
    report = plan_runs.run("amigo", "amigo-paper-plan.json")
    names = {n.name for n in recording.nodes}
    assert {"coke1", "cabinet1", "door1", "bed1", "wall1", "amigo/base", "amigo/hand_right"} <= names
    assert recording.rate == 10.0
    assert recording.duration == pytest.approx(report.sim_time, abs=0.2)
    first, last = recording.frames[0], recording.frames[-1]
    assert first["coke1"][:2] == pytest.approx((1.0, 1.0), abs=0.01)
    assert last["coke1"][:2] == pytest.approx((11.0, 2.4), abs=0.05)  # carried to the bed
    assert last["amigo/base"][:2] == pytest.approx((11.0, 3.2), abs=0.05)


def test_animation_keys_only_what_moves(recording):
    commands = [umsgpack.unpackb(c) for c in scene_commands(recording)]
    (anim,) = [c for c in commands if c["type"] == "set_animation"]
    keys = {
        a["path"].rsplit("/", 1)[-1] if "amigo" not in a["path"] else a["path"].split("world/")[1]: len(
            a["clip"]["tracks"][0]["keys"]
        )
        for a in anim["animations"]
    }
    assert keys["cabinet1"] <= 2  # still: the first and last pose are enough
    assert keys["coke1"] > 50 and keys["amigo/base"] > 50
    objects = [c for c in commands if c["type"] == "set_object"]
    assert len(objects) >= len(recording.nodes)


def test_replay_page_is_self_contained(recording):
    page = write_replay_html(recording)
    assert "MeshCat.Viewer" in page and "handle_command_bytearray" in page
    assert not re.search(r"""<script[^>]+src=|<link[^>]+href=|https?://[^"' ]*\.js""", page)
    assert len(page) < 8_000_000


@pytest.mark.browser
def test_replay_renders_the_scene_in_headless_chromium(recording, tmp_path, chromium):
    from PIL import Image, ImageChops

    scene = tmp_path / "replay.html"
    scene.write_text(write_replay_html(recording), encoding="utf-8")
    empty = tmp_path / "empty.html"
    empty.write_text(
        write_replay_html(Recording(nodes=[], frames=[{"x": (0, 0, 0, 0, 0, 0, 1)}], times=[0.0])), encoding="utf-8"
    )
    shots = {}
    for name, path in (("scene", scene), ("empty", empty)):
        page = chromium.new_page(viewport={"width": 640, "height": 480})
        errors: list[str] = []
        page.on("pageerror", lambda e, errors=errors: errors.append(str(e)))
        page.goto(path.as_uri())
        page.wait_for_function("window.replayReady === true", timeout=30000)
        page.wait_for_timeout(800)
        canvas = page.locator("canvas").first
        shots[name] = Image.open(io.BytesIO(canvas.screenshot())).convert("RGB")
        assert errors == [], errors
        page.close()
    img = shots["scene"]
    assert img.size[0] >= 600 and img.size[1] >= 400
    pixels = np.asarray(img).reshape(-1, 3)
    assert len(np.unique(pixels, axis=0)) > 200  # shaded boxes, not a flat fill
    diff = np.asarray(ImageChops.difference(img, shots["empty"]).convert("L"))
    changed = float((diff > 24).mean())
    assert changed > 0.10, f"only {changed:.1%} of the canvas shows the scene"


def test_live_view_gets_the_scene_first_then_frames_as_meshcat_commands(paper_world):
    from simulator.execution import run_plan
    from simulator.replay import frame_commands

    scenes, frames = [], []
    run_plan(
        paper_world,
        "cob3-4",
        [("!move-tray", "cobtray", "tray-up")],
        record=False,
        scene_callback=scenes.append,
        frame_callback=frames.append,
        frame_rate=20.0,
    )
    (scene,) = scenes
    kinds = [umsgpack.unpackb(c)["type"] for c in scene]
    assert "set_object" in kinds and "set_animation" not in kinds
    tray_paths = [umsgpack.unpackb(c)["path"] for c in frame_commands(frames[-1]["poses"])]
    assert "/meshcat/world/cob3-4/tray_link" in tray_paths
    # The tray turned up during the step: its pose differs between the first and the last frame.
    assert frames[0]["poses"]["cob3-4/tray_link"][3:] != pytest.approx(frames[-1]["poses"]["cob3-4/tray_link"][3:])
