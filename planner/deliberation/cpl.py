"""A plan -> a CRAM plan language (CPL) program, as in the paper's Figure 8.

``(def-cram-function NAME () (with-designators (...) (achieve-operator `(!op ,arg ...)) ...))`` with
one designator per object, location and robot part the plan uses. A location designator describes
the location by the objects the initial state relates it to, then by its name and, when the map gives
one, its pose in the map's frame::

    (location `((in-area ,area1) (name start-region)
                (pose ((frame "paper-world-map") (origin 3.0 3.0 0.0) (orientation 0.0 0.0 0.0 1.0)))))

so two distinct regions or symbolic poses never get the same designator, even where the map relates
them to the same things (two regions of one room).  A location depends on the designators of the
objects it is described by; all designators are emitted in a topological order of that dependency
graph, as ``with-designators`` binds sequentially like ``LET*``. Every comma sits inside a backquote,
so the text is valid Common Lisp.

A door passage (a ``!move-to`` through a door its button opens) is wrapped in CRAM's failure handling,
the way CRAM's own plans retry a navigation (cram_language's ``with-failure-handling``,
``with-retry-counters``, ``do-retry``, ``retry``)::

    (with-retry-counters ((door1-retries 2))
      (with-failure-handling
          ((plan-failure (f)
             (declare (ignore f))
             (do-retry door1-retries
               (achieve-operator `(!press-button ,amigo-arm-right ,button1))
               (achieve-operator `(!park-arm ,amigo-arm-right))
               (retry))))
        (achieve-operator `(!move-to ,amigo-robot1 ,button1-reachable-space ,door1-east-space))))

so a door that closed again before the robot got through is opened once more instead of failing the plan.
"""

from __future__ import annotations

import heapq
import re
from collections.abc import Sequence
from dataclasses import dataclass

from planner.shop.model import Atom
from planner.shop.plan import Step

from .errors import DeliberationError
from .world_state import Pose, SymbolInfo

# relations of the initial state that describe a location through other designators
LOCATION_RELATIONS = ("in-center-of", "on-top-of", "in-reach-of", "in-area")
_LISP_SYMBOL = re.compile(r"^[a-z0-9][a-z0-9*+<>=/_.-]*$")


@dataclass(frozen=True)
class Designator:
    name: str
    kind: str  # "object" or "location"
    form: str
    depends_on: tuple[str, ...]


def _check_symbol(s: str) -> str:
    if not _LISP_SYMBOL.match(s) or re.fullmatch(r"[0-9.+-]+", s):
        raise DeliberationError(
            f"symbol {s!r} cannot be a CPL designator name; rename the individual "
            f"(letters, digits and hyphens, not only digits)"
        )
    return s


def _number(v: float) -> str:
    """A coordinate as Lisp reads it: rounded to the micrometre, no negative zero."""
    r = round(v, 6)
    return repr(r + 0.0 if r != 0 else 0.0)


def pose_form(pose: Pose, frame: str) -> str:
    """``(pose ((frame "map") (origin x y z) (orientation qx qy qz qw)))``: data, no comma."""
    x, y, z, qx, qy, qz, qw = pose
    origin = " ".join(_number(c) for c in (x, y, z))
    orientation = " ".join(_number(c) for c in (qx, qy, qz, qw))
    return f"(pose ((frame {_lisp_string(frame)}) (origin {origin}) (orientation {orientation})))"


def designators_for(
    steps: Sequence[Step], facts: Sequence[Atom], symbols: dict[str, SymbolInfo], *, frame: str = "map"
) -> list[Designator]:
    """The designators the steps need (and what those depend on), in definition order; ``frame`` names
    the frame of the map's poses (the map's symbol)."""
    relations: dict[str, list[tuple[str, str]]] = {}
    for f in facts:
        if f[0] in LOCATION_RELATIONS and len(f) == 3 and isinstance(f[1], str):
            relations.setdefault(f[1], []).append((f[0], str(f[2])))
    wanted: dict[str, Designator] = {}
    pending = [str(a) for s in steps for a in s.args if isinstance(a, str) and str(a) in symbols]
    while pending:
        name = pending.pop(0)
        if name in wanted:
            continue
        info = symbols[name]
        if info.kind == "location":
            rel = [(r, o) for r, o in relations.get(name, ()) if o in symbols]
            parts = [f"({r} ,{_check_symbol(o)})" for r, o in rel] + [f"(name {_check_symbol(name)})"]
            if info.pose is not None:
                parts.append(pose_form(info.pose, frame))
            form = f"(location `({' '.join(parts)}))"
            deps = tuple(dict.fromkeys(o for _, o in rel))
        else:
            form = f"(object '((name {_check_symbol(name)}) (type {_check_symbol(info.type_name)})))"
            deps = ()
        wanted[name] = Designator(
            _check_symbol(name), "location" if form.startswith("(location") else "object", form, deps
        )
        pending.extend(d for d in deps if d not in wanted)
    return _topological(wanted)


def _topological(designators: dict[str, Designator]) -> list[Designator]:
    indeg = {n: 0 for n in designators}
    users: dict[str, list[str]] = {n: [] for n in designators}
    for d in designators.values():
        for dep in d.depends_on:
            indeg[d.name] += 1
            users[dep].append(d.name)
    ready = [n for n, k in indeg.items() if k == 0]
    heapq.heapify(ready)
    out = []
    while ready:
        n = heapq.heappop(ready)
        out.append(designators[n])
        for u in users[n]:
            indeg[u] -= 1
            if indeg[u] == 0:
                heapq.heappush(ready, u)
    if len(out) != len(designators):
        raise DeliberationError(
            "designators depend on each other in a cycle: "
            + ", ".join(sorted(n for n in designators if n not in {d.name for d in out}))
        )
    return out


def _lisp_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _step_form(step: Step, defined: frozenset[str] = frozenset()) -> str:
    """One step; an argument with a designator is spliced in (``,coke1``), any other argument (a
    constant of the annotations that names no individual, a literal) stays data inside the backquote,
    so no comma ever refers to a variable that is not bound."""
    args = []
    for a in step.args:
        if isinstance(a, (int, float)):
            args.append(repr(a))
        elif str(a) in defined:
            args.append("," + str(a))
        elif _LISP_SYMBOL.match(str(a)) and not re.fullmatch(r"[0-9.+-]+", str(a)):
            args.append(str(a))
        else:
            args.append(_lisp_string(str(a)))
    return "(achieve-operator `(" + " ".join([step.name, *args]) + "))"


DOOR_RETRIES = 2  # how often a door passage presses the button again and retries, by default


@dataclass(frozen=True)
class DoorRecovery:
    """A door passage of the plan and how it recovers: the ``!move-to`` step (its index among the
    actions), the door, and the press that opens the door again (arm, button)."""

    step: int
    door: str
    arm: str
    button: str

    def press_steps(self) -> tuple[Step, Step]:
        return Step("!press-button", (self.arm, self.button)), Step("!park-arm", (self.arm,))


def door_recoveries(actions: Sequence[Step], facts: Sequence[Atom]) -> list[DoorRecovery]:
    """The ``!move-to`` steps that pass a door (a ``door-passage`` from their source to their target,
    ``through-door`` a door ``opened-by`` a button ``in-reach-of`` the source), each with the arm that
    presses it again: the arm that pressed that button last in the plan, else an arm of the robot that
    holds nothing at that point (holding followed through ``!grasp``, ``!release``, the tray steps)."""
    fact_set = {f for f in facts if all(isinstance(a, str) for a in f)}
    passage_from = {(str(f[1]), str(f[2])) for f in fact_set if f[0] == "passage-from" and len(f) == 3}
    passage_to = {(str(f[1]), str(f[2])) for f in fact_set if f[0] == "passage-to" and len(f) == 3}
    through = {str(f[1]): str(f[2]) for f in fact_set if f[0] == "through-door" and len(f) == 3}
    opened_by: dict[str, str] = {}
    for f in sorted(fact_set):
        if f[0] == "opened-by" and len(f) == 3:
            opened_by.setdefault(str(f[1]), str(f[2]))
    arms_of: dict[str, list[str]] = {}
    for f in sorted(fact_set):
        if f[0] == "arm-of" and len(f) == 3:
            arms_of.setdefault(str(f[2]), []).append(str(f[1]))
    holding = {str(f[1]) for f in fact_set if f[0] == "holds" and len(f) == 3}
    last_press: dict[str, str] = {}
    out = []
    for k, s in enumerate(actions):
        args = [str(a) for a in s.args]
        if s.name == "!grasp" and args:
            holding.add(args[0])
        elif s.name in ("!release", "!put-on-tray") and args:
            holding.discard(args[0])
        elif s.name == "!take-from-tray" and args:
            holding.add(args[0])
        elif s.name == "!press-button" and len(args) == 2:
            last_press[args[1]] = args[0]
        elif s.name == "!move-to" and len(args) == 3:
            robot, source, target = args
            passages = {p for p, a in passage_from if a == source} & {p for p, b in passage_to if b == target}
            for passage in sorted(passages):
                door = through.get(passage)
                button = opened_by.get(door) if door else None
                if door is None or button is None or ("in-reach-of", source, button) not in fact_set:
                    continue
                free = [a for a in arms_of.get(robot, []) if a not in holding]
                arm = last_press.get(button) if last_press.get(button) not in holding else None
                arm = arm or (free[0] if free else None)
                if arm is not None:
                    out.append(DoorRecovery(k, door, arm, button))
                break
    return out


def _wrapped(step_form: str, recovery: DoorRecovery, retries: int, defined: frozenset[str]) -> list[str]:
    """CRAM's failure handling around a door passage (cram_language's ``with-failure-handling``, with
    ``with-retry-counters`` and ``do-retry``, as CRAM's own plans retry navigation): when the passage
    fails, press the button again, park the arm, and ``(retry)``, at most ``retries`` times."""
    counter = _check_symbol(f"{recovery.door}-retries")
    press, park = (_step_form(s, defined) for s in recovery.press_steps())
    return [
        f"(with-retry-counters (({counter} {retries}))",
        "  (with-failure-handling",
        "      ((plan-failure (f)",
        "         (declare (ignore f))",
        f"         (do-retry {counter}",
        f"           {press}",
        f"           {park}",
        "           (retry))))",
        f"    {step_form}))",
    ]


def write_cpl(
    steps: Sequence[Step],
    facts: Sequence[Atom],
    symbols: dict[str, SymbolInfo],
    *,
    name: str = "generated-plan",
    comment: str = "",
    frame: str = "map",
    door_retries: int = DOOR_RETRIES,
) -> str:
    """The CPL program for ``steps`` (internal ``!!`` operators are left out: they move nothing);
    ``frame`` names the frame of the poses in location designators (the map). Each door passage is
    wrapped in CRAM failure handling that presses the door's button again and retries, at most
    ``door_retries`` times (0: no failure handling)."""
    if isinstance(door_retries, bool) or not isinstance(door_retries, int) or door_retries < 0:
        raise DeliberationError(f"door_retries must be a whole number, 0 or more, not {door_retries!r}")
    actions = [s for s in steps if not s.name.startswith("!!")]
    recoveries = {r.step: r for r in door_recoveries(actions, facts)} if door_retries else {}
    extra = [p for r in recoveries.values() for p in r.press_steps()]
    designators = designators_for([*actions, *extra], facts, symbols, frame=frame)
    defined = frozenset(d.name for d in designators)
    lines = [f";;; {c}" for c in comment.splitlines()] if comment else []
    lines.append(f"(def-cram-function {_check_symbol(name)} ()")
    lines.append("  (with-designators")
    if designators:
        defs = [f"      ({d.name}\n        {d.form})" for d in designators]
        lines.append("      (" + "\n".join(defs).lstrip()[0:] + ")")
    else:
        lines.append("      ()")
    for k, s in enumerate(actions):
        form = _step_form(s, defined)
        if k in recoveries:
            lines += ["    " + line for line in _wrapped(form, recoveries[k], door_retries, defined)]
        else:
            lines.append("    " + form)
    lines[-1] += "))"
    return "\n".join(lines) + "\n"
