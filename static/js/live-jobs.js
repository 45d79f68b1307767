// Live job pages. The dashboard (<table id="jobs" data-live="/ws/jobs/">) and a job's page
// (<div id="job-page" data-live="/ws/jobs/ID/">) listen on a websocket: the dashboard gets every job
// its user may see as it is created and while it runs (new rows appear, no reload); a job's page gets
// its status and progress, and while it simulates the scene and frames of the live 3D viewer
// (live-viewer.js); when the job ends its result is shown (tables and links) and its recorded replay
// plays. Without a websocket (a WSGI-only server) both pages poll the JSON views instead.
(function () {
  "use strict";

  function socketUrl(path) {
    return (window.location.protocol === "https:" ? "wss://" : "ws://") + window.location.host + path;
  }

  function el(tag, attrs, text) {
    var node = document.createElement(tag);
    Object.keys(attrs || {}).forEach(function (k) { node.setAttribute(k, attrs[k]); });
    if (text !== undefined && text !== null) node.textContent = text;
    return node;
  }

  // Opens the socket; calls onmessage(data) for each JSON message; fallback() when the socket cannot
  // be used (never opened, or closed by the server); reconnects after a lost connection.
  function listen(path, onmessage, fallback) {
    var opened = false, tries = 0;
    function open() {
      var ws;
      try { ws = new WebSocket(socketUrl(path)); } catch (e) { fallback(); return; }
      ws.onopen = function () { opened = true; tries = 0; };
      ws.onmessage = function (event) {
        var data;
        try { data = JSON.parse(event.data); } catch (e) { return; }
        onmessage(data);
      };
      ws.onclose = function (event) {
        if (event.code === 4403 || event.code === 4404) { fallback(); return; }
        if (!opened || tries >= 5) { fallback(); return; }
        tries += 1;
        window.setTimeout(open, 1000 * tries);
      };
      window.liveSocket = ws;
    }
    open();
  }

  function subjectsText(subjects) {
    return (subjects || []).map(function (s) { return s.role + " " + s.name; }).join(" · ");
  }

  // ---------------------------------------------------------------- the dashboard

  function dashboard(table) {
    var body = table.querySelector("tbody");
    var statusFilter = table.getAttribute("data-status") || "";
    var kindFilter = table.getAttribute("data-kind") || "";
    var showWorker = table.getAttribute("data-show-worker") === "1";
    window.liveDashboard = {updates: 0, added: 0};

    function cell(row, name) { return row.querySelector('[data-cell="' + name + '"]'); }

    function newRow(job) {
      var row = el("tr", {"data-job": String(job.id)});
      var id = el("td", {"data-cell": "id"});
      id.appendChild(el("a", {href: job.url}, String(job.id)));
      row.appendChild(id);
      row.appendChild(el("td", {"data-cell": "kind"}, job.kind));
      var about = el("td", {"data-cell": "about"});
      row.appendChild(about);
      row.appendChild(el("td", {"data-cell": "status", "class": "status"}));
      var progress = el("td", {"data-cell": "progress", "class": "progress"});
      progress.appendChild(el("progress", {max: "1", value: "0"}));
      progress.appendChild(document.createTextNode(" "));
      progress.appendChild(el("span"));
      row.appendChild(progress);
      row.appendChild(el("td", {"data-cell": "by"}, job.created_by || "—"));
      row.appendChild(el("td", {"data-cell": "created"}, (job.created_at || "").replace("T", " ").slice(0, 19)));
      if (showWorker) row.appendChild(el("td", {"data-cell": "worker", "class": "muted"}, job.worker || ""));
      return row;
    }

    function update(job) {
      if ((statusFilter && job.status !== statusFilter) || (kindFilter && job.kind !== kindFilter)) {
        var gone = body.querySelector('tr[data-job="' + job.id + '"]');
        if (gone && statusFilter) gone.remove();
        return;
      }
      var row = body.querySelector('tr[data-job="' + job.id + '"]');
      if (!row) {
        var empty = body.querySelector("tr.empty");
        if (empty) empty.remove();
        row = newRow(job);
        var rows = body.querySelectorAll("tr[data-job]"), before = null;
        for (var i = 0; i < rows.length; i++) {
          if (parseInt(rows[i].getAttribute("data-job"), 10) < job.id) { before = rows[i]; break; }
        }
        body.insertBefore(row, before);
        window.liveDashboard.added += 1;
      }
      var about = cell(row, "about");
      if (about) {
        about.textContent = "";
        (job.subjects || []).forEach(function (s, k) {
          if (k) about.appendChild(document.createTextNode(" · "));
          about.appendChild(el("span", {"class": "muted"}, s.role + " "));
          about.appendChild(el("span", {title: s.iri}, s.name));
        });
      }
      var status = cell(row, "status");
      status.textContent = job.status;
      status.className = "status status-" + job.status;
      var bar = row.querySelector("progress");
      if (bar) bar.value = job.progress;
      var message = row.querySelector(".progress span");
      if (message) message.textContent = job.progress_message || "";
      if (showWorker && cell(row, "worker")) cell(row, "worker").textContent = job.worker || "";
      window.liveDashboard.updates += 1;
    }

    var polling = false;
    function poll() {
      fetch(table.getAttribute("data-poll-url"), {headers: {"Accept": "application/json"}})
        .then(function (r) { return r.ok ? r.json() : null; })
        .then(function (data) {
          if (data) data.jobs.slice().reverse().forEach(update);
          window.setTimeout(poll, 3000);
        })
        .catch(function () { window.setTimeout(poll, 5000); });
    }
    listen(table.getAttribute("data-live"), function (data) {
      if (data.type === "hello") table.setAttribute("data-live-state", "open");
      if (data.type === "job" && data.job) update(data.job);
    }, function () {
      table.setAttribute("data-live-state", "polling");
      if (!polling) { polling = true; poll(); }
    });
  }

  // ---------------------------------------------------------------- a job's page

  function jobPage(root) {
    var viewer = null, polling = false, finished = root.getAttribute("data-finished") === "1";
    var viewerBox = document.getElementById("live-viewer");
    var live = document.getElementById("live");

    function info(v) {
      var t = document.getElementById("live-time"), n = document.getElementById("live-frames");
      var l = document.getElementById("live-latency");
      if (t) t.textContent = v.time.toFixed(1);
      if (n) n.textContent = String(v.frames);
      if (l && v.latency !== null) l.textContent = (v.latency * 1000).toFixed(0) + " ms";
    }

    function ensureViewer() {
      if (!viewer) {
        viewer = new window.LiveViewer(viewerBox, root.getAttribute("data-meshcat"));
        viewer.onupdate = info;
        var buttons = document.querySelectorAll("[data-live-view]");
        viewer.onview = function (v) {  // the camera buttons say which view is on
          buttons.forEach(function (b) { b.setAttribute("aria-pressed", String(b.getAttribute("data-live-view") === v.view)); });
        };
        buttons.forEach(function (b) {
          b.addEventListener("click", function () { viewer.setView(b.getAttribute("data-live-view")); });
        });
        window.liveViewer = viewer;
      }
      return viewer;
    }

    function renderResult(job) {
      var box = document.getElementById("job-result");
      if (!box) return;
      box.textContent = "";
      if (job.error) {
        var err = el("div", {"class": "error-box", id: "job-error"});
        err.appendChild(el("pre", {}, job.error));
        box.appendChild(err);
      }
      if (job.result_rows && job.result_rows.length) {
        box.appendChild(el("h2", {}, "Result"));
        var table = el("table", {"class": "grid result", id: "result"});
        var tbody = el("tbody");
        job.result_rows.forEach(function (r) {
          var tr = el("tr");
          tr.appendChild(el("th", {scope: "row"}, r[0]));
          tr.appendChild(el("td", {}, r[1]));
          tbody.appendChild(tr);
        });
        table.appendChild(tbody);
        box.appendChild(table);
      }
      if (job.links && job.links.length) {
        var p = el("p", {"class": "actions"});
        job.links.forEach(function (link, k) {
          p.appendChild(el("a", {"class": "button" + (k === 0 ? " primary" : ""), href: link[1]}, link[0]));
          p.appendChild(document.createTextNode(" "));
        });
        box.appendChild(p);
      }
    }

    function showReplay(url) {
      var section = document.getElementById("replay-section");
      if (!section || !url) return;
      var frame = document.getElementById("replay");
      if (frame.getAttribute("src") !== url) frame.setAttribute("src", url);
      section.hidden = false;
      if (live) live.hidden = true;  // the recorded replay takes the live viewer's place
    }

    function update(job) {
      var status = document.getElementById("job-status");
      status.textContent = job.status;
      status.className = "status status-" + job.status;
      var bar = document.getElementById("job-progress");
      if (bar) bar.value = job.progress;
      var message = document.getElementById("job-progress-message");
      if (message) message.textContent = job.progress_message || "";
      var ran = document.getElementById("job-ran");
      if (ran && job.started_at) {
        ran.textContent = job.started_at.slice(11, 19) + " – " + (job.finished_at ? job.finished_at.slice(11, 19) : "…");
      }
      if (job.finished) {
        var cancel = document.getElementById("job-cancel");
        if (cancel) cancel.remove();
        if (!finished) renderResult(job);
        finished = true;
        root.setAttribute("data-finished", "1");
        showReplay(job.replay);
      }
    }

    function poll() {
      fetch(root.getAttribute("data-json"), {headers: {"Accept": "application/json"}})
        .then(function (r) { return r.ok ? r.json() : null; })
        .then(function (job) {
          if (job) update(job);
          if (!finished) window.setTimeout(poll, 2000);
        })
        .catch(function () { if (!finished) window.setTimeout(poll, 4000); });
    }

    if (finished) return;  // the page was rendered with the outcome and the replay
    listen(root.getAttribute("data-live"), function (data) {
      if (data.type === "job" && data.job) {
        root.setAttribute("data-live-state", "open");
        update(data.job);
      } else if (data.type === "scene" && typeof data.url === "string") {
        // the scene (megabytes with a real robot's meshes) comes over HTTP, not the websocket
        if (live) live.hidden = false;
        var v = ensureViewer();
        v.ready = false;  // frames that come meanwhile wait for the scene
        fetch(data.url, {headers: {"Accept": "application/json"}, credentials: "same-origin"})
          .then(function (r) { return r.ok ? r.json() : null; })
          .then(function (scene) { if (scene && Array.isArray(scene.commands)) v.scene(scene.commands); })
          .catch(function () { if (live) live.setAttribute("data-scene", "unavailable"); });
      } else if (data.type === "frames" && Array.isArray(data.frames)) {
        ensureViewer().apply(data.frames);
      } else if (data.type === "simulation-end" && live) {
        live.setAttribute("data-ended", "1");
      }
    }, function () {
      root.setAttribute("data-live-state", "polling");
      if (!polling && !finished) { polling = true; poll(); }
    });
  }

  document.addEventListener("DOMContentLoaded", function () {
    var table = document.querySelector("table#jobs[data-live]");
    if (table) dashboard(table);
    var page = document.getElementById("job-page");
    if (page && page.getAttribute("data-live")) jobPage(page);
  });
})();
