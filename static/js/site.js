/* RoboEarth KB: copy buttons for IRIs and the foldable decomposition tree. Every page works without
   this file (the tree is drawn whole by the server; IRIs are in the title of each name). */
(function () {
  "use strict";

  // <button class="copy-iri" data-copy="IRI">: copy the IRI, say so for a moment.
  function copied(button, ok) {
    var before = button.textContent;
    button.textContent = ok ? "✓" : "!";
    button.setAttribute("data-copied", ok ? "yes" : "no");
    window.setTimeout(function () { button.textContent = before; button.removeAttribute("data-copied"); }, 1200);
  }

  function copyText(text) {
    if (navigator.clipboard && window.isSecureContext) return navigator.clipboard.writeText(text);
    return new Promise(function (resolve, reject) {
      var area = document.createElement("textarea");
      area.value = text;
      area.setAttribute("readonly", "");
      area.className = "offscreen";
      document.body.appendChild(area);
      area.select();
      var ok = false;
      try { ok = document.execCommand("copy"); } catch (e) { ok = false; }
      document.body.removeChild(area);
      if (ok) resolve(); else reject(new Error("copy refused"));
    });
  }

  document.addEventListener("click", function (event) {
    var button = event.target.closest && event.target.closest("button.copy-iri");
    if (!button) return;
    copyText(button.getAttribute("data-copy")).then(function () { copied(button, true); },
                                                    function () { copied(button, false); });
  });

  // The decomposition tree (<svg class="plan-tree">, planning/tree_svg.py): rows are laid out again
  // when a compound task is folded or the internal operators are hidden.
  function layout(svg) {
    var row = parseFloat(svg.getAttribute("data-row")) || 24;
    var indent = parseFloat(svg.getAttribute("data-indent")) || 22;
    var pad = parseFloat(svg.getAttribute("data-pad")) || 8;
    var hideInternal = svg.getAttribute("data-hide-internal") === "yes";
    var nodes = svg.querySelectorAll("g.node");
    var byKey = {}, shown = {}, rowOf = {}, n = 0;
    nodes.forEach(function (node) { byKey[node.getAttribute("data-node")] = node; });
    nodes.forEach(function (node) {
      var key = node.getAttribute("data-node"), parent = node.getAttribute("data-parent");
      var visible = !parent || (shown[parent] && byKey[parent].getAttribute("aria-expanded") !== "false");
      if (visible && hideInternal && node.classList.contains("internal")) visible = false;
      shown[key] = visible;
      node.style.display = visible ? "" : "none";
      if (!visible) return;
      rowOf[key] = n;
      var depth = parseInt(node.getAttribute("data-depth"), 10) || 0;
      node.setAttribute("transform", "translate(" + (pad + depth * indent) + " " + (pad + n * row) + ")");
      n += 1;
    });
    svg.querySelectorAll("path.edge").forEach(function (edge) {
      var key = edge.getAttribute("data-node"), node = byKey[key];
      var parent = node && node.getAttribute("data-parent");
      if (!shown[key] || !parent) { edge.style.display = "none"; return; }
      edge.style.display = "";
      var pdepth = parseInt(byKey[parent].getAttribute("data-depth"), 10) || 0;
      var depth = parseInt(node.getAttribute("data-depth"), 10) || 0;
      var px = pad + pdepth * indent + 5, py = pad + rowOf[parent] * row + row / 2 + 6;
      var x = pad + depth * indent, y = pad + rowOf[key] * row + row / 2;
      edge.setAttribute("d", "M" + px + " " + py + " V" + y + " H" + x);
    });
    var height = pad * 2 + row * n;
    var width = svg.getAttribute("width");
    svg.setAttribute("height", String(height));
    svg.setAttribute("viewBox", "0 0 " + width + " " + height);
  }

  function toggle(node) {
    var open = node.getAttribute("aria-expanded") !== "false";
    node.setAttribute("aria-expanded", open ? "false" : "true");
    node.classList.toggle("folded", open);
    layout(node.ownerSVGElement);
  }

  document.addEventListener("click", function (event) {
    var node = event.target.closest && event.target.closest("svg.plan-tree g.node.compound");
    if (node) { toggle(node); return; }
    var fold = event.target.closest && event.target.closest("[data-tree-fold]");
    if (fold) {
      var svg = document.getElementById(fold.getAttribute("data-tree-fold"));
      var depth = fold.getAttribute("data-depth");
      if (!svg) return;
      svg.querySelectorAll("g.node.compound").forEach(function (g) {
        var folded = depth !== "" && (parseInt(g.getAttribute("data-depth"), 10) || 0) >= parseInt(depth, 10) - 1;
        g.setAttribute("aria-expanded", folded ? "false" : "true");
        g.classList.toggle("folded", folded);
      });
      layout(svg);
    }
  });

  document.addEventListener("keydown", function (event) {
    if (event.key !== "Enter" && event.key !== " ") return;
    var node = event.target.closest && event.target.closest("svg.plan-tree g.node.compound");
    if (!node) return;
    event.preventDefault();
    toggle(node);
  });

  document.addEventListener("change", function (event) {
    var box = event.target;
    var id = box.getAttribute && box.getAttribute("data-tree-internal");
    if (!id) return;
    document.querySelectorAll(id === "*" ? "svg.plan-tree" : "#" + id).forEach(function (svg) {
      svg.setAttribute("data-hide-internal", box.checked ? "yes" : "no");
      layout(svg);
    });
  });

  document.addEventListener("DOMContentLoaded", function () {
    // the tree's switches work only with this script: show them
    document.querySelectorAll(".tree-controls[hidden]").forEach(function (p) { p.hidden = false; });
  });
})();
