"""HDDL (the hierarchical domain definition language of IPC 2020): read domains and problems,
translate them to the planner's model, write plans in the IPC 2020 plan format, and write a SHOP
domain of the planner's model (the deliberation layer's) as HDDL.

The translation (:func:`translate`):

- every type ``t`` becomes the predicate ``(type-t ?x)``; the problem's initial state gets
  ``(type-t o)`` for every object and constant ``o`` of type ``t`` or of a subtype of ``t``;
- ``(:action a :parameters (?x - t) :precondition G :effect E)`` becomes the operator ``(!a ?x)``
  with the precondition ``(type-t ?x)`` and ``G``; ``E`` (``and``, ``not``, ``forall``, ``when``)
  becomes delete and add lists, deletes applied before adds as PDDL does; ``(increase (total-cost) n)``
  becomes the operator's cost;
- ``(:method m :parameters P :task (t args) :precondition G :ordered-subtasks S)`` becomes the SHOP
  method ``(:method (t args) m PRE S)``, one method per HDDL method, tried in the order written.
  ``PRE`` is G's positive atoms (which bind the method's variables), then the type of every
  parameter (which binds the parameters G leaves free, over the objects of their type), then the rest
  of G and the ``:constraints``: the same conjunction, in an order the SHOP prover evaluates well;
- ``:subtasks`` with ``:ordering`` constraints: a total order becomes an ``:ordered`` list, any
  series-parallel partial order nested ``:ordered``/``:unordered`` lists (SHOP2's interleaving of
  unordered task lists is exactly HDDL's partial-order semantics for them); an ordering that is not
  series-parallel (an "N") is refused with the method's line;
- the problem's ``:htn`` becomes the task list (parameters of the ``:htn`` through a method of a
  top task ``__top``); its ``:goal``, if any, becomes a last task ``(!__goal)`` whose precondition
  is the goal.  Equality ``(= ?x ?y)`` is SHOP3's equality axiom.

Errors name the file and line of the form (:class:`~planner.shop.errors.ShopSyntaxError`).
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .errors import ShopSyntaxError
from .model import EMPTY_TASKS, Atom, Axiom, Branch, Domain, Method, Operator, Problem, TaskAtom, TaskList
from .plan import Plan, TreeNode
from .sexpr import read_all
from .terms import Term, Var, format_term

OBJECT = "object"
TOP = "__top"
GOAL = "!__goal"
EQUALITY = Axiom(head=("=", Var("?x"), Var("?x")), branches=(Branch(None, ()),))


def type_predicate(t: str) -> str:
    return f"type-{t}"


# ---------------------------------------------------------------------------------------------- model


@dataclass(frozen=True)
class HddlTask:
    name: str
    params: tuple[Var, ...]
    types: tuple[str, ...]
    line: int | None = None


@dataclass(frozen=True)
class HddlMethod:
    """A method (or the problem's ``:htn``, named ``__top``): its subtasks as (id, atom), atoms named
    as the model names them (``!action`` for primitive ones), and the ordering pairs of ids."""

    name: str
    params: tuple[Var, ...]
    types: tuple[str, ...]
    task: Atom
    precondition: Term
    subtasks: tuple[tuple[str, Atom], ...]
    ordering: tuple[tuple[str, str], ...]
    constraints: Term
    total: bool
    line: int | None = None


@dataclass(frozen=True)
class HddlAction:
    name: str
    params: tuple[Var, ...]
    types: tuple[str, ...]
    precondition: Term
    effect: Term
    line: int | None = None


@dataclass(frozen=True)
class HddlDomain:
    name: str
    supertypes: dict[str, str]
    constants: dict[str, str]
    predicates: dict[str, int]
    tasks: dict[str, HddlTask]
    methods: tuple[HddlMethod, ...]
    actions: tuple[HddlAction, ...]
    source: str | None = None

    def ancestors(self, t: str) -> list[str]:
        out = [t]
        while out[-1] in self.supertypes and out[-1] != OBJECT and len(out) <= len(self.supertypes) + 1:
            out.append(self.supertypes[out[-1]])
        if out[-1] != OBJECT:
            out.append(OBJECT)
        return out


@dataclass(frozen=True)
class HddlProblem:
    name: str
    domain_name: str
    objects: dict[str, str]
    htn: HddlMethod | None
    init: tuple[Atom, ...]
    goal: Term
    source: str | None = None
    line: int | None = None


@dataclass(frozen=True)
class Translation:
    """An HDDL domain and problem, and the planner's model of them."""

    hddl_domain: HddlDomain
    hddl_problem: HddlProblem
    domain: Domain
    problem: Problem
    top: HddlMethod  # the problem's :htn as a method of the task (__top)
    methods: dict[str, HddlMethod] = field(default_factory=dict)
    preconditions: dict[str, Term] = field(default_factory=dict)  # translated, by method name


# --------------------------------------------------------------------------------------------- reader


def _pos(form: Any, source: str) -> dict[str, Any]:
    return {"source": source, "line": getattr(form, "line", None), "column": getattr(form, "column", None)}


def _err(message: str, form: Any, source: str) -> ShopSyntaxError:
    return ShopSyntaxError(message, **_pos(form, source))


def _typed(items: Any, form: Any, source: str, what: str) -> tuple[list[Any], list[str]]:
    """``a b - t c - u d``: the names and their types (``object`` when none is given)."""
    if not isinstance(items, tuple):
        raise _err(f"{what}: a typed list (x y - type ...) expected, got {format_term(items)}", form, source)
    names: list[Any] = []
    types: list[str] = []
    pending = 0
    i = 0
    while i < len(items):
        x = items[i]
        if x == "-":
            t = items[i + 1] if i + 1 < len(items) else None
            if isinstance(t, tuple) and t and t[0] == "either":
                raise _err(f"{what}: (either ...) types are not supported", form, source)
            if not isinstance(t, str) or pending == 0:
                raise _err(f"{what}: '-' must follow a name and be followed by a type name", form, source)
            types.extend([t] * pending)
            pending = 0
            i += 2
            continue
        if not isinstance(x, (str, Var)):
            raise _err(f"{what}: {format_term(x)} is not a name", form, source)
        names.append(x)
        pending += 1
        i += 1
    types.extend([OBJECT] * pending)
    return names, types


def _params(items: Any, form: Any, source: str, what: str) -> tuple[tuple[Var, ...], tuple[str, ...]]:
    names, types = _typed(items, form, source, what)
    for n in names:
        if not isinstance(n, Var):
            raise _err(f"{what}: parameter {format_term(n)} must be a ?variable", form, source)
    return tuple(names), tuple(types)


def _keywords(form: Any, start: int, allowed: set[str], source: str, what: str) -> dict[str, Any]:
    rest = form[start:]
    if len(rest) % 2:
        raise _err(f"{what}: keyword/value pairs expected", form, source)
    out: dict[str, Any] = {}
    for key, value in zip(rest[::2], rest[1::2]):
        if key not in allowed:
            raise _err(
                f"{what}: unknown keyword {format_term(key)}; expected one of {', '.join(sorted(allowed))}",
                form,
                source,
            )
        out[key] = value
    return out


def _conjuncts(goal: Any) -> list[Any]:
    if goal == () or goal is None:
        return []
    if isinstance(goal, tuple) and goal and goal[0] == "and":
        out: list[Any] = []
        for g in goal[1:]:
            out.extend(_conjuncts(g))
        return out
    return [goal]


def _define(text: str, source: str, kind: str) -> tuple[Any, str]:
    forms = read_all(text, source)
    for form in forms:
        if (
            isinstance(form, tuple)
            and len(form) >= 2
            and form[0] == "define"
            and isinstance(form[1], tuple)
            and len(form[1]) == 2
            and form[1][0] == kind
        ):
            name = form[1][1]
            if not isinstance(name, str):
                raise _err(f"({kind} NAME) expected, got {format_term(form[1])}", form, source)
            return form, name
    first = forms[0] if forms else None
    raise _err(f"no (define ({kind} NAME) ...) form in {source}", first, source)


def _subtasks(value: Any, form: Any, source: str, what: str) -> list[tuple[str | None, Atom]]:
    out: list[tuple[str | None, Atom]] = []
    for e in _conjuncts(value):
        if not isinstance(e, tuple) or not e:
            raise _err(
                f"{what}: a subtask (id (task args)) or (task args) expected, got {format_term(e)}", form, source
            )
        if len(e) == 2 and isinstance(e[0], str) and isinstance(e[1], tuple):
            tid, atom = e[0], e[1]
        else:
            tid, atom = None, e
        if not atom or not isinstance(atom[0], str) or any(isinstance(a, tuple) for a in atom[1:]):
            raise _err(f"{what}: {format_term(e)} is not a task (name args...)", form, source)
        out.append((tid, tuple(atom)))
    return out


def _orderings(value: Any, form: Any, source: str, what: str) -> list[tuple[str, str]]:
    out: list[tuple[str, str]] = []
    for e in _conjuncts(value):
        if not (isinstance(e, tuple) and len(e) == 3 and e[0] in ("<", ">") and all(isinstance(x, str) for x in e[1:])):
            raise _err(f"{what}: an ordering (< id1 id2) expected, got {format_term(e)}", form, source)
        out.append((e[1], e[2]) if e[0] == "<" else (e[2], e[1]))
    return out


def _network(
    fields: dict[str, Any], form: Any, source: str, what: str
) -> tuple[tuple[tuple[str, Atom], ...], tuple[tuple[str, str], ...], bool]:
    ordered_keys = [k for k in (":ordered-subtasks", ":ordered-tasks") if k in fields]
    plain_keys = [k for k in (":subtasks", ":tasks") if k in fields]
    if len(ordered_keys) + len(plain_keys) > 1:
        raise _err(f"{what}: more than one subtask list", form, source)
    total = bool(ordered_keys)
    key = (ordered_keys + plain_keys + [None])[0]
    raw = _subtasks(fields[key], form, source, what) if key else []
    subtasks: list[tuple[str, Atom]] = []
    seen: set[str] = set()
    for i, (tid, atom) in enumerate(raw):
        name = tid if tid is not None else f"__t{i}"
        if name in seen:
            raise _err(f"{what}: subtask id {name} is used twice", form, source)
        seen.add(name)
        subtasks.append((name, atom))
    ordering: list[tuple[str, str]] = []
    if total:
        if ":ordering" in fields and _conjuncts(fields[":ordering"]):
            raise _err(f"{what}: :ordered-subtasks with an :ordering", form, source)
        ordering = [(subtasks[i][0], subtasks[i + 1][0]) for i in range(len(subtasks) - 1)]
    elif ":ordering" in fields:
        ordering = _orderings(fields[":ordering"], form, source, what)
        for a, b in ordering:
            for x in (a, b):
                if x not in seen:
                    raise _err(f"{what}: the ordering names {x}, which is not a subtask id", form, source)
    if len(subtasks) <= 1:
        total = True
    return tuple(subtasks), tuple(ordering), total


def parse_hddl_domain(text: str, source: str = "<domain>") -> HddlDomain:
    """An HDDL ``(define (domain ...) ...)``."""
    form, name = _define(text, source, "domain")
    supertypes: dict[str, str] = {}
    constants: dict[str, str] = {}
    predicates: dict[str, int] = {}
    tasks: dict[str, HddlTask] = {}
    methods: list[HddlMethod] = []
    actions: list[HddlAction] = []
    for item in form[2:]:
        if not isinstance(item, tuple) or not item or not isinstance(item[0], str):
            raise _err(f"a domain item (:keyword ...) expected, got {format_term(item)}", item, source)
        head = item[0]
        if head == ":requirements" or head == ":functions":
            continue
        if head == ":types":
            names, types = _typed(tuple(item[1:]), item, source, "(:types ...)")
            for n, t in zip(names, types):
                if not isinstance(n, str):
                    raise _err(f"(:types ...): {format_term(n)} is not a type name", item, source)
                if n != t:
                    supertypes[n] = t
        elif head == ":constants":
            names, types = _typed(tuple(item[1:]), item, source, "(:constants ...)")
            constants.update({str(n): t for n, t in zip(names, types)})
        elif head == ":predicates":
            for p in item[1:]:
                if not isinstance(p, tuple) or not p or not isinstance(p[0], str):
                    raise _err(f"(:predicates ...): {format_term(p)} is not (name ?args)", item, source)
                predicates[p[0]] = len(_typed(tuple(p[1:]), item, source, f"predicate {p[0]}")[0])
        elif head == ":task":
            tname = item[1] if len(item) > 1 else None
            if not isinstance(tname, str):
                raise _err("(:task NAME :parameters (...)) needs a name", item, source)
            f = _keywords(item, 2, {":parameters"}, source, f"task {tname}")
            params, ptypes = _params(f.get(":parameters", ()), item, source, f"task {tname}")
            tasks[tname] = HddlTask(tname, params, ptypes, getattr(item, "line", None))
        elif head == ":method":
            methods.append(_method(item, source))
        elif head == ":action":
            actions.append(_action(item, source))
        else:
            raise _err(
                f"unknown or unsupported domain item {head}; HDDL domains have :requirements, :types, "
                ":constants, :predicates, :task, :method, :action",
                item,
                source,
            )
    return HddlDomain(name, supertypes, constants, predicates, tasks, tuple(methods), tuple(actions), source)


def _method(item: Any, source: str) -> HddlMethod:
    mname = item[1] if len(item) > 1 else None
    if not isinstance(mname, str):
        raise _err("(:method NAME :parameters (...) :task (...) ...) needs a name", item, source)
    what = f"method {mname}"
    allowed = {
        ":parameters",
        ":task",
        ":precondition",
        ":ordered-subtasks",
        ":ordered-tasks",
        ":subtasks",
        ":tasks",
        ":ordering",
        ":constraints",
    }
    f = _keywords(item, 2, allowed, source, what)
    params, types = _params(f.get(":parameters", ()), item, source, what)
    task = f.get(":task")
    if not isinstance(task, tuple) or not task or not isinstance(task[0], str):
        raise _err(f"{what}: :task (name args...) is missing", item, source)
    subtasks, ordering, total = _network(f, item, source, what)
    return HddlMethod(
        mname,
        params,
        types,
        tuple(task),
        f.get(":precondition", ()),
        subtasks,
        ordering,
        f.get(":constraints", ()),
        total,
        getattr(item, "line", None),
    )


def _action(item: Any, source: str) -> HddlAction:
    aname = item[1] if len(item) > 1 else None
    if not isinstance(aname, str):
        raise _err("(:action NAME :parameters (...) ...) needs a name", item, source)
    what = f"action {aname}"
    f = _keywords(item, 2, {":parameters", ":precondition", ":effect"}, source, what)
    params, types = _params(f.get(":parameters", ()), item, source, what)
    return HddlAction(
        aname, params, types, f.get(":precondition", ()), f.get(":effect", ()), getattr(item, "line", None)
    )


def parse_hddl_problem(text: str, source: str = "<problem>") -> HddlProblem:
    """An HDDL ``(define (problem ...) ...)``."""
    form, name = _define(text, source, "problem")
    domain_name = ""
    objects: dict[str, str] = {}
    htn: HddlMethod | None = None
    init: list[Atom] = []
    goal: Term = ()
    for item in form[2:]:
        if not isinstance(item, tuple) or not item or not isinstance(item[0], str):
            raise _err(f"a problem item (:keyword ...) expected, got {format_term(item)}", item, source)
        head = item[0]
        if head == ":domain":
            if len(item) != 2 or not isinstance(item[1], str):
                raise _err("(:domain NAME) expected", item, source)
            domain_name = item[1]
        elif head == ":requirements":
            continue
        elif head == ":objects":
            names, types = _typed(tuple(item[1:]), item, source, "(:objects ...)")
            objects.update({str(n): t for n, t in zip(names, types)})
        elif head == ":htn":
            what = "the problem's :htn"
            allowed = {
                ":parameters",
                ":ordered-subtasks",
                ":ordered-tasks",
                ":subtasks",
                ":tasks",
                ":ordering",
                ":constraints",
            }
            f = _keywords(item, 1, allowed, source, what)
            htn_params, htn_types = _params(f.get(":parameters", ()), item, source, what)
            subtasks, ordering, total = _network(f, item, source, what)
            htn = HddlMethod(
                TOP,
                htn_params,
                htn_types,
                (TOP,),
                (),
                subtasks,
                ordering,
                f.get(":constraints", ()),
                total,
                getattr(item, "line", None),
            )
        elif head == ":init":
            for a in item[1:]:
                if not isinstance(a, tuple) or not a or not isinstance(a[0], str) or a[0] in ("not", "and", "="):
                    raise _err(f"(:init ...): {format_term(a)} is not a ground atom", item, source)
                if any(isinstance(x, (Var, tuple)) for x in a):
                    raise _err(f"(:init ...): {format_term(a)} is not ground", item, source)
                init.append(tuple(a))
        elif head == ":goal":
            goal = item[1] if len(item) == 2 else ()
        elif head == ":metric":
            continue
        else:
            raise _err(f"unknown or unsupported problem item {head}", item, source)
    return HddlProblem(name, domain_name, objects, htn, tuple(init), goal, source, getattr(form, "line", None))


def is_hddl(text: str) -> bool:
    """Whether ``text`` looks like HDDL/PDDL (``(define (domain|problem ...``) rather than SHOP."""
    return re.search(r"\(\s*define\s*\(\s*(domain|problem)\b", text, re.IGNORECASE) is not None


# ----------------------------------------------------------------------------------------- translate


class _Translator:
    def __init__(self, d: HddlDomain) -> None:
        self.d = d
        self.source = d.source or "<domain>"
        self.actions = {a.name: a for a in d.actions}
        self.counter = itertools.count(1)

    def tp(self, t: str) -> str:
        return type_predicate(t)

    def task_name(self, name: str, form: Any, source: str, arity: int, what: str) -> str:
        if name in self.actions:
            a = self.actions[name]
            if len(a.params) != arity:
                raise _err(f"{what}: action {name} takes {len(a.params)} arguments, given {arity}", form, source)
            return "!" + name
        t = self.d.tasks.get(name)
        if t is None:
            raise _err(f"{what}: {name} is neither a task nor an action of domain {self.d.name}", form, source)
        if len(t.params) != arity:
            raise _err(f"{what}: task {name} takes {len(t.params)} arguments, given {arity}", form, source)
        return name

    def goal(self, g: Any, form: Any) -> Any:
        """A PDDL goal with typed quantifiers rewritten to SHOP's ``(forall (?x) (type-t ?x) G)``."""
        if not isinstance(g, tuple) or not g:
            return g
        head = g[0]
        if head in ("forall", "exists") and len(g) == 3:
            names, types = _typed(g[1], form, self.source, f"({head} ...)")
            # fresh names: a quantifier never shadows a variable bound outside it
            fresh = {v: Var(f"{v.name}~q{next(self.counter)}") for v in names if isinstance(v, Var)}
            names = [fresh.get(v, v) for v in names]
            bound = tuple((self.tp(t), v) for v, t in zip(names, types))
            cond: Any = bound[0] if len(bound) == 1 else ("and", *bound)
            return (head, tuple(names), cond, self.goal(_rename(g[2], fresh), form))
        if head in ("and", "or", "not", "imply"):
            return (head, *(self.goal(x, form) for x in g[1:]))
        if head in ("when", "increase", "decrease", "assign"):
            raise _err(f"({head} ...) is not a goal", form, self.source)
        return tuple(g)

    def precondition(
        self, params: Sequence[Var], types: Sequence[str], goal: Any, constraints: Any, form: Any
    ) -> tuple[Any, ...]:
        positive: list[Any] = []
        rest: list[Any] = []
        for c in _conjuncts(goal):
            c = self.goal(c, form)
            if (
                isinstance(c, tuple)
                and c
                and isinstance(c[0], str)
                and c[0]
                not in (
                    "not",
                    "or",
                    "imply",
                    "forall",
                    "exists",
                    "=",
                )
            ):
                positive.append(c)
            else:
                rest.append(c)
        checks = [(self.tp(t), v) for v, t in zip(params, types)]
        rest += [self.goal(c, form) for c in _conjuncts(constraints)]
        return tuple(positive + checks + rest)

    def effects(
        self,
        e: Any,
        qvars: tuple[Var, ...],
        conds: tuple[Any, ...],
        out: list[tuple[bool, Any]],
        cost: list[Any],
        form: Any,
    ) -> None:
        if e == () or e is None:
            return
        if not isinstance(e, tuple):
            raise _err(f"{format_term(e)} is not an effect", form, self.source)
        head = e[0]
        if head == "and":
            for x in e[1:]:
                self.effects(x, qvars, conds, out, cost, form)
            return
        if head == "forall" and len(e) == 3:
            names, types = _typed(e[1], form, self.source, "(forall ...)")
            self.effects(
                e[2],
                qvars + tuple(names),
                conds + tuple((self.tp(t), v) for v, t in zip(names, types)),
                out,
                cost,
                form,
            )
            return
        if head == "when" and len(e) == 3:
            self.effects(e[2], qvars, conds + tuple(self.goal(c, form) for c in _conjuncts(e[1])), out, cost, form)
            return
        if head == "increase" and len(e) == 3 and e[1] == ("total-cost",) and not qvars and not conds:
            cost.append(e[2])
            return
        if head in ("increase", "decrease", "assign", "scale-up", "scale-down"):
            raise _err(
                f"numeric effect ({head} ...) is not supported (only (increase (total-cost) n))", form, self.source
            )
        delete = head == "not"
        atom = e[1] if delete and len(e) == 2 else e
        if (
            not isinstance(atom, tuple)
            or not atom
            or not isinstance(atom[0], str)
            or atom[0] in ("not", "forall", "when")
        ):
            raise _err(f"{format_term(e)} is not an atom or (not atom)", form, self.source)
        atom = tuple(atom)
        if not qvars and not conds:
            out.append((delete, atom))
        else:
            cond = () if not conds else (conds[0] if len(conds) == 1 else ("and", *conds))
            out.append((delete, ("forall", qvars, cond, (atom,))))

    def operator(self, a: HddlAction) -> Operator:
        form = _Line(a.line)
        checks = tuple((self.tp(t), v) for v, t in zip(a.params, a.types))
        pre = checks + tuple(self.goal(c, form) for c in _conjuncts(a.precondition))
        effects: list[tuple[bool, Any]] = []
        cost: list[Any] = []
        self.effects(a.effect, (), (), effects, cost, form)
        total: Any = 1.0
        if cost:
            if not all(isinstance(c, (int, float)) for c in cost):
                raise _err(f"action {a.name}: (increase (total-cost) ...) must be a number", form, self.source)
            total = float(sum(cost))
        # the model applies a list's items last first; keep PDDL's written order
        dels = tuple(x for d, x in reversed(effects) if d)
        adds = tuple(x for d, x in reversed(effects) if not d)
        return Operator(("!" + a.name, *a.params), pre, dels, adds, total, line=a.line, origin=self.source)

    def tasks(self, m: HddlMethod, source: str) -> TaskList:
        form = _Line(m.line)
        what = f"method {m.name}" if m.name != TOP else "the problem's :htn"
        atoms = {
            tid: TaskAtom(self.task_name(str(atom[0]), form, source, len(atom) - 1, what), tuple(atom[1:]))
            for tid, atom in m.subtasks
        }
        if not atoms:
            return EMPTY_TASKS
        ids = [tid for tid, _ in m.subtasks]
        if m.total and len(m.ordering) == len(ids) - 1:
            return TaskList(True, tuple(atoms[i] for i in ids))
        before = _closure(ids, m.ordering)
        if any((i, i) in before for i in ids):
            raise _err(f"{what}: the ordering constraints have a cycle", form, source)
        tl = _series_parallel(ids, before, atoms)
        if tl is None:
            raise _err(
                f"{what}: its ordering is a partial order that is not series-parallel, which SHOP task "
                "lists (:ordered/:unordered) cannot express",
                form,
                source,
            )
        return tl if isinstance(tl, TaskList) else TaskList(True, (tl,))


class _Line:
    """Stands for a form in messages when only its line is known."""

    def __init__(self, line: int | None) -> None:
        self.line = line
        self.column = None


def _closure(ids: Sequence[str], pairs: Sequence[tuple[str, str]]) -> set[tuple[str, str]]:
    succ: dict[str, set[str]] = {i: set() for i in ids}
    for a, b in pairs:
        succ[a].add(b)
    out: set[tuple[str, str]] = set()
    for i in ids:
        stack = list(succ[i])
        seen: set[str] = set()
        while stack:
            j = stack.pop()
            if j in seen:
                continue
            seen.add(j)
            out.add((i, j))
            stack.extend(succ[j])
    return out


def _components(ids: Sequence[str], linked: Any) -> list[list[str]]:
    left = list(ids)
    comps: list[list[str]] = []
    while left:
        comp = [left.pop(0)]
        k = 0
        while k < len(comp):
            x = comp[k]
            joined = [y for y in left if linked(x, y)]
            for y in joined:
                left.remove(y)
            comp.extend(joined)
            k += 1
        comps.append(sorted(comp, key=ids.index))
    return comps


def _series_parallel(
    ids: Sequence[str], before: set[tuple[str, str]], atoms: dict[str, TaskAtom]
) -> TaskAtom | TaskList | None:
    if len(ids) == 1:
        return atoms[ids[0]]

    def comparable(a: str, b: str) -> bool:
        return (a, b) in before or (b, a) in before

    parts = _components(ids, comparable)
    ordered = False
    if len(parts) == 1:
        parts = _components(ids, lambda a, b: not comparable(a, b))
        if len(parts) == 1:
            return None
        parts.sort(key=lambda comp: min(sum((x, c) in before for x in ids) for c in comp))
        ordered = True
    items: list[TaskAtom | TaskList] = []
    for comp in parts:
        sub = _series_parallel(comp, before, atoms)
        if sub is None:
            return None
        if isinstance(sub, TaskList) and sub.ordered == ordered:
            items.extend(sub.items)
        else:
            items.append(sub)
    return TaskList(ordered, tuple(items))


def translate(d: HddlDomain, p: HddlProblem) -> Translation:
    """The planner's model of an HDDL domain and problem."""
    tr = _Translator(d)
    dsource = d.source or "<domain>"
    psource = p.source or "<problem>"
    operators = [tr.operator(a) for a in d.actions]
    methods: list[Method] = []
    preconditions: dict[str, Term] = {}
    by_name: dict[str, HddlMethod] = {}
    for m in d.methods:
        form = _Line(m.line)
        if m.name in by_name:
            raise _err(f"method {m.name} is defined twice", form, dsource)
        by_name[m.name] = m
        task = m.task
        tname = str(task[0])
        if tname not in d.tasks:
            raise _err(f"method {m.name}: its :task {tname} is not a declared (:task ...)", form, dsource)
        if len(d.tasks[tname].params) != len(task) - 1:
            raise _err(f"method {m.name}: task {tname} takes {len(d.tasks[tname].params)} arguments", form, dsource)
        declared = set(m.params)
        for v in _vars_in((task, m.precondition, m.constraints, tuple(a for _, a in m.subtasks))):
            if v not in declared and not _quantified(v, (m.precondition, m.constraints)):
                raise _err(f"method {m.name}: variable {v} is not among its :parameters", form, dsource)
        pre = tr.precondition(m.params, m.types, m.precondition, m.constraints, form)
        preconditions[m.name] = pre
        methods.append(Method(task, (Branch(m.name, pre, tr.tasks(m, dsource)),), line=m.line, origin=dsource))
    top = p.htn or HddlMethod(TOP, (), (), (TOP,), (), (), (), (), True, p.line)
    tasks = tr.tasks(top, psource)
    if top.params or _conjuncts(top.constraints):
        pre = tr.precondition(top.params, top.types, (), top.constraints, _Line(top.line))
        preconditions[TOP] = pre
        methods.append(Method((TOP,), (Branch(TOP, pre, tasks),), line=top.line, origin=psource))
        tasks = TaskList(True, (TaskAtom(TOP, ()),))
    if _conjuncts(p.goal):
        operators.append(Operator((GOAL,), tuple(tr.goal(c, _Line(p.line)) for c in _conjuncts(p.goal)), (), (), 0.0))
        tasks = TaskList(True, (*(tasks.items if tasks.ordered else (tasks,)), TaskAtom(GOAL, ())))
    domain = Domain(d.name, tuple(operators), tuple(methods), (EQUALITY,), source=dsource)
    state: dict[Atom, None] = {}
    for atom in p.init:
        state[atom] = None
    for objs in (d.constants, p.objects):
        for o, t in objs.items():
            for a in d.ancestors(t):
                state[(type_predicate(a), o)] = None
    problem = Problem(p.name, d.name, tuple(state), tasks, source=psource, line=p.line)
    return Translation(d, p, domain, problem, top, by_name, preconditions)


def _vars_in(t: Any) -> Iterator[Var]:
    if isinstance(t, Var):
        yield t
    elif isinstance(t, tuple):
        for x in t:
            yield from _vars_in(x)


def _quantified(v: Var, goals: Any) -> bool:
    """Whether ``v`` is bound by a forall/exists somewhere in ``goals``."""
    if isinstance(goals, tuple) and goals:
        if goals[0] in ("forall", "exists") and len(goals) == 3 and isinstance(goals[1], tuple) and v in goals[1]:
            return True
        return any(_quantified(v, g) for g in goals)
    return False


def load(
    domain_text: str, problem_text: str, domain_source: str = "<domain>", problem_source: str = "<problem>"
) -> Translation:
    return translate(parse_hddl_domain(domain_text, domain_source), parse_hddl_problem(problem_text, problem_source))


# ------------------------------------------------------------------------------------ IPC plan output


def _name(term: Term) -> str:
    return format_term(term)


def ipc_plan(plan: Plan) -> str:
    """``plan`` in the IPC 2020 plan format: the actions, the root tasks, and every decomposition
    ``id task args -> method child-ids``.  Needs the plan's decomposition tree."""
    if plan.tree is None:
        raise ValueError("an IPC plan needs the plan's decomposition tree (plan with trees=True)")
    lines = ["==>"]
    kept: dict[int, int] = {}
    for i, s in enumerate(plan.steps):
        if s.name == GOAL:
            continue
        kept[i] = len(kept)
        lines.append(" ".join([str(kept[i]), s.name[1:], *(_name(a) for a in s.args)]))
    next_id = len(kept)
    decompositions: list[str] = []

    def ids(nodes: Sequence[TreeNode]) -> list[int]:
        nonlocal next_id
        out: list[int] = []
        for n in nodes:
            if n.step is not None:
                if n.step in kept:
                    out.append(kept[n.step])
                continue
            if n.task and n.task[0] == TOP:  # the :htn's parameters: its children are the roots
                out.extend(ids(n.children))
                continue
            my = next_id
            next_id += 1
            line_at = len(decompositions)
            decompositions.append("")
            children = ids(n.children)
            text = " ".join([str(my), *(_name(t) for t in n.task)])
            decompositions[line_at] = f"{text} -> {n.branch or n.method} " + " ".join(map(str, children))
            out.append(my)
        return out

    roots = ids(plan.tree.roots)
    lines.append("root " + " ".join(map(str, roots)))
    lines.extend(d.rstrip() for d in decompositions)
    lines.append("<==")
    return "\n".join(lines) + "\n"


@dataclass(frozen=True)
class IpcPlan:
    actions: tuple[tuple[int, Atom], ...]
    roots: tuple[int, ...]
    decompositions: dict[int, tuple[Atom, str, tuple[int, ...]]]


def parse_ipc_plan(text: str, source: str = "<plan>") -> IpcPlan:
    """Read the IPC 2020 plan format (the part between ``==>`` and ``<==``)."""
    lines = text.splitlines()
    start = next((i for i, ln in enumerate(lines) if ln.strip() == "==>"), None)
    if start is None:
        raise ShopSyntaxError("no '==>' line: not an IPC 2020 plan", source=source, line=1)
    actions: list[tuple[int, Atom]] = []
    roots: tuple[int, ...] | None = None
    decomps: dict[int, tuple[Atom, str, tuple[int, ...]]] = {}
    seen: set[int] = set()
    ended = False
    for n, raw in enumerate(lines[start + 1 :], start + 2):
        ln = raw.split(";", 1)[0].strip()
        if not ln:
            continue
        if ln == "<==":
            ended = True
            break
        words = ln.split()
        try:
            if words[0] == "root":
                if roots is not None:
                    raise ShopSyntaxError("a second 'root' line", source=source, line=n)
                roots = tuple(int(w) for w in words[1:])
                continue
            ident = int(words[0])
            if ident in seen:
                raise ShopSyntaxError(f"id {ident} is used twice", source=source, line=n)
            seen.add(ident)
            if "->" in words:
                k = words.index("->")
                if k < 2 or k + 1 >= len(words):
                    raise ShopSyntaxError("'ID task args -> method child-ids' expected", source=source, line=n)
                decomps[ident] = (
                    tuple(_word(w) for w in words[1:k]),
                    words[k + 1].lower(),
                    tuple(int(w) for w in words[k + 2 :]),
                )
            else:
                if roots is not None:
                    raise ShopSyntaxError("an action after the 'root' line", source=source, line=n)
                if len(words) < 2:
                    raise ShopSyntaxError("'ID action args' expected", source=source, line=n)
                actions.append((ident, tuple(_word(w) for w in words[1:])))
        except ValueError:
            raise ShopSyntaxError(f"{ln!r}: ids must be integers", source=source, line=n) from None
    del ended  # pandaPIparser reads plans without the closing '<==' too
    return IpcPlan(tuple(actions), roots or (), decomps)


def _word(w: str) -> Term:
    w = w.lower()
    try:
        return int(w)
    except ValueError:
        return w


# ------------------------------------------------------------------------ the model written as HDDL


class NotExpressible(Exception):
    """The SHOP domain uses a construct HDDL cannot express."""


def write_hddl(domain: Domain, problem: Problem | None = None) -> tuple[str, str]:
    """A SHOP domain (and problem) as HDDL text: operators become actions, each method branch an HDDL
    method whose precondition also says that no earlier branch applies (SHOP's if-then-else), axioms
    (which HDDL lacks) are expanded into the preconditions that use them (recursive axioms cannot be),
    ``(:first ...)`` becomes its conjunction (HDDL has no cut: every binding is a plan, a superset of
    SHOP's), ``!!`` bookkeeping operators become actions named ``bookkeeping_NAME``.  Every object is
    of type ``object``; costs are dropped.  Raises :class:`NotExpressible` naming what HDDL lacks."""
    return _HddlWriter(domain).write(problem)


class _HddlWriter:
    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.axioms: dict[str, list[Axiom]] = {}
        for a in domain.axioms:
            self.axioms.setdefault(a.name, []).append(a)
        self.fresh = itertools.count(1)
        self.predicates: dict[str, int] = {}
        self.constants: set[str] = set()
        self.problems: list[str] = []
        self.extra: dict[str, list[Var]] = {}
        for op in domain.operators:
            in_effects = set(_vars_in((op.delete, op.add)))
            head = set(_vars_in(op.head))
            self.extra[op.name] = [
                v for v in dict.fromkeys(_vars_in(op.precondition)) if v in in_effects and v not in head
            ]
        self.fresh_vars: list[Var] = []
        self.possible: set[str] | None = None

    def opname(self, name: str) -> str:
        if name.startswith("!!"):
            return "bookkeeping_" + name[2:]
        return name[1:] if name.startswith("!") else name

    def term(self, t: Term) -> str:
        if isinstance(t, (int, float)) and not isinstance(t, bool):
            t = "n" + str(t).replace(".", "_").replace("-", "m")  # HDDL names are not numbers
        if isinstance(t, str) and not isinstance(t, Var):
            self.constants.add(t)
        return format_term(t)

    def atom(self, a: Atom) -> str:
        if not a or not isinstance(a[0], str):
            raise NotExpressible(f"{format_term(a)} is not an atom")
        return "(" + " ".join([a[0], *(self.term(x) for x in a[1:])]) + ")"

    def goal(self, g: Any, bound: set[Var], depth: int = 0) -> str:
        """``g`` as an HDDL goal.  ``bound``: the variables SHOP's left-to-right proof has bound before
        ``g`` (updated with the ones ``g`` binds); a ``not`` over variables not bound yet is SHOP's
        "there is none", written ``(not (exists (?v) ...))``."""
        if depth > 50:
            raise NotExpressible("axioms nested more than 50 deep (recursive axioms cannot be expanded)")
        if isinstance(g, Var) or not isinstance(g, tuple):
            raise NotExpressible(f"the goal {format_term(g)} (a variable or constant)")
        if not g:
            return "(and)"
        if isinstance(g[0], tuple):
            return self.conj(g, bound, depth)
        head = g[0]
        if head in ("and", ":first"):
            return self.conj(tuple(g[1:]), bound, depth)
        if head == "not":
            unbound = [v for v in dict.fromkeys(_vars_in(g[1])) if v not in bound]
            inner = self.goal(g[1], set(bound) | set(unbound), depth)
            if unbound:
                inner = f"(exists ({self.params(unbound)}) {inner})"
            return f"(not {inner})"
        if head == "or":
            alts = []
            after: set[Var] = set(bound)
            for x in g[1:]:
                b = set(bound)
                alts.append(self.goal(x, b, depth))
                after |= b
            bound |= after
            return "(or " + " ".join(alts) + ")"
        if head == "imply":
            return f"(imply {self.goal(g[1], set(bound), depth)} {self.goal(g[2], set(bound), depth)})"
        if head in ("forall", "exists") and len(g) == 4:
            vs = g[1] if isinstance(g[1], tuple) else (g[1],)
            inside = set(bound) | set(vs)
            cond = self.goal(g[2], inside, depth)
            body = self.goal(g[3], inside, depth)
            inner = f"(imply {cond} {body})" if head == "forall" else f"(and {cond} {body})"
            return f"({head} ({self.params(vs)}) {inner})"
        if head in ("eval", "call", "assign", "assign*", "setof", "bagof", ":sort-by", "enforce") or head.startswith(
            ":"
        ):
            raise NotExpressible(f"({head} ...) (Lisp evaluation) in {format_term(g)}")
        if head in self.axioms:
            text = self.expand(g, bound, depth)
        else:
            if head != "=":
                self.predicates.setdefault(head, len(g) - 1)
            text = self.atom(g)
        bound.update(_vars_in(g))
        return text

    def conj(self, gs: tuple[Any, ...], bound: set[Var], depth: int) -> str:
        parts = [self.goal(x, bound, depth) for x in gs]
        return parts[0] if len(parts) == 1 else "(and " + " ".join(parts) + ")"

    def expand(self, g: Atom, bound: set[Var], depth: int) -> str:
        """An axiom call as the disjunction of its branches (each: it holds and no earlier one does)."""
        alts: list[str] = []
        for axiom in self.axioms[g[0]]:
            mapping: dict[Var, Term] = {}
            n = next(self.fresh)
            ok = True
            for hv, gv in zip(axiom.head[1:], g[1:]):
                if isinstance(hv, Var):
                    if hv in mapping and mapping[hv] != gv:
                        ok = False
                    mapping[hv] = gv
                elif hv != gv and not isinstance(gv, Var):
                    ok = False
                elif hv != gv:
                    raise NotExpressible(f"axiom {format_term(axiom.head)} with a constant in its head")
            if not ok or len(axiom.head) != len(g):
                continue
            earlier: list[str] = []
            for branch in axiom.branches:
                body = branch.precondition
                if self.never(body):
                    continue
                local = [v for v in dict.fromkeys(_vars_in(body)) if v not in mapping]
                renamed = {**mapping, **{v: Var(f"{v.name}_{n}") for v in local}}
                inside = set(bound) | set(_vars_in(g[1:]))
                text = self.goal(_rename(body, renamed), inside, depth + 1) if body else "(and)"
                local = [v for v in local if renamed[v] in inside]  # the rest are quantified inside a not
                if local:
                    text = f"(exists ({self.params([renamed[v] for v in local])}) {text})"
                alts.append("(and " + " ".join([*earlier, text]) + ")" if earlier else text)
                earlier.append(f"(not {text})")
        if not alts:
            return "(or)"
        return alts[0] if len(alts) == 1 else "(or " + " ".join(alts) + ")"

    def effects(self, items: Term, negate: bool) -> list[str]:
        if isinstance(items, Var):
            raise NotExpressible("an effect list held by a variable")
        out: list[str] = []
        for e in items:
            if isinstance(e, tuple) and e and e[0] == ":protection":
                continue
            if isinstance(e, tuple) and e and e[0] == "forall" and len(e) == 4:
                vs = e[1] if isinstance(e[1], tuple) else (e[1],)
                body = e[3] if e[3] and isinstance(e[3][0], tuple) else (e[3],)
                inner = " ".join(self.effects(body, negate))
                cond = self.goal(e[2], set(vs)) if e[2] else "(and)"
                eff = f"(when {cond} (and {inner}))"
                if vs:
                    typed = " ".join(f"{format_term(v)} - object" for v in vs)
                    eff = f"(forall ({typed}) {eff})"
                out.append(eff)
                continue
            if not isinstance(e, tuple):
                raise NotExpressible(f"the effect {format_term(e)}")
            self.predicates.setdefault(e[0], len(e) - 1)
            out.append(f"(not {self.atom(e)})" if negate else self.atom(e))
        return out

    def params(self, vs: Sequence[Term]) -> str:
        return " ".join(f"{format_term(v)} - object" for v in vs)

    def subtasks(self, tl: TaskList) -> tuple[str, str]:
        """(":ordered-subtasks (and ...)", "") for an ordered flat list; else ":subtasks" with ids and
        the ordering of the nested lists."""
        atoms = list(tl.atoms())
        if tl.ordered and all(isinstance(i, TaskAtom) for i in tl.items):
            body = " ".join(self.task(a) for a in atoms)
            return f":ordered-subtasks (and {body})", ""
        ids: dict[int, str] = {}

        def walk(item: TaskAtom | TaskList) -> tuple[list[str], list[str]]:  # (first ids, last ids)
            if isinstance(item, TaskAtom):
                tid = f"task{len(ids)}"
                ids[id(item)] = tid
                return [tid], [tid]
            firsts: list[str] = []
            lasts: list[str] = []
            prev: list[str] | None = None
            for sub in item.items:
                f, last = walk(sub)
                if item.ordered:
                    if prev is not None:
                        order.extend(f"(< {a} {b})" for a in prev for b in f)
                    else:
                        firsts = f
                    prev = last
                    lasts = last
                else:
                    firsts += f
                    lasts += last
            return firsts, lasts

        order: list[str] = []
        walk(tl)
        body = " ".join(f"({ids[id(a)]} {self.task(a)})" for a in atoms)
        return f":subtasks (and {body})", (f":ordering (and {' '.join(order)})" if order else "")

    def task(self, a: TaskAtom) -> str:
        name = self.opname(a.name) if a.primitive else a.name
        args = [self.term(x) for x in a.args]
        for v in self.extra.get(a.name, []) if a.primitive else []:
            fresh = Var(f"{v.name}_{next(self.fresh)}")
            self.fresh_vars.append(fresh)
            args.append(format_term(fresh))
        return "(" + " ".join([name, *args]) + ")"

    def never(self, precondition: Term) -> bool:
        """Whether a conjunction has an atom no state of the problem can hold: its predicate is not in
        the initial state and no operator adds it (the deliberation layer's ``(clock ?t)`` when it plans
        without time).  Such a branch is left out, which keeps Lisp it may have out of the HDDL."""
        if self.possible is None or not isinstance(precondition, tuple):
            return False
        conj = precondition if precondition and isinstance(precondition[0], tuple) else (precondition,)
        if any(isinstance(g, tuple) and g and g[0] in (":first", "and") for g in conj):
            return any(
                self.never(tuple(g[1:])) for g in conj if isinstance(g, tuple) and g and g[0] in (":first", "and")
            )
        return any(
            isinstance(g, tuple)
            and g
            and isinstance(g[0], str)
            and g[0] not in self.possible
            and g[0] not in self.axioms
            and g[0] not in _SPECIAL
            for g in conj
        )

    def write(self, problem: Problem | None) -> tuple[str, str]:
        d = self.domain
        if problem is not None:
            possible = {a[0] for a in problem.state}
            for op in d.operators:
                possible.update(x for x in _heads(op.add))
            self.possible = possible
        actions: list[str] = []
        for op in d.operators:
            try:
                vs = list(dict.fromkeys(_vars_in((op.head, op.precondition))))
                pre = self.goal(op.precondition, set(_vars_in(op.head))) if op.precondition else "(and)"
                effs = self.effects(op.delete, True) + self.effects(op.add, False)
                extra = [v for v in dict.fromkeys(_vars_in((op.delete, op.add))) if v not in vs]
                if extra:
                    raise NotExpressible(f"effect variables {', '.join(map(str, extra))} bound by nothing")
                local = [v for v in vs if v not in op.head[1:]]
                # variables only the precondition binds but the effects use become parameters (the
                # methods that call the operator pass fresh variables for them); the rest are existential
                extra = self.extra.get(op.name, [])
                local = [v for v in local if v not in extra]
                if local:
                    pre = f"(exists ({self.params(local)}) {pre})"
                actions.append(
                    f"  (:action {self.opname(op.name)}\n    :parameters ({self.params([*op.head[1:], *extra])})\n"
                    f"    :precondition {pre}\n    :effect (and {' '.join(effs)}))"
                )
            except NotExpressible as exc:
                self.problems.append(f"operator {op.name}: {exc}")
        tasks: dict[str, int] = {}
        methods: list[str] = []
        for m in d.methods:
            tasks.setdefault(m.name, len(m.head) - 1)
            earlier: list[str] = []
            for k, br in enumerate(m.branches):
                if self.never(br.precondition):
                    continue
                try:
                    label = f"{m.name}__{br.name or 'branch'}_{k}"
                    head = "(" + " ".join([m.name, *(self.term(x) for x in m.head[1:])]) + ")"
                    pre = self.goal(br.precondition, set(_vars_in(m.head))) if br.precondition else "(and)"
                    tl = br.tasks or EMPTY_TASKS
                    self.fresh_vars = []
                    sub, order = self.subtasks(tl) if tl.items else (":ordered-subtasks (and)", "")
                    vs = list(dict.fromkeys(_vars_in((m.head, br.precondition, tl)))) + self.fresh_vars
                    for a in tl.atoms():
                        if not a.primitive:
                            tasks.setdefault(a.name, len(a.args))
                    precondition = "(and " + " ".join([*earlier, pre]) + ")" if earlier else pre
                    methods.append(
                        f"  (:method {label}\n    :parameters ({self.params(vs)})\n    :task {head}\n"
                        f"    :precondition {precondition}\n    {sub}" + (f"\n    {order}" if order else "") + ")"
                    )
                    local = [v for v in dict.fromkeys(_vars_in(br.precondition)) if v not in m.head[1:]]
                    neg = pre
                    if local:
                        neg = f"(exists ({self.params(local)}) {pre})"
                    earlier.append(f"(not {neg})")
                except NotExpressible as exc:
                    self.problems.append(f"method {m.name} branch {br.name or k}: {exc}")
        if self.problems:
            raise NotExpressible("; ".join(self.problems))
        tasks_text = "\n".join(
            f"  (:task {t} :parameters ({' '.join(f'?a{i} - object' for i in range(n))}))" for t, n in tasks.items()
        )
        problem_text = ""
        domain_constants = set(self.constants)
        if problem is not None:
            for atom in problem.state:
                self.predicates.setdefault(atom[0], len(atom) - 1)
            before = set(self.constants)
            self.constants = set()
            init = "\n".join("    " + self.atom(a) for a in problem.state)
            sub, order = self.subtasks(problem.tasks) if problem.tasks.items else (":ordered-subtasks (and)", "")
            objects = self.constants - domain_constants
            self.constants = before
            problem_text = (
                f"(define (problem {problem.name})\n  (:domain {d.name})\n"
                f"  (:objects {' '.join(sorted(objects))} - object)\n"
                f"  (:htn :parameters () {sub}" + (f" {order}" if order else "") + ")\n"
                f"  (:init\n{init})\n)\n"
            )
        preds = "\n".join(
            f"    ({p} {' '.join(f'?a{i} - object' for i in range(n))})".replace(" )", ")")
            for p, n in sorted(self.predicates.items())
        )
        constants = f"  (:constants {' '.join(sorted(domain_constants))} - object)\n" if domain_constants else ""
        domain_text = (
            f"(define (domain {d.name})\n"
            "  (:requirements :typing :hierarchy :method-preconditions :negative-preconditions "
            ":disjunctive-preconditions :universal-preconditions :existential-preconditions "
            ":conditional-effects :equality)\n"
            f"{constants}"
            f"  (:predicates\n{preds})\n{tasks_text}\n\n"
            + "\n\n".join(methods)
            + "\n\n"
            + "\n\n".join(actions)
            + "\n)\n"
        )
        return domain_text, problem_text


_SPECIAL = frozenset(
    {
        "and",
        "or",
        "not",
        "imply",
        "forall",
        "exists",
        "=",
        "eval",
        "call",
        "assign",
        "assign*",
        "setof",
        "bagof",
        "enforce",
    }
)


def _heads(effects: Term) -> Iterator[str]:
    """The predicates an add list can make true (through forall effects too)."""
    if not isinstance(effects, tuple):
        return
    for e in effects:
        if isinstance(e, tuple) and e and e[0] == "forall" and len(e) == 4:
            body = e[3] if e[3] and isinstance(e[3][0], tuple) else (e[3],)
            yield from _heads(body)
        elif isinstance(e, tuple) and e and isinstance(e[0], str):
            yield e[0]


def _rename(t: Any, mapping: dict[Var, Term]) -> Any:
    if isinstance(t, Var):
        return mapping.get(t, t)
    if isinstance(t, tuple):
        return tuple(_rename(x, mapping) for x in t)
    return t


def export_hddl(domain_text: str, problem_text: str, directory: Path) -> str | None:
    """Write SHOP domain and problem text as ``domain.hddl`` and ``problem.hddl`` in ``directory``
    (``--hddl-out``); the reason, when HDDL cannot express the domain (nothing is written then)."""
    from .loader import parse_domain, parse_problems

    domain = parse_domain(domain_text, "domain.lisp")
    problems = parse_problems(problem_text, "problem.lisp")
    try:
        hddl_domain, hddl_problem = write_hddl(domain, problems[0] if problems else None)
    except NotExpressible as exc:
        return f"HDDL cannot express the domain: {exc}"
    directory.mkdir(parents=True, exist_ok=True)
    (directory / "domain.hddl").write_text(hddl_domain)
    (directory / "problem.hddl").write_text(hddl_problem)
    return None
