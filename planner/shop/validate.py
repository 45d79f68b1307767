"""An independent plan checker: replays a plan on the initial state, operator by operator.

It shares nothing with the search (no compiled conditions, no undo log): a plain set of atoms, a
naive unifier and a small prover for conjunctions, ``not``, ``or``, ``imply``, ``forall``/``exists``,
``enforce`` and the Lisp goals ``eval``/``call``/``assign`` (by the safe evaluator of
:mod:`planner.shop.lisp`).  Each step must name an operator of the domain, its precondition must hold,
its delete and add lists (``forall`` effects expanded in the state before the step) are applied
(deletes first, as SHOP does), and no protected condition may be violated afterwards.  What it cannot
check (``setof``, ``:sort-by``, ``assign*``) it refuses, rather than passing silently.  Axioms are proved
naively, first branch that holds (SHOP's if-then-else).
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from typing import Any, TypeAlias

from .errors import ShopError
from .hddl import GOAL, TOP, HddlMethod, IpcPlan, Translation, _closure, parse_ipc_plan
from .lisp import eval_value, strip
from .model import Atom, Axiom, Domain, Operator, Problem
from .plan import Step
from .terms import DottedList, Term, Var, format_term

Bindings: TypeAlias = dict[Var, Term]
Axioms: TypeAlias = dict[str, list[Axiom]]


class NotValidatable(Exception):
    """The plan uses a construct this checker does not implement."""


@dataclass(frozen=True)
class Validation:
    ok: bool
    steps_checked: int
    error: str | None = None
    final_state: frozenset[tuple[Any, ...]] = frozenset()


def _subst(term: Term, b: Bindings) -> Term:
    if isinstance(term, Var):
        if term in b:
            return _subst(b[term], b)
        return term
    if isinstance(term, tuple):
        return tuple(_subst(t, b) for t in term)
    if isinstance(term, DottedList):
        items = tuple(_subst(t, b) for t in term.items)
        tail = _subst(term.tail, b)
        return items + tail if isinstance(tail, tuple) else DottedList(items, tail)
    return term


def _unify(pat: Term, val: Term, b: Bindings | None) -> Bindings | None:
    if b is None:
        return None
    pat = _subst(pat, b)
    if isinstance(pat, Var):
        nb = dict(b)
        nb[pat] = val
        return nb
    if isinstance(pat, tuple) and isinstance(val, tuple):
        if len(pat) != len(val):
            return None
        for p, v in zip(pat, val):
            b = _unify(p, v, b)
            if b is None:
                return None
        return b
    if isinstance(pat, DottedList) and isinstance(val, tuple):
        n = len(pat.items)
        if len(val) < n:
            return None
        b = _unify(pat.items, val[:n], b)
        return None if b is None else _unify(pat.tail, val[n:], b)
    return b if pat == val else None


def _prove(goals: tuple[Term, ...], state: frozenset[Term], b: Bindings, axioms: Axioms) -> Iterator[Bindings]:
    """All bindings extending ``b`` under which the conjunction ``goals`` holds."""
    if not goals:
        yield b
        return
    g, rest = goals[0], goals[1:]
    if isinstance(g, Var):
        g = _subst(g, b)
    if not isinstance(g, tuple) or not g:
        raise NotValidatable(f"cannot check the goal {g!r}")
    head = g[0]
    if isinstance(head, tuple):
        yield from _prove(tuple(g) + rest, state, b, axioms)
        return
    if head == "and":
        yield from _prove(tuple(g[1:]) + rest, state, b, axioms)
        return
    if head == "not":
        if next(_prove((g[1],), state, b, axioms), None) is None:
            yield from _prove(rest, state, b, axioms)
        return
    if head == "or":
        for sub in g[1:]:
            for b2 in _prove((sub,), state, b, axioms):
                yield from _prove(rest, state, b2, axioms)
        return
    if head in ("forall", "exists") and len(g) == 4:
        qvars = g[1] if isinstance(g[1], tuple) else (g[1],)
        local = {v: b[v] for v in b if v not in qvars}
        found = None
        for b2 in _prove(_conj(g[2]), state, local, axioms):
            ok = next(_prove(_conj(g[3]), state, b2, axioms), None) is not None
            if ok != (head == "forall"):
                found = b2
                break
        if (found is None) == (head == "forall"):
            yield from _prove(rest, state, b, axioms)
        return
    if head == "imply" and len(g) == 3:
        if next(_prove((g[1],), state, b, axioms), None) is None:
            yield from _prove(rest, state, b, axioms)
        else:
            for b2 in _prove((g[2],), state, b, axioms):
                yield from _prove(rest, state, b2, axioms)
        return
    if head == "enforce" and len(g) >= 2:
        for b2 in _prove((g[1],), state, b, axioms):
            yield from _prove(rest, state, b2, axioms)
        return
    if head in ("eval", "call", "assign"):
        value = _lisp(g, b)
        if head == "assign":
            target = _subst(g[1], b)
            if isinstance(target, Var):
                yield from _prove(rest, state, {**b, target: value}, axioms)
            elif target == value:
                yield from _prove(rest, state, b, axioms)
        elif value != () and value is not None:
            yield from _prove(rest, state, b, axioms)
        return
    if head in ("assign*", ":first", ":sort-by", "setof", "bagof"):
        raise NotValidatable(f"the checker does not evaluate ({head} ...)")
    for atom in state:
        if atom[0] == head and len(atom) == len(g):
            unified = _unify(g, atom, b)
            if unified is not None:
                yield from _prove(rest, state, unified, axioms)
    for axiom in axioms.get(head, ()):
        for b3 in _prove_axiom(axiom, _subst(g, b), state, axioms):
            yield from _prove(rest, state, {**b, **b3}, axioms)


_renames = iter(range(1, 1 << 62))


def _rename(term: Term, mapping: dict[Var, Var]) -> Term:
    if isinstance(term, Var):
        if term not in mapping:
            mapping[term] = Var(f"{term.name}~{next(_renames)}")
        return mapping[term]
    if isinstance(term, tuple):
        return tuple(_rename(t, mapping) for t in term)
    if isinstance(term, DottedList):
        return DottedList(tuple(_rename(t, mapping) for t in term.items), _rename(term.tail, mapping))
    return term


def _prove_axiom(axiom: Axiom, goal: Term, state: frozenset[Term], axioms: Axioms) -> Iterator[Bindings]:
    """Bindings of ``goal``'s variables by one axiom: the first branch that holds, all its answers."""
    mapping: dict[Var, Var] = {}
    head = _rename(strip(axiom.head), mapping)
    b = _unify(head, goal, {})
    if b is None:
        return
    for branch in axiom.branches:
        found = False
        for b2 in _prove(_conj(_rename(strip(branch.precondition), mapping)), state, b, axioms):
            found = True
            out = {}
            for v in _vars(goal):
                value = _subst(v, b2)
                if value != v:
                    out[v] = value
            yield out
        if found:
            return


def _vars(term: Term) -> Iterator[Var]:
    if isinstance(term, Var):
        yield term
    elif isinstance(term, tuple):
        for t in term:
            yield from _vars(t)


def _conj(pre: Term) -> tuple[Term, ...]:
    pre = strip(pre)
    if isinstance(pre, Var):
        return (pre,)
    if not pre:
        return ()
    if isinstance(pre[0], (tuple, Var)):
        return tuple(pre)
    return (pre,)


def _lisp(goal: Term, b: Bindings) -> Any:
    """The value of an ``eval``/``call``/``assign`` goal's expression, by the safe Lisp evaluator."""
    expr = goal[2] if goal[0] == "assign" else (goal[1] if goal[0] == "eval" and len(goal) == 2 else goal)
    if goal[0] == "eval" and len(goal) > 2:
        expr = tuple(goal[1:])
    value = _subst(strip(expr), b)
    if any(isinstance(x, Var) for x in _flatten(value)):
        raise NotValidatable(f"the checker cannot evaluate {format_term(value)}: it has unbound variables")
    try:
        return eval_value(value)
    except ShopError as exc:
        raise NotValidatable(f"the checker cannot evaluate {format_term(value)}: {exc.message}") from None


def _effects(eff: Term, b: Bindings, what: str, step_text: str, state: frozenset[Term], axioms: Axioms) -> list[Term]:
    value = _subst(strip(eff), b)
    if isinstance(value, Var):
        raise ValueError(f"{step_text}: the {what} list variable is unbound")
    out = []
    for e in value:
        if isinstance(e, tuple) and e and e[0] == "forall" and len(e) == 4:
            # (forall (?vars) bounds effects): the effects for every answer of bounds in the state before
            body = e[3] if isinstance(e[3], tuple) and e[3] and isinstance(e[3][0], tuple) else (e[3],)
            for b2 in _prove(_conj(e[2]), state, {}, axioms):
                out.extend(_effects(body, b2, what, step_text, state, axioms))
            continue
        if any(isinstance(x, Var) for x in _flatten(e)):
            raise ValueError(f"{step_text}: {what} effect {format_term(e)} is not ground")
        out.append(e)
    return out


def _flatten(t: Term) -> Iterator[Term]:
    if isinstance(t, tuple):
        for x in t:
            yield from _flatten(x)
    else:
        yield t


def _holds(literal: Term, state: set[Term]) -> bool:
    if isinstance(literal, tuple) and literal and literal[0] == "not":
        return literal[1] not in state
    return literal in state


def validate_plan(
    domain: Domain,
    problem: Problem,
    steps: Iterable[Step | tuple[Term, ...]],
    states: list[frozenset[Term]] | None = None,
) -> Validation:
    """Replay ``steps`` (Step objects or (name, *args) tuples) from the problem's initial state.
    ``states``, if given, receives the state before every step (and, when all apply, the last one)."""
    state: set[Term] = set(problem.state)
    protections: dict[Term, int] = {}
    axioms: Axioms = {}
    for a in domain.axioms:
        axioms.setdefault(a.name, []).append(a)
    ops: dict[str, Operator] = {}
    for operator in domain.operators:
        ops.setdefault(operator.name, operator)
    steps = list(steps)
    for i, step in enumerate(steps):
        call = step.call() if isinstance(step, Step) else tuple(step)
        text = f"step {i} {format_term(call)}"
        if states is not None:
            states.append(frozenset(state))
        op = ops.get(call[0])
        if op is None:
            return Validation(False, i, f"{text}: no operator {call[0]}", frozenset(state))
        b = _unify(tuple(strip(op.head)), call, {})
        if b is None:
            return Validation(False, i, f"{text}: does not match the head {format_term(op.head)}", frozenset(state))
        sat = next(_prove(_conj(op.precondition), frozenset(state), b, axioms), None)
        if sat is None:
            return Validation(False, i, f"{text}: precondition does not hold", frozenset(state))
        try:
            before = frozenset(state)
            dels = _effects(op.delete, sat, "delete", text, before, axioms)
            adds = _effects(op.add, sat, "add", text, before, axioms)
        except ValueError as exc:
            return Validation(False, i, str(exc), frozenset(state))
        for d in dels:
            if d[0] == ":protection":
                if protections.get(d[1], 0) > 0:
                    protections[d[1]] -= 1
            else:
                state.discard(d)
        for a in adds:
            if a[0] != ":protection":
                state.add(a)
        for lit, n in protections.items():
            if n > 0 and not _holds(lit, state):
                return Validation(
                    False, i, f"{text}: violates the protected condition {format_term(lit)}", frozenset(state)
                )
        for a in adds:
            if a[0] == ":protection":
                if not _holds(a[1], state):
                    return Validation(
                        False, i, f"{text}: protects {format_term(a[1])}, which does not hold", frozenset(state)
                    )
                protections[a[1]] = protections.get(a[1], 0) + 1
    if states is not None:
        states.append(frozenset(state))
    return Validation(True, len(steps), None, frozenset(state))


# ------------------------------------------------------------------------------- HDDL plan verifier


def verify_hddl_plan(translation: Translation, plan: str | IpcPlan, source: str = "<plan>") -> Validation:
    """Check an IPC 2020 plan against HDDL's semantics, as pandaPIparser's ``-V`` does: the actions,
    in the order listed, are executable from the initial state and reach the problem's ``:goal``; the
    decomposition (``root`` and every ``id task args -> method children``) is a tree over all of them
    whose root is the problem's initial task network; each method is a method of its task, its
    subtasks are its children (under one binding of its parameters, of their declared types), its
    ordering constraints hold between the children's actions, and its precondition and constraints
    hold in a state where it may be applied: between the actions of the tasks ordered before it and
    its first action.  ``plan`` is the text or a parsed :class:`~planner.shop.hddl.IpcPlan`."""
    try:
        parsed = parse_ipc_plan(plan, source) if isinstance(plan, str) else plan
    except ShopError as exc:
        return Validation(False, 0, str(exc))
    try:
        return _HddlVerifier(translation, parsed).run()
    except NotValidatable as exc:
        return Validation(False, 0, f"cannot verify: {exc}")


class _HddlVerifier:
    def __init__(self, translation: Translation, plan: IpcPlan) -> None:
        self.t = translation
        self.plan = plan
        self.axioms: Axioms = {}
        for a in translation.domain.axioms:
            self.axioms.setdefault(a.name, []).append(a)
        self.position = {ident: i for i, (ident, _) in enumerate(plan.actions)}
        self.states: list[frozenset[Term]] = []
        self.leaves: dict[int, list[int]] = {}

    def fail(self, message: str) -> Validation:
        final = self.states[-1] if self.states else frozenset()
        return Validation(False, len(self.plan.actions), message, final)

    def run(self) -> Validation:
        t, plan = self.t, self.plan
        if len(plan.roots) == 1 and plan.decompositions.get(plan.roots[0], ((),))[0] == (TOP,):
            # pandaPIparser's own output: "root N" and "N __top -> __top_method children"
            top = plan.roots[0]
            children = plan.decompositions[top][2]
            rest = {k: v for k, v in plan.decompositions.items() if k != top}
            plan = self.plan = IpcPlan(plan.actions, children, rest)
        actions = {a.name: a for a in t.hddl_domain.actions}
        steps = []
        for ident, atom in plan.actions:
            a = actions.get(str(atom[0]))
            if a is None:
                return self.fail(f"action {ident} {format_term(atom)}: the domain has no action {atom[0]}")
            if len(a.params) != len(atom) - 1:
                return self.fail(f"action {ident} {format_term(atom)}: {a.name} takes {len(a.params)} arguments")
            steps.append(("!" + str(atom[0]), *atom[1:]))
        v = validate_plan(t.domain, t.problem, steps, states=self.states)
        if not v.ok:
            return v
        goal = next((op for op in t.domain.operators if op.name == GOAL), None)
        if goal is not None and next(_prove(_conj(goal.precondition), v.final_state, {}, self.axioms), None) is None:
            return self.fail("the problem's :goal does not hold after the last action")
        # the decomposition: every id once, a tree under the root
        used: dict[int, int] = {}
        for ident in plan.roots:
            used[ident] = used.get(ident, 0) + 1
        for ident, (_, _, children) in plan.decompositions.items():
            for c in children:
                if c == ident:
                    return self.fail(f"task {ident} is its own subtask")
                used[c] = used.get(c, 0) + 1
        known = set(self.position) | set(plan.decompositions)
        for ident, n in used.items():
            if ident not in known:
                return self.fail(f"id {ident} is neither an action nor a decomposed task of the plan")
            if n > 1:
                return self.fail(f"id {ident} is the subtask of more than one task")
        for ident in known:
            if ident not in used:
                what = "action" if ident in self.position else "task"
                return self.fail(f"{what} {ident} is not part of the decomposition of the initial task network")
        n = len(plan.actions)
        for ident in plan.decompositions:
            if self._leaves(ident, 0) is None:
                return self.fail(f"task {ident}: the decomposition has a cycle")
        error = self.check(self.t.top, (TOP,), plan.roots, 0, n, "the initial task network (root)")
        if error:
            return self.fail(error)
        return Validation(True, n, None, v.final_state)

    def _leaves(self, ident: int, depth: int) -> list[int] | None:
        if ident in self.position:
            return [self.position[ident]]
        if ident in self.leaves:
            return self.leaves[ident]
        if depth > len(self.plan.decompositions):
            return None
        out: list[int] = []
        for c in self.plan.decompositions[ident][2]:
            sub = self._leaves(c, depth + 1)
            if sub is None:
                return None
            out.extend(sub)
        self.leaves[ident] = sorted(out)
        return self.leaves[ident]

    def task_of(self, ident: int) -> Atom:
        if ident in self.position:
            return self.plan.actions[self.position[ident]][1]
        return self.plan.decompositions[ident][0]

    def check(
        self, method: HddlMethod, task: Atom, children: tuple[int, ...], lo: int, hi: int, what: str
    ) -> str | None:
        """Whether ``method`` decomposes ``task`` into ``children`` within the actions ``lo..hi``."""
        b: Bindings = {}
        if method.name != TOP:
            head = _unify(tuple(method.task[1:]), tuple(task[1:]), {})
            if head is None or len(method.task) != len(task):
                return f"{what}: method {method.name} is for {format_term(method.task)}, not {format_term(task)}"
            b = head
        if len(children) != len(method.subtasks):
            return f"{what}: method {method.name} has {len(method.subtasks)} subtasks, the plan gives {len(children)}"
        leaves = {c: self.leaves.get(c) or self._leaves(c, 0) or [] for c in children}
        pre = self.t.preconditions.get(method.name, ())
        first = min((x for c in children for x in leaves[c]), default=None)
        top = hi if first is None else first
        ids = [tid for tid, _ in method.subtasks]
        before = _closure(ids, method.ordering)
        reason = [f"{what}: the subtasks of method {method.name} do not match its children"]

        def orders_hold(assign: dict[str, int]) -> bool:
            for a, c in before:
                la, lc = leaves[assign[a]], leaves[assign[c]]
                if la and lc and max(la) >= min(lc):
                    reason[0] = f"{what}: method {method.name} orders {a} before {c}, the plan does not"
                    return False
            return True

        def holds(bb: Bindings) -> bool:
            for k in range(max(lo, 0), min(top, len(self.states) - 1) + 1):
                if next(_prove(_conj(pre), self.states[k], bb, self.axioms), None) is not None:
                    return True
            reason[0] = f"{what}: the precondition of method {method.name} does not hold where it is applied"
            return False

        def match(i: int, bb: Bindings, assign: dict[str, int], free: list[int]) -> bool:
            if i == len(ids):
                if orders_hold(assign) and holds(bb):
                    found.append(assign)
                    return True
                return False
            tid, atom = method.subtasks[i]
            for c in free:
                got = self.task_of(c)
                if got[0] != atom[0] or len(got) != len(atom):
                    continue
                b2 = _unify(tuple(atom[1:]), tuple(got[1:]), bb)
                if b2 is None:
                    continue
                if match(i + 1, b2, {**assign, tid: c}, [x for x in free if x != c]):
                    return True
            return False

        found: list[dict[str, int]] = []
        if not match(0, b, {}, list(children)):
            return reason[0]
        assign = found[0]
        # each compound child, inside the window its siblings leave it
        for tid, c in assign.items():
            if c in self.position:
                continue
            clo, chi = lo, hi
            for other, oc in assign.items():
                if (other, tid) in before and leaves[oc]:
                    clo = max(clo, max(leaves[oc]) + 1)
                if (tid, other) in before and leaves[oc]:
                    chi = min(chi, min(leaves[oc]))
            ctask, mname, grand = self.plan.decompositions[c]
            sub = self.t.methods.get(mname)
            if sub is None:
                return f"task {c} {format_term(ctask)}: the domain has no method {mname}"
            error = self.check(sub, ctask, grand, clo, chi, f"task {c} {format_term(ctask)}")
            if error:
                return error
        return None
