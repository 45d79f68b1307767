/* RoboEarth KB: small progressive enhancements; every page works without this file. */
(function () {
  "use strict";

  // Forms that change history (revert, revoke) ask first.
  document.addEventListener("submit", function (event) {
    var form = event.target;
    var question = form.getAttribute("data-confirm");
    if (question && !window.confirm(question)) event.preventDefault();
  });

  // Put the caret on the line (and column) a parse error names, and scroll it into view.
  function gotoLine(textarea, line, column) {
    var lines = textarea.value.split("\n");
    var offset = 0;
    for (var i = 0; i < Math.min(line - 1, lines.length); i++) offset += lines[i].length + 1;
    var lineText = lines[Math.min(line - 1, lines.length - 1)] || "";
    var start = offset + Math.max(0, Math.min((column || 1) - 1, lineText.length));
    textarea.focus();
    textarea.setSelectionRange(start, offset + lineText.length);
    var lineHeight = parseFloat(window.getComputedStyle(textarea).lineHeight) || 18;
    textarea.scrollTop = Math.max(0, (line - 5) * lineHeight);
  }

  function editor() {
    return document.querySelector("textarea.source-editor");
  }

  document.addEventListener("click", function (event) {
    var button = event.target.closest("[data-goto-line]");
    if (!button || !editor()) return;
    gotoLine(editor(), parseInt(button.getAttribute("data-goto-line"), 10),
             parseInt(button.getAttribute("data-goto-column"), 10));
  });

  // Filter long entity lists (KnowRob defines over 800 classes) as the user types.
  document.addEventListener("input", function (event) {
    var input = event.target;
    var selector = input.getAttribute && input.getAttribute("data-filter-list");
    if (!selector) return;
    var needle = input.value.trim().toLowerCase();
    document.querySelectorAll(selector + " > li").forEach(function (item) {
      var haystack = (item.getAttribute("title") + " " + item.textContent).toLowerCase();
      item.hidden = needle !== "" && haystack.indexOf(needle) === -1;
    });
  });

  // Job dashboard: refresh status and progress of the listed jobs every two seconds while any is
  // unfinished (<table data-poll="URL"> with rows <tr data-job="ID">).
  function pollJobs(table) {
    fetch(table.getAttribute("data-poll"), {headers: {"Accept": "application/json"}})
      .then(function (response) { return response.ok ? response.json() : null; })
      .then(function (data) {
        if (!data) return;
        var busy = false;
        data.jobs.forEach(function (job) {
          var row = table.querySelector('tr[data-job="' + job.id + '"]');
          if (!row) return;
          var status = row.querySelector(".status");
          status.textContent = job.status;
          status.className = "status status-" + job.status;
          var bar = row.querySelector("progress");
          if (bar) bar.value = job.progress;
          var message = row.querySelector(".progress span");
          if (message) message.textContent = job.progress_message;
          busy = busy || job.status === "queued" || job.status === "running";
        });
        if (busy) window.setTimeout(function () { pollJobs(table); }, 2000);
      })
      .catch(function () { /* the page still shows the last known state */ });
  }

  document.addEventListener("DOMContentLoaded", function () {
    document.querySelectorAll("table[data-poll]").forEach(function (table) {
      window.setTimeout(function () { pollJobs(table); }, 2000);
    });
    // A page about something unfinished reloads itself (<... data-reload-after="MILLISECONDS">).
    var reloading = document.querySelector("[data-reload-after]");
    if (reloading) {
      window.setTimeout(function () { window.location.reload(); },
                        parseInt(reloading.getAttribute("data-reload-after"), 10) || 2000);
    }
    // Suggestions for a text input (<datalist data-for="INPUT_ID">).
    document.querySelectorAll("datalist[data-for]").forEach(function (list) {
      var input = document.getElementById(list.getAttribute("data-for"));
      if (input) input.setAttribute("list", list.id);
    });

    var error = document.getElementById("parse-error");
    var textarea = editor();
    if (error && textarea && error.getAttribute("data-line")) {
      gotoLine(textarea, parseInt(error.getAttribute("data-line"), 10),
               parseInt(error.getAttribute("data-column") || "1", 10));
    }
    // Tab indents inside the source editor instead of leaving it.
    if (textarea) {
      textarea.addEventListener("keydown", function (event) {
        if (event.key !== "Tab" || event.shiftKey || event.ctrlKey || event.metaKey) return;
        event.preventDefault();
        var start = textarea.selectionStart, end = textarea.selectionEnd;
        textarea.setRangeText("  ", start, end, "end");
      });
    }
  });
})();
