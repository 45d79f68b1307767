"""Turns a recording into a meshcat scene plus animation and writes a self-contained HTML replay.

No meshcat server is started: a ``Visualizer`` is given a window object that only records the msgpack
commands it is sent, and the page is meshcat's own viewer (``main.min.js``, inlined, so it works
offline) followed by a script that feeds it those commands synchronously, in order. The same commands
can be streamed to a live viewer over a websocket.

The page is made to be read: the camera starts on the robot and follows it (an overview of the whole
map is one click away), each plan step's caption shows while it plays ("step 7 of 14: press-button
button1 with the right arm"), a time line under the scene marks the steps (failed ones in red), each
door's leaf is coloured by its state and labelled ("door1: open until t=90 s"), small markers show where
the grippers touch an object, a button or furniture while they touch it, a floor slab lies under
everything, and meshcat's axes marker and grid are hidden."""

from __future__ import annotations

import base64
import html
import json
import re
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import umsgpack

with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq API; we use no server
    warnings.simplefilter("ignore", DeprecationWarning)
    import meshcat
    import meshcat.geometry as mg
    from meshcat.animation import Animation, AnimationClip

from .geometry import FloatArray, rotation_from_quaternion
from .recording import DOOR_COLOURS, MAX_CONTACTS, Recording, StepMark, VisualShape

VIEWER_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"
FOLLOW_OFFSET = (-1.3, -2.2, 1.4)  # m: the camera behind-left of and above the robot, the robot large in frame
FOLLOW_HEIGHT = 0.7  # m: the camera looks at the robot's middle, not its feet
OVERVIEW_OFFSET = (0.0, -7.5, 8.0)  # m: from the south and above, the whole experiment in view
GROUND_MARGIN = 3.0  # m of ground slab beyond everything the scene shows
GROUND_COLOUR = (0.45, 0.45, 0.43, 1.0)
CONTACT_COLOUR = 0xFF2BD6  # the contact markers: magenta, seen through what is in front of them
CONTACT_RADIUS = 0.018  # m
CONTACTS_NODE = "replay-contacts"
_ARM = re.compile(r"(?:^|[-_])(?:arm[-_]?(left|right)|(left|right)[-_]?arm)(?:$|[-_])", re.IGNORECASE)


def caption(mark: StepMark) -> str:
    """What a person reads while a step plays: ``step 7 of 14: press-button button1 with the left arm``
    (the operator without its ``!``, its arguments, an arm named as the left or right arm, the robot
    itself left out)."""
    op, *args = mark.step or ("?",)
    words, arm = [], None
    for arg in args:
        m = _ARM.search(arg)
        if m:
            arm = (m.group(1) or m.group(2)).lower()
        elif "robot" not in arg.lower():
            words.append(arg)
    text = f"step {mark.number} of {mark.total}: {op.lstrip('!')}"
    if words:
        text += " " + (" to ".join(words) if op == "!move-to" and len(words) == 2 else " ".join(words))
    if arm:
        text += f" with the {arm} arm"
    if mark.outcome == "failed":
        text += " (failed)"
    return text


def robot_node(recording: Recording) -> str | None:
    """The node the follow camera keeps in view: the robot's base link (``<robot>/base``)."""
    names = [n.name for n in recording.nodes] or (list(recording.frames[0]) if recording.frames else [])
    bases = [n for n in names if n.endswith("/base")]
    return bases[0] if bases else None


def _targets(recording: Recording) -> tuple[tuple[float, float, float], tuple[float, float, float] | None]:
    """The overview's target (the middle of the scene) and the follow camera's (the robot at the start)."""
    firsts = list(recording.frames[0].values()) if recording.frames else [(0.0, 0.0, 0.0)]
    xs, ys = [p[0] for p in firsts], [p[1] for p in firsts]
    overview = ((min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2, 0.0)
    base = robot_node(recording)
    if base is None or not recording.frames or base not in recording.frames[0]:
        return overview, None
    x, y, _ = recording.frames[0][base][:3]
    return overview, (float(x), float(y), FOLLOW_HEIGHT)


class CommandCapture:
    """Stands in for meshcat's ``ViewerWindow``: keeps each command's msgpack bytes."""

    def __init__(self) -> None:
        self.commands: list[bytes] = []

    def send(self, command: Any) -> None:  # a meshcat.commands object (meshcat is untyped)
        self.commands.append(umsgpack.packb(command.lower()))


def _matrix(position: Sequence[float], quaternion: Sequence[float]) -> FloatArray:
    m = np.eye(4)
    m[:3, :3] = rotation_from_quaternion(quaternion)
    m[:3, 3] = position
    return m


_Y_TO_Z = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1.0]])  # three.js cylinders run along y


def _geometry(shape: VisualShape) -> tuple[Any, FloatArray | None]:
    """meshcat's geometry for a shape (None when meshcat cannot show it) and the fix-up transform."""
    if shape.kind == "box":
        return mg.Box(list(shape.dimensions)), np.eye(4)
    if shape.kind == "sphere":
        return mg.Sphere(shape.dimensions[0]), np.eye(4)
    if shape.kind in ("cylinder", "capsule"):
        length, radius = shape.dimensions
        return mg.Cylinder(length, radius), _Y_TO_Z
    if shape.kind == "mesh" and shape.mesh:
        suffix = Path(shape.mesh).suffix.lower()
        reader = {".obj": mg.ObjMeshGeometry, ".stl": mg.StlMeshGeometry, ".dae": mg.DaeMeshGeometry}.get(suffix)
        if reader is None:
            return None, None
        scale = np.diag([*shape.dimensions[:3], 1.0]) if len(shape.dimensions) >= 3 else np.eye(4)
        return reader.from_file(shape.mesh), scale
    return None, None


def _material(rgba: Sequence[float]) -> mg.MeshLambertMaterial:
    r, g, b, a = (float(c) for c in rgba)
    colour = (int(r * 255) << 16) | (int(g * 255) << 8) | int(b * 255)
    return mg.MeshLambertMaterial(color=colour, opacity=a, transparent=a < 1.0)


def scene_commands(
    recording: Recording,
    *,
    animate: bool = True,
    view: str = "follow",
    camera_target: tuple[float, float, float] | None = None,
    camera_offset: tuple[float, float, float] | None = None,
) -> list[bytes]:
    """meshcat commands that build the scene (objects, first poses, ground, camera) and, if ``animate``,
    play the recording. Without the animation it is the start of a live view that ``frame_commands``
    then moves. ``view``: "follow" frames the robot where it starts (the default; "overview" when the
    scene has no robot), "overview" the whole scene; ``camera_target``/``camera_offset`` override."""
    if view not in ("follow", "overview"):
        raise ValueError(f"view must be 'follow' or 'overview', not {view!r}")
    capture = CommandCapture()
    vis = meshcat.Visualizer(window=capture)
    root = vis["world"]
    for node in recording.nodes:
        for k, shape in enumerate(node.shapes):
            geometry, fix = _geometry(shape)
            if geometry is None or fix is None:
                continue
            child = root[node.name][f"shape{k}"]
            child.set_object(geometry, _material(shape.colour))
            child.set_transform(_matrix(shape.position, shape.orientation) @ fix)
    if recording.frames:
        first = recording.frames[0]
        for name, pose in first.items():
            root[name].set_transform(_matrix(pose[:3], pose[3:]))
        _ground(recording, root)
        _contact_markers(root)
        if animate:
            vis.set_animation(animation(recording, root.path), play=True, repetitions=1)
    # The viewer's orbit controls look at the origin: shift the scene so that what is looked at (the
    # robot, or the scene's middle) is there. meshcat's grid would sit mid-scene and its axes marker at
    # the origin, on the robot: both hidden.
    overview, follow = _targets(recording)
    if view == "follow" and follow is not None:
        target, offset = follow, FOLLOW_OFFSET
    else:
        target, offset = overview, OVERVIEW_OFFSET
    target = camera_target or target
    offset = camera_offset or offset
    shift = np.eye(4)
    shift[:3, 3] = [-c for c in target]
    root.set_transform(shift)
    vis["/Grid"].set_property("visible", False)
    vis["/Axes"].set_property("visible", False)
    ox, oy, oz = offset
    vis["/Cameras/default/rotated/<object>"].set_property("position", [ox, oz, -oy])
    return capture.commands


def _ground(recording: Recording, root: Any) -> None:
    """A slab under everything the first frame places (and a margin), just below the world's floor: no
    gap under a wall at the map's edge, nothing seen from below."""
    points = np.array([p[:3] for p in recording.frames[0].values()], dtype=float)
    lo, hi = points.min(axis=0) - GROUND_MARGIN, points.max(axis=0) + GROUND_MARGIN
    size = [float(hi[0] - lo[0]), float(hi[1] - lo[1]), 0.01]
    m = np.eye(4)
    m[:3, 3] = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, -0.015]
    slab = root["replay-ground"]
    slab.set_object(mg.Box(size), _material(GROUND_COLOUR))
    slab.set_transform(m)


def _contact_markers(root: Any) -> None:
    """``MAX_CONTACTS`` small spheres, hidden; the page shows and places them where the grippers touch."""
    material = mg.MeshBasicMaterial(color=CONTACT_COLOUR, depthTest=False)
    for k in range(MAX_CONTACTS):
        marker = root[CONTACTS_NODE][f"c{k}"]
        marker.set_object(mg.Sphere(CONTACT_RADIUS), material)
        marker.set_property("visible", False)


def door_track(recording: Recording) -> dict[str, list[list[Any]]]:
    """Each door's state changes as the page reads them: ``[[time, state, label], ...]``."""
    return {name: [[c.time, c.state, c.label] for c in changes] for name, changes in recording.doors.items()}


def contact_track(recording: Recording) -> list[list[Any]]:
    """The contact points where they change: ``[[time, [[x, y, z], ...]], ...]`` (an empty list when the
    grippers stop touching), so a long run without contacts costs nothing."""
    out: list[list[Any]] = []
    previous: tuple[Any, ...] | None = None
    for t, points in zip(recording.times, recording.contacts):
        if points != previous:
            out.append([t, [list(p) for p in points]])
            previous = points
    return out


def frame_commands(poses: Mapping[str, Sequence[float]]) -> list[bytes]:
    """One frame of a live run (``{node: [x, y, z, qx, qy, qz, qw]}``, as the frame callback delivers it)
    as meshcat ``set_transform`` commands for a viewer whose scene came from ``scene_commands``."""
    capture = CommandCapture()
    root = meshcat.Visualizer(window=capture)["world"]
    for name, pose in poses.items():
        root[name].set_transform(_matrix(pose[:3], pose[3:]))
    return capture.commands


def animation(recording: Recording, root_path: Any) -> Animation:
    """One clip per node; a key only where the node starts or stops moving, so still bodies cost nothing."""
    anim = Animation(default_framerate=recording.rate)
    names = list(recording.frames[0]) if recording.frames else []
    for name in names:
        clip = AnimationClip(fps=recording.rate)
        previous: tuple[float, ...] | None = None
        held_key: tuple[int, Sequence[float]] | None = None  # the last unchanged frame: keyed if motion resumes
        for i, frame in enumerate(recording.frames):
            pose = frame.get(name)
            if pose is None:
                continue
            rounded = tuple(round(v, 4) for v in pose)
            if previous is not None and rounded == previous:
                held_key = (i, pose)
                continue
            if held_key is not None:
                _key(clip, *held_key)
                held_key = None
            _key(clip, i, pose)
            previous = rounded
        if held_key is not None:
            _key(clip, *held_key)
        anim.clips[root_path.append(name)] = clip
    return anim


def _key(clip: AnimationClip, frame: int, pose: Sequence[float]) -> None:
    clip.set_property(frame, "position", "vector3", [float(v) for v in pose[:3]])
    clip.set_property(frame, "quaternion", "quaternion", [float(v) for v in pose[3:]])


def _script_json(value: Any) -> str:
    """JSON safe inside a <script> element."""
    return json.dumps(value).replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def write_replay_html(recording: Recording, *, title: str = "Simulation replay", view: str = "follow") -> str:
    """A self-contained page: meshcat's viewer plus the scene and its animation (plays on load), the
    step captions, a time line of the steps and a follow / overview switch."""
    commands = scene_commands(recording, view=view)
    encoded = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in commands)
    viewer_js = VIEWER_JS.read_text(encoding="utf-8").replace("</script>", "<\\/script>")
    overview, follow = _targets(recording)
    robot = robot_node(recording)
    duration = max(recording.duration, max((m.ended_at for m in recording.steps), default=0.0))
    config = {
        "duration": duration,
        "steps": [
            {"start": m.started_at, "end": m.ended_at, "caption": caption(m), "failed": m.outcome == "failed"}
            for m in recording.steps
        ],
        "robot": robot.split("/") if follow is not None and robot is not None else None,
        "view": view if follow is not None else "overview",
        "follow": {"target": follow, "offset": FOLLOW_OFFSET},
        "overview": {"target": overview, "offset": OVERVIEW_OFFSET},
        "doors": door_track(recording),
        "doorColours": DOOR_COLOURS,
        "contacts": contact_track(recording),
        "contactsNode": CONTACTS_NODE,
    }
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>
body {{ margin: 0; font-family: sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#replay-caption {{ position: absolute; left: 50%; top: 12px; transform: translateX(-50%); max-width: 80vw;
  padding: 6px 14px; border-radius: 6px; background: rgba(0, 0, 0, 0.72); color: #fff; font-size: 18px;
  pointer-events: none; }}
#replay-caption:empty {{ display: none; }}
#replay-timeline {{ position: absolute; left: 12px; right: 12px; bottom: 12px; height: 18px;
  background: rgba(0, 0, 0, 0.45); border-radius: 4px; }}
#replay-timeline .step {{ position: absolute; top: 2px; bottom: 2px; background: #4f8fd6;
  border-left: 2px solid #fff; box-sizing: border-box; }}
#replay-timeline .step.failed {{ background: #d64f4f; }}
#replay-cursor {{ position: absolute; top: -3px; bottom: -3px; width: 3px; background: #ffd84a; }}
#replay-views {{ position: absolute; left: 12px; bottom: 40px; }}
#replay-views button {{ font-size: 14px; padding: 3px 8px; }}
#replay-views button[aria-pressed="true"] {{ font-weight: bold; }}
#replay-doors {{ position: absolute; right: 12px; top: 30px; margin: 0; padding: 4px 10px; list-style: none;
  border-radius: 6px; background: rgba(0, 0, 0, 0.6); color: #fff; font-size: 15px; pointer-events: none; }}
#replay-doors:empty {{ display: none; }}
#replay-doors .swatch {{ display: inline-block; width: 10px; height: 10px; margin-right: 6px; border-radius: 2px; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="replay-views" role="group" aria-label="Camera">
<button type="button" data-view="follow">Follow the robot</button>
<button type="button" data-view="overview">Overview</button>
</div>
<div id="replay-caption" role="status" aria-live="polite"></div>
<ul id="replay-doors" aria-label="Doors"></ul>
<div id="replay-timeline" role="img" aria-label="Time line of the plan steps"><div id="replay-cursor"></div></div>
<script>{viewer_js}</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
window.meshcatViewer = viewer;
(function () {{
  function bytes(b64) {{
    var bin = atob(b64), out = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }}
  var commands = [
{encoded}
  ];
  for (var i = 0; i < commands.length; i++) viewer.handle_command_bytearray(bytes(commands[i]));
  var config = {_script_json(config)};
  var caption = document.getElementById("replay-caption");
  var timeline = document.getElementById("replay-timeline");
  var cursor = document.getElementById("replay-cursor");
  var span = config.duration > 0 ? config.duration : 1;
  config.steps.forEach(function (s) {{
    var mark = document.createElement("div");
    mark.className = "step" + (s.failed ? " failed" : "");
    mark.style.left = (100 * s.start / span) + "%";
    mark.style.width = Math.max(0.2, 100 * (s.end - s.start) / span) + "%";
    mark.title = s.caption;
    timeline.appendChild(mark);
  }});
  if (!config.steps.length) timeline.style.display = "none";
  var root = viewer.scene_tree.find(["meshcat", "world"]).object;
  var base = config.robot ? viewer.scene_tree.find(["meshcat", "world"].concat(config.robot)).object : null;
  var view = config.view, shown = -1, clock = 0;
  // Doors: a line each ("door1: open until t=90 s"), the leaf coloured by its state.
  var doorList = document.getElementById("replay-doors"), doors = [];
  Object.keys(config.doors).sort().forEach(function (name) {{
    var item = document.createElement("li");
    var swatch = document.createElement("span"), text = document.createElement("span");
    swatch.className = "swatch";
    item.dataset.door = name;
    item.appendChild(swatch);
    item.appendChild(text);
    doorList.appendChild(item);
    var node = viewer.scene_tree.find(["meshcat", "world", name]);
    doors.push({{name: name, changes: config.doors[name], item: item, swatch: swatch, text: text,
                object: node ? node.object : null, shown: null}});
  }});
  function latest(changes, t) {{
    var k = -1;
    for (var i = 0; i < changes.length; i++) if (changes[i][0] <= t + 1e-6) k = i;
    return k;
  }}
  function showDoors(t) {{
    doors.forEach(function (d) {{
      var k = Math.max(latest(d.changes, t), 0), change = d.changes[k];
      if (!change || d.shown === k) return;
      d.shown = k;
      var colour = config.doorColours[change[1]];
      d.item.dataset.state = change[1];
      d.text.textContent = d.name + ": " + change[2];
      d.swatch.style.background = "#" + ("000000" + colour.toString(16)).slice(-6);
      if (d.object) d.object.traverse(function (o) {{
        if (o.material && o.material.color) o.material.color.setHex(colour);
      }});
      viewer.set_dirty();
    }});
  }}
  // Contacts: markers where the grippers touch something, while they touch it.
  var markers = [], shownContacts = -2;
  var markerNodes = viewer.scene_tree.find(["meshcat", "world", config.contactsNode]).children;
  for (var m = 0; markerNodes["c" + m]; m++) {{
    markerNodes["c" + m].object.renderOrder = 999;
    markers.push(markerNodes["c" + m].object);
  }}
  function showContacts(t) {{
    var k = latest(config.contacts, t);
    if (k === shownContacts) return;
    shownContacts = k;
    var points = k >= 0 ? config.contacts[k][1] : [];
    markers.forEach(function (o, i) {{
      o.visible = i < points.length;
      if (o.visible) o.position.set(points[i][0], points[i][1], points[i][2]);
    }});
    viewer.set_dirty();
  }}
  function place(name) {{
    var o = config[name].offset, t = config[name].target;
    viewer.camera.position.set(o[0], o[2], -o[1]);
    viewer.controls.target.set(0, 0, 0);
    viewer.controls.update();
    root.position.set(-t[0], -t[1], -t[2]);
    viewer.set_dirty();
  }}
  function setView(name) {{
    if (name === "follow" && !base) name = "overview";
    view = name;
    document.querySelectorAll("#replay-views button").forEach(function (b) {{
      b.setAttribute("aria-pressed", String(b.dataset.view === view));
    }});
    place(view);
  }}
  document.querySelectorAll("#replay-views button").forEach(function (b) {{
    b.addEventListener("click", function () {{ setView(b.dataset.view); }});
  }});
  function now() {{
    var a = viewer.animator;
    if (a && a.playing) clock = a.time;  // after the end meshcat rewinds: the clock stays at the end
    return clock;
  }}
  function stepAt(t) {{
    var k = -1;
    for (var i = 0; i < config.steps.length; i++) if (config.steps[i].start <= t + 1e-6) k = i;
    return config.steps.length ? Math.max(k, 0) : -1;
  }}
  function tick() {{
    var t = now(), k = stepAt(t);
    if (k !== shown) {{
      shown = k;
      caption.textContent = k >= 0 ? config.steps[k].caption : "";
    }}
    cursor.style.left = (100 * Math.min(t, span) / span) + "%";
    showDoors(t);
    showContacts(t);
    if (view === "follow" && base) {{
      var p = base.position, z = config.follow.target[2];
      root.position.set(root.position.x + (-p.x - root.position.x) * 0.15,
                        root.position.y + (-p.y - root.position.y) * 0.15, -z);
      viewer.set_dirty();
    }}
    requestAnimationFrame(tick);
  }}
  window.replayConfig = config;
  window.replaySetView = setView;
  window.replayCaption = function () {{ return caption.textContent; }};
  window.replayDoorStates = function () {{
    return doors.map(function (d) {{ return d.text.textContent; }});
  }};
  window.replayContacts = function () {{  // the contact markers shown now, where they are
    return markers.filter(function (o) {{ return o.visible; }}).map(function (o) {{
      return [o.position.x, o.position.y, o.position.z];
    }});
  }};
  window.replayShowTime = function (t) {{  // pause and show the scene, caption and camera at time t
    var a = viewer.animator;
    if (a.playing) a.pause();
    a.seek(t);
    clock = t;
    if (view === "follow" && base) root.position.set(-base.position.x, -base.position.y, -config.follow.target[2]);
    showDoors(t);
    showContacts(t);
    viewer.set_dirty();
  }};
  setView(view);
  tick();
  window.replayDuration = {recording.duration!r};
  window.replayReady = true;
}})();
</script>
</body>
</html>
"""
