// The structured recipe editor's JavaScript (progressive: the form works without it). Steps are
// dragged (or moved with the arrow keys on their handle) into order; a move or a constraint the
// ordering constraints forbid is refused as it is made, naming the constraint or the cycle; steps and
// constraints are added and removed in place; the capability verdicts of the draft are fetched from
// the page's JSON endpoint (nothing is saved) whenever the form changes.
(function () {
  "use strict";
  const form = document.getElementById("recipe-form");
  if (!form) return;
  const list = document.getElementById("recipe-steps");
  const orders = document.getElementById("recipe-orders");
  const message = document.getElementById("order-message");
  const stepCount = document.getElementById("step-count");
  const orderCount = document.getElementById("order-count");

  form.querySelectorAll(".js-only").forEach((el) => { el.hidden = false; });
  form.querySelectorAll(".no-js-only").forEach((el) => { el.hidden = true; });

  const steps = () => Array.from(list.querySelectorAll("li.recipe-step"));
  const keyOf = (li) => li.dataset.key;
  const nameOf = (key) => {
    const li = steps().find((s) => keyOf(s) === key);
    if (!li) return key;
    const label = li.querySelector(".step-label").value.trim();
    const action = li.querySelector(".step-action").value.trim();
    return label || (key.startsWith("new-") ? action : key.split(/[#/]/).pop()) || "a new step";
  };
  const constraints = () => Array.from(orders.querySelectorAll("li.recipe-order"))
    .map((li) => ({ li, before: li.querySelector(".order-before").value, after: li.querySelector(".order-after").value }))
    .filter((c) => c.before && c.after);

  function say(text, refused) {
    message.textContent = text;
    message.classList.toggle("error-box", !!refused);
  }

  function renumber() {
    steps().forEach((li, i) => {
      const pos = li.querySelector(".step-position");
      if (pos) pos.value = String(i + 1);
      const handle = li.querySelector(".drag-handle");
      if (handle) handle.setAttribute("aria-label", "Move step " + (i + 1) + ": " + nameOf(keyOf(li)));
    });
  }

  // a constraint the listed order breaks, or null
  function violated() {
    const index = new Map(steps().map((li, i) => [keyOf(li), i]));
    return constraints().find((c) => index.has(c.before) && index.has(c.after) && index.get(c.before) > index.get(c.after)) || null;
  }

  // a cycle among the constraints (keys in order), or null
  function cycle(pairs) {
    const succ = new Map();
    pairs.forEach(([b, a]) => {
      if (!succ.has(b)) succ.set(b, []);
      if (!succ.has(a)) succ.set(a, []);
      succ.get(b).push(a);
    });
    const state = new Map();
    const path = [];
    function visit(n) {
      state.set(n, 1);
      path.push(n);
      for (const m of succ.get(n)) {
        if (state.get(m) === 1) return path.slice(path.indexOf(m));
        if (!state.get(m)) {
          const found = visit(m);
          if (found) return found;
        }
      }
      path.pop();
      state.set(n, 2);
      return null;
    }
    for (const n of succ.keys()) {
      if (!state.get(n)) {
        const found = visit(n);
        if (found) return found;
      }
    }
    return null;
  }

  // sort the listed steps so that every constraint holds, keeping the listed order where they leave it open
  function sortByConstraints() {
    const items = steps();
    const position = new Map(items.map((li, i) => [keyOf(li), i]));
    const pairs = constraints().filter((c) => position.has(c.before) && position.has(c.after));
    const indeg = new Map(items.map((li) => [keyOf(li), 0]));
    pairs.forEach((c) => indeg.set(c.after, indeg.get(c.after) + 1));
    const ready = items.filter((li) => indeg.get(keyOf(li)) === 0);
    const out = [];
    while (ready.length) {
      ready.sort((x, y) => position.get(keyOf(x)) - position.get(keyOf(y)));
      const li = ready.shift();
      out.push(li);
      pairs.filter((c) => c.before === keyOf(li)).forEach((c) => {
        indeg.set(c.after, indeg.get(c.after) - 1);
        if (indeg.get(c.after) === 0) ready.push(items.find((s) => keyOf(s) === c.after));
      });
    }
    out.forEach((li) => list.appendChild(li));
    renumber();
  }

  function refreshSelects() {
    const options = steps().map((li) => [keyOf(li), nameOf(keyOf(li))]);
    orders.querySelectorAll("select").forEach((select) => {
      const value = select.value;
      select.replaceChildren(new Option("—", ""), ...options.map(([k, n]) => new Option(n, k, false, k === value)));
      select.value = options.some(([k]) => k === value) ? value : "";
    });
  }

  // a move: refused (undone) when it breaks an ordering constraint
  function moved(li, undo) {
    const broken = violated();
    if (broken) {
      undo();
      say("Refused: " + nameOf(broken.before) + " must come before " + nameOf(broken.after) +
        " (an ordering constraint); remove that constraint first.", true);
      return false;
    }
    renumber();
    say("");
    changed();
    return true;
  }

  // dragging by the handle with pointer events (mouse, pen and touch alike): the step follows the
  // pointer; on release the move is checked against the constraints and undone when it breaks one
  function wireStep(li) {
    const handle = li.querySelector(".drag-handle");
    handle.hidden = false;
    handle.style.touchAction = "none";
    handle.style.cursor = "grab";
    handle.addEventListener("pointerdown", (e) => {
      if (e.button !== 0) return;
      e.preventDefault();
      const next = li.nextElementSibling;
      li.classList.add("dragging");
      const move = (ev) => {
        const others = steps().filter((s) => s !== li);
        const below = others.find((s) => ev.clientY < s.getBoundingClientRect().top + s.offsetHeight / 2);
        if (below) { if (below !== li.nextElementSibling) list.insertBefore(li, below); }
        else if (list.lastElementChild !== li) list.appendChild(li);
      };
      const up = () => {
        document.removeEventListener("pointermove", move);
        document.removeEventListener("pointerup", up);
        document.removeEventListener("pointercancel", up);
        li.classList.remove("dragging");
        if (li.nextElementSibling !== next) moved(li, () => list.insertBefore(li, next));
      };
      // on the document: moving the step in the page would end a pointer capture
      document.addEventListener("pointermove", move);
      document.addEventListener("pointerup", up);
      document.addEventListener("pointercancel", up);
    });
    handle.addEventListener("keydown", (e) => {
      if (e.key !== "ArrowUp" && e.key !== "ArrowDown") return;
      e.preventDefault();
      const next = li.nextElementSibling;
      if (e.key === "ArrowUp" && li.previousElementSibling) list.insertBefore(li, li.previousElementSibling);
      else if (e.key === "ArrowDown" && next) list.insertBefore(next, li);
      else return;
      moved(li, () => list.insertBefore(li, next));
      handle.focus();
    });
    const remove = li.querySelector(".step-remove");
    remove.addEventListener("change", () => {
      if (!remove.checked) return;
      const key = keyOf(li);
      const dropped = constraints().filter((c) => c.before === key || c.after === key);
      dropped.forEach((c) => c.li.remove());
      li.remove();
      renumber();
      refreshSelects();
      say(dropped.length ? "Removed the step and its " + dropped.length + " ordering constraint(s)." : "Removed the step.");
      changed();
    });
    li.querySelectorAll(".step-label, .step-action").forEach((input) => input.addEventListener("change", refreshSelects));
  }

  function wireOrder(li) {
    li.querySelectorAll("select").forEach((select) => {
      select.dataset.was = select.value;
      select.addEventListener("change", () => {
        const all = constraints();
        const pairs = all.map((c) => [c.before, c.after]);
        const self = pairs.find(([b, a]) => b === a);
        const found = self ? [self[0]] : cycle(pairs);
        if (found) {
          select.value = select.dataset.was || "";
          say("Refused: that constraint would make a cycle: " +
            [...found, found[0]].map(nameOf).join(" before ") + ".", true);
          return;
        }
        select.dataset.was = select.value;
        if (violated()) {
          sortByConstraints();
          say("The steps were reordered to respect the constraint.");
        } else say("");
        changed();
      });
    });
    li.querySelector(".order-remove").addEventListener("change", (e) => {
      if (e.target.checked) { li.remove(); say(""); changed(); }
    });
  }

  function fromTemplate(id, counter) {
    const index = counter.value;
    counter.value = String(Number(index) + 1);
    const html = document.getElementById(id).innerHTML.replaceAll("__i__", index);
    const holder = document.createElement("ul");
    holder.innerHTML = html.trim();
    return holder.firstElementChild;
  }

  document.getElementById("add-step").addEventListener("click", (e) => {
    e.preventDefault();
    const li = fromTemplate("step-template", stepCount);
    list.appendChild(li);
    li.querySelectorAll(".no-js-only").forEach((el) => { el.hidden = true; });
    wireStep(li);
    renumber();
    refreshSelects();
    li.querySelector(".step-label").focus();
  });
  document.getElementById("add-order").addEventListener("click", (e) => {
    e.preventDefault();
    const li = fromTemplate("order-template", orderCount);
    orders.appendChild(li);
    refreshSelects();
    wireOrder(li);
    li.querySelector("select").focus();
  });
  document.getElementById("order-as-listed").addEventListener("click", () => {
    orders.querySelectorAll("li.recipe-order").forEach((li) => li.remove());
    const keys = steps().map(keyOf);
    for (let i = 1; i < keys.length; i++) {
      const li = fromTemplate("order-template", orderCount);
      orders.appendChild(li);
      refreshSelects();
      li.querySelector(".order-before").value = keys[i - 1];
      li.querySelector(".order-after").value = keys[i];
      wireOrder(li);
    }
    say("Each step now comes before the next.");
    changed();
  });

  // the verdicts of the draft, a moment after the last change
  const verdict = document.getElementById("verdict");
  let timer = null;
  let asked = 0;
  function changed() {
    clearTimeout(timer);
    timer = setTimeout(refreshVerdict, 400);
  }
  async function refreshVerdict() {
    const mine = ++asked;
    const data = new FormData(form);
    data.set("action", "verdict");
    verdict.setAttribute("aria-busy", "true");
    try {
      const response = await fetch(form.dataset.verdictUrl, { method: "POST", body: data, headers: { Accept: "application/json" } });
      const answer = await response.json();
      if (mine !== asked) return;
      if (answer.ok) verdict.innerHTML = answer.html;
      else {
        const p = document.createElement("p");
        p.className = "error-box";
        p.textContent = "Not checked: " + answer.error;
        verdict.replaceChildren(p);
      }
      verdict.dataset.state = answer.ok ? "fresh" : "error";
    } catch (err) {
      if (mine === asked) verdict.dataset.state = "error";
    } finally {
      if (mine === asked) verdict.removeAttribute("aria-busy");
    }
  }

  steps().forEach(wireStep);
  orders.querySelectorAll("li.recipe-order").forEach(wireOrder);
  form.addEventListener("input", (e) => { if (e.target.matches("input:not([type=checkbox])")) changed(); });
  renumber();
  refreshVerdict();
})();
