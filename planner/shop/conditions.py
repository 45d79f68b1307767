"""Preconditions compiled once into closures: SHOP's theorem prover without re-interpreting terms.

A compiled goal is ``solve(env, k) -> bool``: it binds variable slots of ``env`` (a list), calls the
continuation ``k()`` once per solution, undoes its own bindings, and returns True as soon as a ``k()``
returns True (that is how "first solution" stops the search).  Conjunctions are chains of
continuations, so backtracking is ordinary control flow and nothing is copied per solution.

Satisfier order follows SHOP3 exactly, because SHOP's plans depend on it:

* ``first`` mode (operator preconditions, ``:first``): candidates in state order (newest fact first,
  see :mod:`planner.shop.state`), facts before axioms, axioms in the order written, depth first.
* ``all`` mode (method preconditions): SHOP3 gathers every answer and, at every choice point, puts the
  answers of later candidates in front (``shop-union`` of new answers with old ones) -- which is the
  reverse of the depth-first order, with facts still before axioms.  We enumerate depth first with
  axioms before facts and reverse the whole list, dropping repeated answers (SHOP keeps each answer
  once, by the values of the query's variables).
"""

from __future__ import annotations

import functools
import operator
import time

from .errors import ShopError, UnboundVariableError
from .lisp import UNBOUND, LispCompiler, strip, truthy
from .state import _DEEP
from .terms import DottedList, Var, format_term

FIRST = "first"
ALL = "all"
_DYNAMIC_CACHE = 20_000


def _true_k():
    return True


class Scope:
    """Variable -> slot numbering for one clause (operator, method, axiom, or a dynamic goal)."""

    def __init__(self):
        self.slots: dict[Var, int] = {}

    def slot(self, var: Var) -> int:
        s = self.slots.get(var)
        if s is None:
            s = self.slots[var] = len(self.slots)
        return s

    def __len__(self):
        return len(self.slots)

    def names(self) -> list[str]:
        return [v.name for v in self.slots]


# -- patterns: ('c', value) | ('v', slot) | ('l', (patterns...)) | ('d', (patterns...), tail) ------
def compile_pattern(term, scope: Scope):
    if isinstance(term, Var):
        return ("v", scope.slot(term))
    if isinstance(term, tuple):
        parts = tuple(compile_pattern(t, scope) for t in term)
        if all(p[0] == "c" for p in parts):
            return ("c", tuple(p[1] for p in parts))
        return ("l", parts)
    if isinstance(term, DottedList):
        return ("d", tuple(compile_pattern(t, scope) for t in term.items), compile_pattern(term.tail, scope))
    return ("c", term)


def tuple_builder(parts):
    """``fn(env) -> tuple`` for a list of ('c' | 'v') patterns, built with C-level item access; the
    tuple may contain UNBOUND (callers check with ``UNBOUND in t``).  None for other patterns."""
    if not all(q[0] in ("c", "v") for q in parts):
        return None
    if not parts:
        return lambda env: ()
    if all(q[0] == "v" for q in parts):
        slots = [q[1] for q in parts]
        if len(slots) == 1:
            s0 = slots[0]
            return lambda env: (env[s0],)
        getter = operator.itemgetter(*slots)
        return getter
    if parts[0][0] == "c" and all(q[0] == "v" for q in parts[1:]):
        head = (parts[0][1],)
        slots = [q[1] for q in parts[1:]]
        if not slots:
            return lambda env: head
        if len(slots) == 1:
            s0 = slots[0]
            return lambda env: head + (env[s0],)
        getter = operator.itemgetter(*slots)
        return lambda env: head + getter(env)
    spec = [(q[0] == "v", q[1]) for q in parts]
    return lambda env: tuple(env[x] if is_var else x for is_var, x in spec)


def build(p, env):
    """The value of pattern ``p`` under ``env``, or UNBOUND if some variable in it has no value."""
    kind = p[0]
    if kind == "c":
        return p[1]
    if kind == "v":
        return env[p[1]]
    if kind == "l":
        out = []
        for q in p[1]:
            v = build(q, env)
            if v is UNBOUND:
                return UNBOUND
            out.append(v)
        return tuple(out)
    items = []
    for q in p[1]:
        v = build(q, env)
        if v is UNBOUND:
            return UNBOUND
        items.append(v)
    tail = build(p[2], env)
    if tail is UNBOUND:
        return UNBOUND
    if isinstance(tail, tuple):
        return tuple(items) + tail
    if isinstance(tail, DottedList):
        return DottedList(tuple(items) + tail.items, tail.tail)
    return DottedList(tuple(items), tail)


def match(p, value, env, trail) -> bool:
    """Unify pattern ``p`` with the ground ``value``, binding slots (recorded in ``trail``)."""
    kind = p[0]
    if kind == "v":
        cur = env[p[1]]
        if cur is UNBOUND:
            env[p[1]] = value
            trail.append(p[1])
            return True
        return cur == value
    if kind == "c":
        return p[1] == value
    if kind == "l":
        if not isinstance(value, tuple) or len(value) != len(p[1]):
            return False
        for q, v in zip(p[1], value):
            if not match(q, v, env, trail):
                return False
        return True
    items = p[1]
    if isinstance(value, tuple):
        if len(value) < len(items):
            return False
        for q, v in zip(items, value):
            if not match(q, v, env, trail):
                return False
        return match(p[2], value[len(items) :], env, trail)
    if isinstance(value, DottedList):
        if len(value.items) < len(items):
            return False
        for q, v in zip(items, value.items):
            if not match(q, v, env, trail):
                return False
        rest = value.items[len(items) :]
        return match(p[2], DottedList(rest, value.tail) if rest else value.tail, env, trail)
    return False


def undo(env, trail):
    for s in trail:
        env[s] = UNBOUND


class TimeUp(Exception):
    """Raised inside a long proof when the search's time limit has passed (caught by the search)."""


class Context:
    """What compiled goals need at run time: the domain's axioms, the current state, and the
    deadline that long proofs check now and then (a precondition can take longer than a node)."""

    def __init__(self, domain):
        self.domain = domain
        self.state = None
        self.deadline = None
        self._axiom_procs: dict = {}
        self._dynamic: dict = {}
        self.inferences = 0

    def axiom_procs(self, pred: str, arity: int):
        key = (pred, arity)
        procs = self._axiom_procs.get(key)
        if procs is None:
            procs = [AxiomProc(ax, self) for ax in self.domain.axioms_for(pred) if len(ax.head) - 1 == arity]
            self._axiom_procs[key] = procs
        return procs

    def dynamic_goal(self, value, mode):
        key = (value, mode)
        entry = self._dynamic.get(key)
        if entry is None:
            if len(self._dynamic) >= _DYNAMIC_CACHE:
                self._dynamic.clear()  # a compiled domain lives long; keep its caches bounded
            scope = Scope()
            solve = compile_goal(normalize(value), scope, mode, self, " in a goal bound at run time")
            entry = self._dynamic[key] = (solve, len(scope))
        return entry


def normalize(pre):
    """A precondition as one formula: () is true, a list of goals is their conjunction."""
    if isinstance(pre, Var):
        return pre
    if not isinstance(pre, tuple):
        raise ShopError(f"a precondition must be a list, got {format_term(pre)}")
    if not pre:
        return ("and",)
    if isinstance(pre[0], (tuple, Var)):
        return ("and",) + tuple(pre)
    return pre


class AxiomProc:
    """One axiom ``(:- head [name] tail ...)`` compiled for calls from a goal."""

    def __init__(self, axiom, ctx: Context):
        self.axiom = axiom
        self.ctx = ctx
        self.scope = Scope()
        self.head = [compile_pattern(a, self.scope) for a in axiom.head[1:]]
        self._branches: dict = {}
        self.where = f" in axiom {axiom.name}" + (f" (line {axiom.line})" if axiom.line else "")

    def branches(self, mode):
        br = self._branches.get(mode)
        if br is None:
            br = [
                compile_goal(normalize(b.precondition), self.scope, mode, self.ctx, self.where)
                for b in self.axiom.branches
            ]
            self._branches[mode] = br
        return br

    def call(self, env, cpats, mode, k) -> bool:
        branches = self.branches(mode)
        axenv = [UNBOUND] * len(self.scope)
        ctrail: list = []
        links: list = []
        for hp, cp in zip(self.head, cpats):
            if cp[0] == "v" and env[cp[1]] is UNBOUND:
                cs = cp[1]
                if hp[0] == "c":
                    env[cs] = hp[1]
                    ctrail.append(cs)
                elif hp[0] == "v" and axenv[hp[1]] is not UNBOUND:
                    env[cs] = axenv[hp[1]]
                    ctrail.append(cs)
                else:
                    links.append((cs, hp))
                continue
            value = build(cp, env)
            if value is UNBOUND:
                undo(env, ctrail)
                raise ShopError(
                    f"axiom {self.axiom.name} called with a partly bound structured argument "
                    f"{format_term(strip_pattern(cp))}; bind its variables first{self.where}"
                )
            if not match(hp, value, axenv, []):
                undo(env, ctrail)
                return False
        committed = False

        def k2():
            nonlocal committed
            committed = True
            bound = []
            for cs, hp in links:
                v = build(hp, axenv)
                if v is UNBOUND:
                    continue
                cur = env[cs]
                if cur is UNBOUND:
                    env[cs] = v
                    bound.append(cs)
                elif cur != v:
                    undo(env, bound)
                    return False
            r = k()
            undo(env, bound)
            return r

        ctx = self.ctx
        ctx.inferences += 1
        if ctx.deadline is not None and ctx.inferences & 1023 == 0 and time.perf_counter() > ctx.deadline:
            raise TimeUp()
        for br in branches:
            if br(axenv, k2):
                undo(env, ctrail)
                return True
            if committed:
                break
        undo(env, ctrail)
        return False


def strip_pattern(p):
    if p[0] == "c":
        return p[1]
    if p[0] == "v":
        return Var(f"?slot{p[1]}")
    return tuple(strip_pattern(q) for q in p[1])


def compile_goal(goal, scope: Scope, mode: str, ctx: Context, where: str = ""):
    """Compile one formula (already :func:`normalize`\\ d at the top) into ``solve(env, k)``."""
    if isinstance(goal, Var):
        return _compile_dynamic(goal, scope, mode, ctx, where)
    if not isinstance(goal, tuple) or not goal:
        raise ShopError(f"not a goal: {goal!r}{where}")
    head = goal[0]
    if isinstance(head, tuple) or isinstance(head, Var):
        return compile_goal(("and",) + tuple(goal), scope, mode, ctx, where)
    if not isinstance(head, str):
        raise ShopError(f"a goal must start with a predicate or a connective, got {format_term(goal)}{where}")
    handler = _CONNECTIVES.get(head)
    if handler is not None:
        return handler(goal, scope, mode, ctx, where)
    return _compile_atom(goal, scope, mode, ctx, where)


def _sub(goal, scope, mode, ctx, where):
    return compile_goal(normalize(goal), scope, mode, ctx, where)


def _compile_and(goal, scope, mode, ctx, where):
    parts = [compile_goal(g, scope, mode, ctx, where) for g in goal[1:]]
    if not parts:
        return lambda env, k: k()
    if len(parts) == 1:
        return parts[0]
    if len(parts) == 2:
        a, b = parts

        def and2(env, k):
            return a(env, lambda: b(env, k))

        return and2

    def chain(i):
        if i == len(parts) - 1:
            return parts[i]
        first, rest = parts[i], chain(i + 1)
        return lambda env, k: first(env, lambda: rest(env, k))

    return chain(0)


def _compile_or(goal, scope, mode, ctx, where):
    """SHOP3's ``or``: each disjunct's answers are gathered (in SHOP's order) and tried in turn, in
    either mode -- so even a just-one query takes the disjunct's first answer in SHOP's all-answers
    order, as SHOP3 does."""
    parts = [compile_goal(g, scope, ALL, ctx, where) for g in goal[1:]]

    def solve(env, k):
        for p in parts:
            snaps = _collect_all(p, env)
            if snaps and _restore_each(snaps, env, k):
                return True
        return False

    return solve


def _compile_not(goal, scope, mode, ctx, where):
    if len(goal) != 2:
        raise ShopError(f"(not ...) takes exactly one formula, got {format_term(goal)}{where}")
    inner = compile_goal(goal[1], scope, FIRST, ctx, where)

    def solve(env, k):
        if inner(env, _true_k):
            return False
        return k()

    return solve


def _compile_imply(goal, scope, mode, ctx, where):
    """SHOP3's ``(imply A B)`` is ``(or (not A) B)``."""
    if len(goal) != 3:
        raise ShopError(f"(imply A B) takes two formulas, got {format_term(goal)}{where}")
    return _compile_or(("or", ("not", goal[1]), goal[2]), scope, mode, ctx, where)


def _compile_enforce(goal, scope, mode, ctx, where):
    """SHOP3's ``(enforce clause message args...)``: the clause must hold, else planning stops."""
    if len(goal) < 2:
        raise ShopError(f"(enforce clause [message args...]) needs a clause{where}")
    inner = compile_goal(goal[1], scope, mode, ctx, where)
    message = " ".join(str(a) if isinstance(a, str) else format_term(a) for a in goal[2:])

    def solve(env, k):
        held = []

        def k1():
            held.append(True)
            return k()

        if inner(env, k1):
            return True
        if not held:
            raise ShopError(
                f"enforce failed: {format_term(strip(goal[1]))} does not hold"
                + (f" ({message})" if message else "")
                + where
            )
        return False

    return solve


def _compile_forall(goal, scope, mode, ctx, where):
    if len(goal) != 4 or not isinstance(goal[1], tuple):
        raise ShopError(f"(forall (?vars) bounds conditions) expected, got {format_term(goal)}{where}")
    bounds = _sub(goal[2], scope, FIRST, ctx, where)
    conds = _sub(goal[3], scope, FIRST, ctx, where)

    def solve(env, k):
        violated = []

        def each():
            if not conds(env, _true_k):
                violated.append(True)
                return True
            return False

        bounds(env, each)
        return False if violated else k()

    return solve


def _compile_exists(goal, scope, mode, ctx, where):
    if len(goal) != 4 or not isinstance(goal[1], tuple):
        raise ShopError(f"(exists (?vars) bounds condition) expected, got {format_term(goal)}{where}")
    bounds = _sub(goal[2], scope, FIRST, ctx, where)
    conds = _sub(goal[3], scope, FIRST, ctx, where)

    def solve(env, k):
        if bounds(env, lambda: conds(env, _true_k)):
            return k()
        return False

    return solve


def _lisp(scope, where):
    return LispCompiler(scope.slot, where)


def _compile_eval(goal, scope, mode, ctx, where):
    if len(goal) < 2:
        raise ShopError(f"(eval expression) needs an expression{where}")
    expr = goal[1] if len(goal) == 2 else tuple(goal[1:])
    fn = _lisp(scope, where).compile(expr)

    def solve(env, k):
        if truthy(fn(env)):
            return k()
        return False

    return solve


def _compile_call(goal, scope, mode, ctx, where):
    if len(goal) < 2:
        raise ShopError(f"(call function args...) needs a function{where}")
    fn = _lisp(scope, where).compile(tuple(goal[1:]))

    def solve(env, k):
        if truthy(fn(env)):
            return k()
        return False

    return solve


def _assign_target(goal, scope, where):
    if len(goal) != 3 or not isinstance(goal[1], Var):
        raise ShopError(f"({goal[0]} ?var expression) expected, got {format_term(goal)}{where}")
    return scope.slot(goal[1])


def _compile_assign(goal, scope, mode, ctx, where):
    slot = _assign_target(goal, scope, where)
    fn = _lisp(scope, where).compile(goal[2])

    def solve(env, k):
        value = fn(env)
        cur = env[slot]
        if cur is UNBOUND:
            env[slot] = value
            r = k()
            env[slot] = UNBOUND
            return r
        return k() if cur == value else False

    return solve


def _compile_assign_star(goal, scope, mode, ctx, where):
    slot = _assign_target(goal, scope, where)
    fn = _lisp(scope, where).compile(goal[2])

    def solve(env, k):
        values = fn(env)
        if not isinstance(values, tuple):
            values = (values,)
        cur = env[slot]
        for value in values:
            if cur is UNBOUND:
                env[slot] = value
                r = k()
                env[slot] = UNBOUND
                if r:
                    return True
            elif cur == value and k():
                return True
        return False

    return solve


def _collect_all(inner, env):
    """Every solution of ``inner`` (compiled in ALL mode) as env snapshots, in SHOP3's order."""
    natural = []

    def k():
        natural.append(tuple(env))
        return False

    inner(env, k)
    seen = set()
    out = []
    for snap in reversed(natural):
        if snap not in seen:
            seen.add(snap)
            out.append(snap)
    return out


def _compile_setof(goal, scope, mode, ctx, where):
    if len(goal) != 4 or not isinstance(goal[3], Var):
        raise ShopError(f"({goal[0]} term goal ?result) expected, got {format_term(goal)}{where}")
    term = compile_pattern(goal[1], scope)
    inner = compile_goal(goal[2], scope, ALL, ctx, where)
    out_slot = scope.slot(goal[3])
    distinct = goal[0] == "setof"

    def solve(env, k):
        values = []
        for snap in _collect_all(inner, env):
            v = build(term, snap)
            if v is UNBOUND:
                raise UnboundVariableError(
                    f"{goal[0]}: the collected term {format_term(goal[1])} is not bound by its goal{where}"
                )
            if distinct and v in values:
                continue
            values.append(v)
        if not values:
            return False
        result = tuple(values)
        cur = env[out_slot]
        if cur is UNBOUND:
            env[out_slot] = result
            r = k()
            env[out_slot] = UNBOUND
            return r
        return k() if cur == result else False

    return solve


def _restore_each(snaps, env, k):
    saved = env[:]
    for snap in snaps:
        env[:] = snap
        if k():
            env[:] = saved
            return True
    env[:] = saved
    return False


def _compile_first(goal, scope, mode, ctx, where):
    inner = compile_goal(normalize(tuple(goal[1:])), scope, FIRST, ctx, where)

    def solve(env, k):
        found = []

        def k1():
            found.append(tuple(env))
            return True

        inner(env, k1)
        if not found:
            return False
        return _restore_each(found, env, k)

    return solve


def sort_by_parts(goal, scope, ctx, where):
    """(:sort-by key [#'fn] goals): compiled key, comparison predicate and goal (ALL mode)."""
    if len(goal) == 3:
        key, fn, body = goal[1], None, goal[2]
    elif len(goal) == 4:
        key, fn, body = goal[1], goal[2], goal[3]
    else:
        raise ShopError(f"(:sort-by key [#'function] goals) expected, got {format_term(goal)}{where}")
    lisp = _lisp(scope, where)
    key_fn = lisp.compile(key)
    less = lisp.compile(fn)([]) if fn is not None else lisp.compile(("function", "<"))([])
    inner = compile_goal(normalize(body), scope, ALL, ctx, where)
    return key_fn, less, inner


def sorted_solutions(key_fn, less, inner, env):
    snaps = _collect_all(inner, env)
    keyed = [(key_fn(list(s)), s) for s in snaps]

    def cmp(a, b):
        if truthy(less(a[0], b[0])):
            return -1
        if truthy(less(b[0], a[0])):
            return 1
        return 0

    keyed.sort(key=functools.cmp_to_key(cmp))  # stable, like SBCL's list merge sort
    return [s for _, s in keyed]


def _compile_sort_by(goal, scope, mode, ctx, where):
    key_fn, less, inner = sort_by_parts(goal, scope, ctx, where)

    def solve(env, k):
        return _restore_each(sorted_solutions(key_fn, less, inner, env), env, k)

    return solve


def _compile_external(goal, scope, mode, ctx, where):
    return _sub(tuple(goal[1:]), scope, mode, ctx, where)


def _compile_dynamic(var, scope, mode, ctx, where):
    slot = scope.slot(var)

    def solve(env, k):
        value = env[slot]
        if value is UNBOUND:
            raise UnboundVariableError(f"the goal variable {var.name} has no value when it is proved{where}")
        inner, n = ctx.dynamic_goal(value, mode)
        return inner([UNBOUND] * n, k)

    return solve


def _compile_atom(goal, scope, mode, ctx, where):
    pred = goal[0]
    pats = [compile_pattern(strip(a), scope) for a in goal[1:]]
    n = len(pats)
    key = (pred, n)
    has_axioms = any(len(ax.head) - 1 == n for ax in ctx.domain.axioms_for(pred))

    if all(p[0] in ("c", "v") for p in pats):
        const_pos = [(i, p[1]) for i, p in enumerate(pats) if p[0] == "c"]
        var_pos = [(i, p[1]) for i, p in enumerate(pats) if p[0] == "v"]

        def from_state(env, k):
            pi = ctx.state.index.get(key)
            if pi is None:
                return False
            bound = list(const_pos)
            free = []
            for i, slot in var_pos:
                v = env[slot]
                if v is UNBOUND:
                    free.append((i, slot))
                else:
                    bound.append((i, v))
            if not free:
                vals = [None] * n
                for i, v in bound:
                    vals[i] = v
                if (pred, *vals) in pi.all:
                    return k()
                return False
            cands = pi.all
            args = pi.args
            for i, v in bound:
                b = args[i].get(v)
                if b is None:
                    return False
                if len(b) < len(cands):
                    cands = b
            for atom in reversed(cands):
                ok = True
                for i, v in bound:
                    if atom[i + 1] != v:
                        ok = False
                        break
                if not ok:
                    continue
                newly = []
                for i, slot in free:
                    cur = env[slot]
                    if cur is UNBOUND:
                        env[slot] = atom[i + 1]
                        newly.append(slot)
                    elif cur != atom[i + 1]:
                        ok = False
                        break
                if ok and k():
                    for s in newly:
                        env[s] = UNBOUND
                    return True
                for s in newly:
                    env[s] = UNBOUND
            return False
    else:

        def from_state(env, k):
            pi = ctx.state.index.get(key)
            if pi is None:
                return False
            vals = [build(p, env) for p in pats]
            if all(v is not UNBOUND for v in vals):
                return k() if (pred, *vals) in pi.all else False
            cands = pi.all
            for i, v in enumerate(vals):
                if v is not UNBOUND:
                    b = pi.args[i].get(v)
                    if b is None:
                        return False
                    if len(b) < len(cands):
                        cands = b
                elif pats[i][0] == "l":
                    # a partly bound list argument, e.g. (goal (on ?x ?y)) with ?x known: use the
                    # element index for every element that has a value
                    deep = pi.deep
                    for j, q in enumerate(pats[i][1]):
                        sub = build(q, env)
                        if sub is UNBOUND:
                            continue
                        d = deep.get((i, j))
                        b = d.get(sub) if d is not None else None
                        if not b:
                            # no list of this shape with this element; lists longer than the
                            # index limit are not in the element index, so fall back to a scan
                            if len(pats[i][1]) <= _DEEP:
                                return False
                            continue
                        if len(b) < len(cands):
                            cands = b
            for atom in reversed(cands):
                trail: list = []
                ok = True
                for i, p in enumerate(pats):
                    if not match(p, atom[i + 1], env, trail):
                        ok = False
                        break
                if ok and k():
                    undo(env, trail)
                    return True
                undo(env, trail)
            return False

    if not has_axioms:
        return from_state

    def from_axioms(env, k):
        for proc in ctx.axiom_procs(pred, n):
            if proc.call(env, pats, mode, k):
                return True
        return False

    if mode == FIRST:

        def solve(env, k):
            return from_state(env, k) or from_axioms(env, k)
    else:

        def solve(env, k):
            return from_axioms(env, k) or from_state(env, k)

    return solve


_CONNECTIVES = {
    "and": _compile_and,
    "or": _compile_or,
    "not": _compile_not,
    "imply": _compile_imply,
    "enforce": _compile_enforce,
    "forall": _compile_forall,
    "exists": _compile_exists,
    "eval": _compile_eval,
    "call": _compile_call,
    "assign": _compile_assign,
    "assign*": _compile_assign_star,
    "setof": _compile_setof,
    "bagof": _compile_setof,
    ":first": _compile_first,
    ":sort-by": _compile_sort_by,
    ":external": _compile_external,
}


class Condition:
    """A clause's precondition, compiled on first use for the mode the planner asks for."""

    def __init__(self, pre, scope: Scope, ctx: Context, where: str):
        self.pre = normalize(pre)
        self.scope = scope
        self.ctx = ctx
        self.where = where
        self._first = None
        self._all = None
        head = self.pre[0] if isinstance(self.pre, tuple) and self.pre else None
        self.kind = head if head in (":first", ":sort-by") else "plain"
        # compile eagerly so that errors (unsupported functions ...) surface when the clause is loaded
        self._compile_first()
        if self.kind != ":first":
            self._compile_all()

    def _compile_first(self):
        if self._first is None:
            self._first = compile_goal(self.pre, self.scope, FIRST, self.ctx, self.where)
        return self._first

    def _compile_all(self):
        if self._all is None:
            if self.kind == ":sort-by":
                self._all = sort_by_parts(self.pre, self.scope, self.ctx, self.where)
            else:
                self._all = compile_goal(self.pre, self.scope, ALL, self.ctx, self.where)
        return self._all

    def first(self, env):
        """The first satisfier (an env snapshot) in SHOP's just-one order, or None."""
        found = []

        def k():
            found.append(tuple(env))
            return True

        self._first(env, k)
        return found[0] if found else None

    def all(self, env):
        """Every satisfier in the order SHOP3's find-satisfiers returns them."""
        if self.kind == ":first":
            snap = self.first(env)
            return [snap] if snap is not None else []
        if self.kind == ":sort-by":
            key_fn, less, inner = self._all
            return sorted_solutions(key_fn, less, inner, env)
        return _collect_all(self._all, env)
