// The live 3D viewer: meshcat's own browser viewer (served by the site at /live/meshcat.js, the file the
// recorded replays inline), fed over the job's websocket. The worker sends the scene once (meshcat
// commands, msgpack, base64) and then frames: {time, poses: {node: [x, y, z, qx, qy, qz, qw]}, sent}
// holding the nodes that moved; each pose becomes a set_transform of /meshcat/world/<node>.
// A frame may also carry doors: {door: [state, label, "rrggbb"]} (the leaf is coloured by its state) and
// contacts: [[x, y, z], ...] (where the grippers touch something: the scene's /meshcat/world/replay-contacts/c<k>
// markers are shown there), as the recorded replays show them.
// The camera follows the robot (its "<robot>/base" node stays where the scene framed it: the scene's
// own camera) or shows an overview of the whole scene (the ground slab, /meshcat/world/replay-ground);
// setView("follow" | "overview") switches, and buttons with data-live-view call it.
// window.liveViewer tells tests and curious people what arrived (frames, simulated time, latency).
(function () {
  "use strict";

  var loading = null;

  function loadMeshcat(src) {
    if (window.MeshCat) return Promise.resolve();
    if (!loading) {
      loading = new Promise(function (resolve, reject) {
        var script = document.createElement("script");
        script.src = src;
        script.onload = function () { resolve(); };
        script.onerror = function () { reject(new Error("cannot load the meshcat viewer")); };
        document.head.appendChild(script);
      });
    }
    return loading;
  }

  function bytes(b64) {
    var bin = window.atob(b64), out = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
    return out;
  }

  // A pose as the column-major 4x4 matrix three.js (and meshcat's set_transform) expects.
  function matrix(p) {
    var x = p[3], y = p[4], z = p[5], w = p[6];
    var n = Math.sqrt(x * x + y * y + z * z + w * w) || 1;
    x /= n; y /= n; z /= n; w /= n;
    return new Float32Array([
      1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
      2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
      2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
      p[0], p[1], p[2], 1
    ]);
  }

  function LiveViewer(container, meshcatSrc) {
    this.container = container;
    this.meshcatSrc = meshcatSrc;
    this.viewer = null;
    this.ready = false;
    this.pending = [];      // frames that came while the viewer was loading
    this.frames = 0;        // frames applied
    this.time = 0;          // simulated time of the last frame
    this.firstTime = null;  // simulated time of the first frame received
    this.latency = null;    // seconds between the worker sending the last frame and the page applying it
    this.maxLatency = 0;
    this.poses = {};        // the last pose of every node
    this.doors = {};        // the last state of every door: {door: [state, label, colour]}
    this.contacts = [];     // the contact points shown now
    this.view = "follow";   // "follow" (the robot stays in frame) or "overview" (the whole scene)
    this.robot = null;      // the node the follow camera keeps in view ("<robot>/base"), if any
    this.framing = null;    // the cameras: {follow: {shift, camera}, overview: {shift, camera}}
    this.onupdate = null;
    this.onview = null;
  }

  LiveViewer.prototype.scene = function (commands) {
    var self = this;
    self.ready = false;
    return loadMeshcat(self.meshcatSrc).then(function () {
      if (!self.viewer) {
        self.viewer = new window.MeshCat.Viewer(self.container);
      }
      for (var i = 0; i < commands.length; i++) self.viewer.handle_command_bytearray(bytes(commands[i]));
      self.frame();
      self.ready = true;
      var pending = self.pending;
      self.pending = [];
      self.apply(pending);
    });
  };

  LiveViewer.prototype.apply = function (frames) {
    if (!this.ready) {
      Array.prototype.push.apply(this.pending, frames);
      return;
    }
    var now = Date.now() / 1000;
    for (var i = 0; i < frames.length; i++) {
      var frame = frames[i], poses = frame.poses || {};
      for (var name in poses) {
        if (!Object.prototype.hasOwnProperty.call(poses, name)) continue;
        var pose = poses[name];
        if (!Array.isArray(pose) || pose.length !== 7) continue;
        this.viewer.handle_command({type: "set_transform", path: "/meshcat/world/" + name, matrix: matrix(pose)});
        this.poses[name] = pose;
      }
      if (frame.doors && typeof frame.doors === "object") this.showDoors(frame.doors);
      if (Array.isArray(frame.contacts)) this.showContacts(frame.contacts);
      if (typeof frame.time === "number") {
        this.time = frame.time;
        if (this.firstTime === null && !frame.catch_up) this.firstTime = frame.time;
      }
      if (this.robot && poses[this.robot]) this.follow();
      if (!frame.catch_up) {
        this.frames += 1;
        if (typeof frame.sent === "number") {
          this.latency = Math.max(0, now - frame.sent);
          this.maxLatency = Math.max(this.maxLatency, this.latency);
        }
      }
    }
    if (this.onupdate) this.onupdate(this);
  };

  // The two cameras, read off the scene as its commands left it: "follow" is the scene's own framing (the
  // robot where it starts, the world shifted so that it is at the orbit's centre), "overview" looks at
  // the middle of the ground slab from far enough away for all of it to be in view.
  LiveViewer.prototype.frame = function () {
    var world = this.viewer.scene_tree.find(["meshcat", "world"]);
    var root = world.object, camera = this.viewer.camera.position;
    this.robot = null;
    var names = Object.keys(world.children).sort();
    for (var i = 0; i < names.length && !this.robot; i++) {
      if (world.children[names[i]].children.base) this.robot = names[i] + "/base";
    }
    var follow = {shift: [root.position.x, root.position.y, root.position.z], camera: [camera.x, camera.y, camera.z]};
    var overview = follow;
    var ground = world.children["replay-ground"];
    var slab = ground && ground.object;
    if (slab) {
      var size = 10;
      slab.traverse(function (o) {
        if (o.geometry && o.geometry.parameters && o.geometry.parameters.width) {
          size = Math.max(o.geometry.parameters.width, o.geometry.parameters.height, o.geometry.parameters.depth);
        }
      });
      // The camera's frame is three.js's, y up: [east, up, south] of the middle.
      overview = {shift: [-slab.position.x, -slab.position.y, 0], camera: [0, 0.85 * size, 0.8 * size]};
    }
    this.framing = {follow: follow, overview: overview};
    this.setView(this.robot ? this.view : "overview");
  };

  LiveViewer.prototype.setView = function (name) {
    if (!this.viewer || !this.framing) {
      this.view = name;
      return;
    }
    if (name !== "overview" && name !== "follow") return;
    if (name === "follow" && !this.robot) name = "overview";
    this.view = name;
    var f = this.framing[name], root = this.viewer.scene_tree.find(["meshcat", "world"]).object;
    this.viewer.camera.position.set(f.camera[0], f.camera[1], f.camera[2]);
    this.viewer.controls.target.set(0, 0, 0);
    this.viewer.controls.update();
    root.position.set(f.shift[0], f.shift[1], f.shift[2]);
    this.follow();
    if (this.onview) this.onview(this);
  };

  // In follow mode the world moves under the camera so that the robot stays where the scene framed it.
  LiveViewer.prototype.follow = function () {
    if (this.view !== "follow" || !this.robot || !this.poses[this.robot]) {
      this.viewer.set_dirty();
      return;
    }
    var p = this.poses[this.robot], z = this.framing.follow.shift[2];
    this.viewer.scene_tree.find(["meshcat", "world"]).object.position.set(-p[0], -p[1], z);
    this.viewer.set_dirty();
  };

  // Where node `name` shows on the canvas, in normalised device coordinates (-1..1 across, for tests).
  LiveViewer.prototype.onScreen = function (name) {
    if (!this.viewer) return null;
    var node = this.viewer.scene_tree.find(("meshcat/world/" + name).split("/"));
    if (!node || !node.object) return null;
    var camera = this.viewer.camera;
    this.viewer.scene.updateMatrixWorld(true);
    camera.updateMatrixWorld(true);
    var v = node.object.getWorldPosition(node.object.position.clone());
    v.project(camera);
    return [v.x, v.y];
  };

  LiveViewer.prototype.showDoors = function (doors) {
    for (var name in doors) {
      if (!Object.prototype.hasOwnProperty.call(doors, name)) continue;
      var state = doors[name];
      if (!Array.isArray(state) || state.length < 3) continue;
      var before = this.doors[name];
      this.doors[name] = state;
      if (before && before[2] === state[2]) continue;
      var node = this.viewer.scene_tree.find(["meshcat", "world"].concat(name.split("/")));
      var colour = parseInt(state[2], 16);
      if (node && node.object && !isNaN(colour)) {
        node.object.traverse(function (o) { if (o.material && o.material.color) o.material.color.setHex(colour); });
      }
    }
    this.viewer.set_dirty();
  };

  LiveViewer.prototype.showContacts = function (points) {
    this.contacts = [];
    var markers = this.viewer.scene_tree.find(["meshcat", "world", "replay-contacts"]).children;
    for (var k = 0; markers["c" + k]; k++) {
      var node = markers["c" + k], p = points[k], shown = Array.isArray(p) && p.length === 3;
      node.object.visible = shown;
      if (shown) {
        node.object.position.set(p[0], p[1], p[2]);
        this.contacts.push(p);
      }
    }
    this.viewer.set_dirty();
  };

  // Where the viewer shows node `name` now (its three.js object's world position), for tests.
  LiveViewer.prototype.position = function (name) {
    if (!this.viewer) return null;
    var node = this.viewer.scene_tree.find(("meshcat/world/" + name).split("/"));
    if (!node || !node.object) return null;
    node.object.updateMatrixWorld(true);
    var e = node.object.matrix.elements;
    return [e[12], e[13], e[14]];
  };

  window.LiveViewer = LiveViewer;
})();
