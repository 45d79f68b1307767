"""SHOP3's PDDL-style domain items, translated to the planner's model the way SHOP3's
``pddl/pddl.lisp`` does.

- ``(:action name :parameters (?x - type ...) :precondition G :effect E [:cost C])`` becomes the
  operator ``(!name ?x ...)`` whose precondition first checks every parameter's type with ``enforce``
  (SHOP3's "Parameter ~a unbound or ill-typed" check) and then the PDDL goal ``G``; ``E`` (``and``,
  ``not``, ``forall``, ``when``) becomes delete and add lists of ``(forall (?vars) condition (atom))``
  items, applied in the order written, as SHOP3's ``apply-action`` applies them.
- PDDL quantifiers ``(forall (?x - t) G)`` / ``(exists (?x - t) G)`` become SHOP's
  ``(forall (?x) (t ?x) G)`` / ``(exists (?x) (t ?x) G)``.
- ``(:pddl-method head [name] G tasks)`` is a method whose one precondition is the PDDL goal ``G``.
- ``(:types a b - c)`` gives the axioms ``(:- (c ?x) (a ?x))``; every type is an ``object``.
- ``(:requirements ...)``, ``(:predicates ...)``, ``(:static ...)`` are declarations SHOP3 does not
  check; they are read and kept out of the search.
- PDDL domains get SHOP3's equality axiom ``(:- (= ?x ?x) nil)`` in front of their items.
"""

from __future__ import annotations

from typing import Any

from .errors import ShopSyntaxError
from .lisp import strip
from .terms import LispString, Var

OBJECT = "object"

# SHOP3's domain classes (and the mixins that make a class a PDDL domain): a domain whose :type is
# one of these, or a class a defclass in the same file derives from one of them, reads PDDL items
PDDL_CLASSES = frozenset(
    {"simple-pddl-domain", "pddl-domain", "adl-domain", "metric-pddl-domain", "equality-mixin", "adl-mixin"}
)
EQUALITY_AXIOM: tuple[Any, ...] = (":-", ("=", Var("?x"), Var("?x")), ())

DECLARATIONS = frozenset({":requirements", ":predicates", ":static", ":constants"})


def _pos(form: Any, source: str) -> dict[str, Any]:
    return {"source": source, "line": getattr(form, "line", None), "column": getattr(form, "column", None)}


def parse_typed_list(items: Any, form: Any, source: str) -> tuple[list[Any], list[str]]:
    """PDDL's ``a b - t c - u d``: the names and their types (``object`` when none is given)."""
    if not isinstance(items, tuple):
        raise ShopSyntaxError(f"a typed list (?x - type ...) expected, got {items!r}", **_pos(form, source))
    names: list[Any] = []
    types: list[str] = []
    pending = 0
    i = 0
    while i < len(items):
        x = items[i]
        if x == "-":
            if i + 1 >= len(items) or not isinstance(items[i + 1], str):
                raise ShopSyntaxError(f"'-' must be followed by a type name in {items!r}", **_pos(form, source))
            t = items[i + 1]
            types.extend([t] * pending)
            pending = 0
            i += 2
            continue
        names.append(x)
        pending += 1
        i += 1
    types.extend([OBJECT] * pending)
    return names, types


def _type_condition(names: list[Any], types: list[str]) -> Any:
    conds = [(t, v) for v, t in zip(names, types)]
    return conds[0] if len(conds) == 1 else ("and", *conds)


def translate_goal(goal: Any, form: Any, source: str) -> Any:
    """A PDDL goal with its typed quantifiers rewritten to SHOP's (the rest unchanged)."""
    if not isinstance(goal, tuple) or not goal:
        return goal
    head = goal[0]
    if head in ("forall", "exists") and len(goal) == 3 and isinstance(goal[1], tuple):
        names, types = parse_typed_list(goal[1], form, source)
        if not all(isinstance(v, Var) for v in names):
            raise ShopSyntaxError(f"({head} (?vars - type) goal): {goal[1]!r} has a non-variable", **_pos(form, source))
        return (head, tuple(names), _type_condition(names, types), translate_goal(goal[2], form, source))
    return tuple(translate_goal(g, form, source) for g in goal)


def _flatten_effect(
    effect: Any, qvars: tuple[Var, ...], conds: tuple[Any, ...], out: list[tuple[bool, Any]], form: Any, source: str
) -> None:
    """Collect (is_delete, item) in the order written; item is an atom or a SHOP forall effect."""
    if not isinstance(effect, tuple) or not effect:
        if effect == ():
            return
        raise ShopSyntaxError(f"{effect!r} is not a PDDL effect", **_pos(form, source))
    head = effect[0]
    if head == "and":
        for e in effect[1:]:
            _flatten_effect(e, qvars, conds, out, form, source)
        return
    if head == "forall":
        if len(effect) != 3:
            raise ShopSyntaxError(f"(forall (?vars - type) effect) expected, got {effect!r}", **_pos(form, source))
        names, types = parse_typed_list(effect[1], form, source)
        _flatten_effect(
            effect[2], qvars + tuple(names), conds + tuple((t, v) for v, t in zip(names, types)), out, form, source
        )
        return
    if head == "when":
        if len(effect) != 3:
            raise ShopSyntaxError(f"(when condition effect) expected, got {effect!r}", **_pos(form, source))
        _flatten_effect(effect[2], qvars, conds + (translate_goal(effect[1], form, source),), out, form, source)
        return
    delete = head == "not"
    atom = effect[1] if delete else effect
    if not isinstance(atom, tuple) or not atom or not isinstance(atom[0], str):
        raise ShopSyntaxError(f"{effect!r} is not an atom or (not atom)", **_pos(form, source))
    if head in ("increase", "decrease", "assign", "scale-up", "scale-down"):
        raise ShopSyntaxError(
            f"numeric effect ({head} ...) needs SHOP3's fluents (metric-pddl-domain), which the planner does not read",
            **_pos(form, source),
        )
    if not qvars and not conds:
        out.append((delete, strip(atom)))
        return
    cond = conds[0] if len(conds) == 1 else ("and", *conds)
    out.append((delete, ("forall", qvars, cond, (strip(atom),))))


def action_parts(item: Any, source: str) -> dict[str, Any]:
    """The operator fields of a PDDL ``(:action ...)``: head, precondition, delete, add, cost."""
    if len(item) < 2 or not isinstance(item[1], str):
        raise ShopSyntaxError(
            "(:action name :parameters (...) :precondition G :effect E) needs a name", **_pos(item, source)
        )
    name = item[1] if item[1].startswith("!") else "!" + item[1]
    rest = item[2:]
    if len(rest) % 2:
        raise ShopSyntaxError(f"action {item[1]}: keyword/value pairs expected after the name", **_pos(item, source))
    keys = {":parameters", ":precondition", ":effect", ":cost"}
    fields: dict[str, Any] = {}
    for key, value in zip(rest[::2], rest[1::2]):
        if key not in keys:
            raise ShopSyntaxError(
                f"action {item[1]}: unknown keyword {key!r}; an action takes " + ", ".join(sorted(keys)),
                **_pos(item, source),
            )
        fields[key] = value
    names, types = parse_typed_list(fields.get(":parameters", ()), item, source)
    if not all(isinstance(v, Var) for v in names):
        raise ShopSyntaxError(f"action {item[1]}: every parameter must be a ?variable", **_pos(item, source))
    checks = tuple(
        (
            "enforce",
            (t, v),
            LispString("Parameter ~a unbound or ill-typed. Should be ~a"),
            ("quote", v),
            ("quote", t),
        )
        for v, t in zip(names, types)
    )
    pre = fields.get(":precondition", ())
    parts: list[Any] = [("and", *checks)] if checks else []
    if pre != ():
        parts.append(translate_goal(strip(pre), item, source))
    precondition: Any = ("and", *parts) if parts else ()
    effects: list[tuple[bool, Any]] = []
    _flatten_effect(strip(fields.get(":effect", ())), (), (), effects, item, source)
    # the model applies each list last item first (SHOP's process-add-list); a PDDL action's
    # effects are applied in the order written, so they are stored reversed
    dels = tuple(e for d, e in reversed(effects) if d)
    adds = tuple(e for d, e in reversed(effects) if not d)
    return {
        "head": (name, *names),
        "precondition": precondition,
        "delete": dels,
        "add": adds,
        "cost": strip(fields.get(":cost", 1.0)),
    }


def pddl_method_parts(item: Any, source: str) -> tuple[Any, str | None, Any, Any]:
    """``(:pddl-method head [name] goal tasks)``: head, branch name, precondition, task list."""
    if len(item) == 5 and isinstance(item[2], str):
        head, name, goal, tasks = item[1], item[2], item[3], item[4]
    elif len(item) == 4:
        head, name, goal, tasks = item[1], None, item[2], item[3]
    else:
        raise ShopSyntaxError(
            "(:pddl-method (task ?args) [name] goal tasks) takes one goal and one task list", **_pos(item, source)
        )
    goal = strip(goal)
    pre = () if goal == () else (translate_goal(goal, item, source),)
    return head, name, pre, tasks


def type_axioms(item: Any, source: str) -> list[tuple[Any, ...]]:
    """``(:types a b - c d)``: ``(:- (c ?x) (a ?x))``, ``(:- (c ?x) (b ?x))``, ``(:- (object ?x) (d ?x))``."""
    names, supers = parse_typed_list(tuple(item[1:]), item, source)
    x = Var("?x")
    out: list[tuple[Any, ...]] = []
    for t, sup in zip(names, supers):
        if not isinstance(t, str):
            raise ShopSyntaxError(f"(:types ...): {t!r} is not a type name", **_pos(item, source))
        if t != sup:
            out.append((":-", (sup, x), ((t, x),)))
    return out
