"""Turns a recording into a meshcat scene plus animation and writes a self-contained HTML replay.

No meshcat server is started: a ``Visualizer`` is given a window object that only records the msgpack
commands it is sent, and the page is meshcat's own viewer (``main.min.js``, inlined, so it works
offline) followed by a script that feeds it those commands synchronously, in order. The same commands
can be streamed to a live viewer over a websocket."""

from __future__ import annotations

import base64
import html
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
from .recording import Recording, VisualShape

VIEWER_JS = Path(meshcat.__file__).parent / "viewer" / "dist" / "main.min.js"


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
    camera_target: tuple[float, float, float] | None = None,
    camera_offset: tuple[float, float, float] = (0.0, -7.5, 8.0),
) -> list[bytes]:
    """meshcat commands that build the scene (objects, first poses, camera) and, if ``animate``, play the
    recording. Without the animation it is the start of a live view that ``frame_commands`` then moves."""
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
        if animate:
            vis.set_animation(animation(recording, root.path), play=True, repetitions=1)
    # The viewer's orbit controls look at the origin: shift the scene so that its middle is there, and
    # look from the south and above, the whole experiment in view. The grid would sit mid-scene: hidden.
    if camera_target is None:
        firsts = list(recording.frames[0].values()) if recording.frames else [(0.0, 0.0, 0.0)]
        xs, ys = [p[0] for p in firsts], [p[1] for p in firsts]
        camera_target = ((min(xs) + max(xs)) / 2, (min(ys) + max(ys)) / 2, 0.0)
    shift = np.eye(4)
    shift[:3, 3] = [-c for c in camera_target]
    root.set_transform(shift)
    vis["/Grid"].set_property("visible", False)
    ox, oy, oz = camera_offset
    vis["/Cameras/default/rotated/<object>"].set_property("position", [ox, oz, -oy])
    return capture.commands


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


def write_replay_html(recording: Recording, *, title: str = "Simulation replay") -> str:
    """A self-contained page: meshcat's viewer plus the scene and its animation (plays on load)."""
    commands = scene_commands(recording)
    encoded = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in commands)
    viewer_js = VIEWER_JS.read_text(encoding="utf-8").replace("</script>", "<\\/script>")
    return f"""<!DOCTYPE html>
<html>
<head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body {{ margin: 0; }} #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}</style>
</head>
<body>
<div id="meshcat-pane"></div>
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
  window.replayDuration = {recording.duration!r};
  window.replayReady = true;
}})();
</script>
</body>
</html>
"""
