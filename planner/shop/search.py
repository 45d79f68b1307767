"""SHOP2's search: depth-first forward decomposition with backtracking, on an explicit stack.

``seek-plans`` in SHOP3 is recursive; here every search node is a generator of its successors and the
stack holds those generators, so a 2000-step plan needs no deep recursion.  The state is changed in
place by operators and rolled back from its undo log whenever the search returns to a node (no state
copies).  Which task is tried, in which order, follows SHOP3: if a top task is ``:immediate`` only the
first such task is tried; otherwise every top task is tried in order; methods in the order written,
branches as if-then-else, satisfiers in SHOP's order (see :mod:`planner.shop.conditions`), and method
reductions are forced immediate (SHOP's ``force-immediate-reduction``).
"""
from __future__ import annotations

import itertools
import sys
import threading
import time

from .conditions import ALL, Condition, Context, Scope, _collect_all, build, compile_goal, \
    compile_pattern, match, normalize, tuple_builder
from .errors import ShopError, UnboundVariableError, UnknownTaskError
from .lisp import UNBOUND, LispCompiler, strip
from .model import Domain, Problem, TaskAtom, TaskList
from .network import Leaf, complete, force_immediate, leaves, reduce, resolve, seq, top_tasks
from .plan import Plan, PlanTree, SearchResult, Stats, Step, TreeNode
from .state import State
from .terms import DottedList, Var, format_term

WHICH = ("first", "all", "shortest", "cheapest")
DEFAULT_MAX_DEPTH = 100_000
_PROT = 1
_ATOM = 0
_fresh_counter = itertools.count(1)


def _where(kind, item) -> str:
    line = getattr(item, "line", None)
    return f" in {kind} {item.name}" + (f" (line {line})" if line else "")


def _unbound_names(p, env, scope: Scope) -> list[str]:
    names = scope.names()
    out = []

    def walk(q):
        if q[0] == "v":
            if env[q[1]] is UNBOUND:
                out.append(names[q[1]])
        elif q[0] == "l":
            for r in q[1]:
                walk(r)
        elif q[0] == "d":
            for r in q[1]:
                walk(r)
            walk(q[2])
    walk(p)
    return out


class _Effects:
    """A delete or add list, expanded per application in SHOP's order."""

    def __init__(self, form, scope: Scope, ctx: Context, where: str, what: str):
        self.scope = scope
        self.where = where
        self.what = what
        self.ctx = ctx
        if isinstance(form, Var):
            self.var = compile_pattern(form, scope)
            self.items = None
        else:
            self.var = None
            self.items = [self._compile_item(e) for e in (form or ())]
        # no forall, no list variable: build the items directly, last written first
        self.plain = None
        if self.items is not None and all(i[0] != 2 for i in self.items):
            self.plain = [(kind, pat, form, tuple_builder(pat[1]) if pat[0] == "l" else None)
                          for kind, pat, form in reversed(self.items)]

    def _compile_item(self, e):
        e = strip(e)
        if not isinstance(e, tuple) or not e:
            raise ShopError(f"{e!r} is not an effect (an atom, (:protection atom) or (forall ...)){self.where}")
        if e[0] == ":protection":
            return (_PROT, compile_pattern(e[1], self.scope), e)
        if e[0] == "forall":
            if len(e) != 4:
                raise ShopError(f"(forall (?vars) bounds effects) expected, got {format_term(e)}{self.where}")
            bounds = compile_goal(normalize(e[2]), self.scope, ALL, self.ctx, self.where)
            body = e[3]
            if not (isinstance(body, tuple) and body and isinstance(body[0], tuple)):
                body = (body,)          # a single effect written without its list
            subs = [self._compile_item(x) for x in body]
            return (2, bounds, subs)
        return (_ATOM, compile_pattern(e, self.scope), e)

    def expand(self, env) -> list:
        """SHOP's process-*-list + shop-union: last written first, each atom once."""
        plain = self.plain
        if plain is not None:
            out = []
            for kind, pat, form, fast in plain:
                if fast is not None:
                    value = fast(env)
                    if UNBOUND in value:
                        value = UNBOUND
                else:
                    value = build(pat, env)
                if value is UNBOUND:
                    names = ", ".join(_unbound_names(pat, env, self.scope))
                    raise UnboundVariableError(
                        f"unbound variable {names} in the {self.what} effect {format_term(form)}"
                        f"{self.where}: bind it in the precondition or the operator's head")
                item = (kind, value)
                if len(out) and item in out:
                    continue
                out.append(item)
            return out
        seq: list = []
        if self.var is not None:
            value = build(self.var, env)
            if value is UNBOUND:
                raise UnboundVariableError(f"the {self.what} list variable has no value{self.where}")
            if not isinstance(value, tuple):
                raise ShopError(f"the {self.what} list variable holds {format_term(value)}, not a list of "
                                f"atoms{self.where}")
            for atom in value:
                if isinstance(atom, tuple) and atom and atom[0] == ":protection":
                    seq.append((_PROT, atom[1]))
                else:
                    seq.append((_ATOM, atom))
        else:
            self._expand_items(self.items, env, seq)
        out = []
        seen = set()
        for item in reversed(seq):
            if item not in seen:
                seen.add(item)
                out.append(item)
        return out

    def _expand_items(self, items, env, seq):
        for item in items:
            if item[0] == 2:
                for snap in _collect_all(item[1], env):
                    self._expand_items(item[2], list(snap), seq)
                continue
            kind, pat, form = item
            value = build(pat, env)
            if value is UNBOUND:
                names = ", ".join(_unbound_names(pat, env, self.scope))
                raise UnboundVariableError(
                    f"unbound variable {names} in the {self.what} effect {format_term(form)}{self.where}: "
                    f"bind it in the precondition or the operator's head")
            seq.append((kind, value))


def _effect_vars(effects, out, bound_here=frozenset()):
    from .terms import variables_of
    if isinstance(effects, Var) or not isinstance(effects, tuple):
        return
    for e in effects:
        if isinstance(e, tuple) and e and e[0] == "forall" and len(e) == 4:
            local = set(variables_of(e[1])) | set(variables_of(e[2]))
            subs = e[3] if isinstance(e[3], tuple) and e[3] and isinstance(e[3][0], tuple) else (e[3],)
            _effect_vars(subs, out, bound_here | local)
            continue
        for v in variables_of(e):
            if v not in bound_here:
                out.setdefault(v, e)


def _check_effect_variables(op, where):
    """An effect variable that neither the head nor the precondition can bind is a domain error
    (SHOP3 only notices when it tries to add a non-ground atom)."""
    from .terms import variables_of
    known = set(variables_of(op.head)) | set(variables_of(op.precondition))
    found: dict = {}
    _effect_vars(op.delete, found)
    _effect_vars(op.add, found)
    for v, e in found.items():
        if v not in known:
            raise UnboundVariableError(
                f"unbound variable {v.name} in the effect {format_term(e)}{where}: it appears in neither "
                f"the operator's head nor its precondition")


class CompiledOperator:
    def __init__(self, op, ctx: Context):
        self.op = op
        self.name = op.name
        self.where = _where("operator", op)
        scope = self.scope = Scope()
        self.head = [compile_pattern(strip(a), scope) for a in op.head[1:]]
        self.head_slots = _head_slots(self.head)
        self.has_pre = normalize(op.precondition) != ("and",)
        self.pre = Condition(op.precondition, scope, ctx, self.where) if self.has_pre else None
        self.dels = _Effects(op.delete, scope, ctx, self.where, "delete")
        self.adds = _Effects(op.add, scope, ctx, self.where, "add")
        _check_effect_variables(op, self.where)
        cost = strip(op.cost)
        if isinstance(cost, (int, float)):
            self.cost = lambda env, c=cost: c
        else:
            self.cost = LispCompiler(scope.slot, self.where).compile(cost)
        self.nslots = len(scope)


class CompiledMethod:
    def __init__(self, method, ctx: Context):
        self.method = method
        self.name = method.name
        self.where = _where("method", method)
        scope = self.scope = Scope()
        self.head = [compile_pattern(strip(a), scope) for a in method.head[1:]]
        self.head_slots = _head_slots(self.head)
        self.branches = []
        for i, br in enumerate(method.branches):
            cond = Condition(br.precondition, scope, ctx, self.where + f", branch {br.name or i + 1}")
            self.branches.append((br.name or f"branch-{i + 1}", cond, _compile_tasks(br.tasks, scope)))
        self.nslots = len(scope)


def _compile_tasks(tl: TaskList, scope: Scope):
    def comp(item):
        if isinstance(item, TaskAtom):
            pats = [compile_pattern(strip(a), scope) for a in item.args]
            return ("t", item.name, pats, item.immediate, tuple_builder(pats))
        return ("s", item.ordered, [comp(i) for i in item.items])
    return comp(tl)


def _build_fresh(p, env, fresh, made_var=None):
    """The value of pattern ``p``; unbound variables become fresh task variables (one per slot),
    and ``made_var[0]`` is set when the value contains a variable."""
    kind = p[0]
    if kind == "c":
        return p[1]
    if kind == "v":
        v = env[p[1]]
        if v is UNBOUND:
            v = fresh.get(p[1])
            if v is None:
                v = fresh[p[1]] = Var(f"?v{next(_fresh_counter)}")
            if made_var is not None:
                made_var[0] = True
        elif v.__class__ is Var and made_var is not None:
            made_var[0] = True
        return v
    if kind == "l":
        return tuple(_build_fresh(q, env, fresh, made_var) for q in p[1])
    items = tuple(_build_fresh(q, env, fresh, made_var) for q in p[1])
    tail = _build_fresh(p[2], env, fresh, made_var)
    if isinstance(tail, tuple):
        return items + tail
    return DottedList(items, tail)


def _instantiate(tmpl, env, fresh, ground_env):
    """A method's task list under one satisfier.  ``ground_env`` says the values in ``env`` hold no
    task variables (true when the reduced task was ground), so only fresh variables can make a
    subtask non-ground and no subtask needs a full groundness scan."""
    if tmpl[0] == "t":
        fast = tmpl[4]
        if fast is not None and ground_env:
            args = fast(env)
            if UNBOUND not in args:
                return Leaf(tmpl[1], args, tmpl[3], True)
        made = [False]
        args = tuple(_build_fresh(p, env, fresh, made) for p in tmpl[2])
        return Leaf(tmpl[1], args, tmpl[3], (not made[0]) if ground_env else None)
    return seq(tmpl[1], tuple(c for c in (_instantiate(x, env, fresh, ground_env) for x in tmpl[2])
                              if c is not None))


def network_of(tl: TaskList):
    def conv(item):
        if isinstance(item, TaskAtom):
            return Leaf(item.name, tuple(strip(a) for a in item.args), item.immediate)
        return seq(item.ordered, tuple(c for c in (conv(i) for i in item.items) if c is not None))
    return conv(tl)


def _head_slots(head):
    """The slots of a head made only of distinct variables (the common case), else None."""
    slots = [p[1] for p in head if p[0] == "v"]
    if len(slots) == len(head) and len(set(slots)) == len(slots):
        return slots
    return None


def _unify_head(head, args, env, slots=None):
    """Bind the clause's head slots to the task's arguments; free task variables become aliases."""
    if slots is not None and len(slots) == len(args):
        aliases = None
        for slot, a in zip(slots, args):
            if a.__class__ is Var:
                if aliases is None:
                    aliases = []
                aliases.append((("v", slot), a))
            else:
                env[slot] = a
        return aliases or []
    aliases = []
    trail: list = []
    if len(head) != len(args):
        return None
    for hp, a in zip(head, args):
        if isinstance(a, Var):
            aliases.append((hp, a))
            continue
        if not match(hp, a, env, trail):
            return None
    return aliases


def _bind_aliases(aliases, env, bindings):
    """After a precondition: give free task variables the values their head slots got."""
    if not aliases:
        return bindings
    new = None
    for hp, var in aliases:
        value = build(hp, env)
        if value is UNBOUND:
            if hp[0] == "v":
                env[hp[1]] = var   # the variable travels on, still free
            continue
        current = (new or bindings).get(var)
        if current is not None:
            if current != value:
                return None
            continue
        if new is None:
            new = dict(bindings)
        new[var] = value
    return new if new is not None else bindings


class _located:
    """Give errors raised while compiling a clause the clause's file and line."""

    def __init__(self, source, line):
        self.source, self.line = source, line

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if isinstance(exc, ShopError):
            if exc.source is None:
                exc.source = self.source
            if exc.line is None:
                exc.line = self.line
        return False


class Planner:
    """A domain compiled for search.  Compiling is done once per domain; searches reuse it."""

    def __init__(self, domain: Domain):
        self.domain = domain
        self.ctx = Context(domain)
        self._ops: dict = {}
        self._methods: dict = {}
        self._checkers: dict = {}
        self.busy = False

    def operator(self, name):
        cop = self._ops.get(name)
        if cop is None:
            op = self.domain.operator(name)
            if op is None:
                return None
            with _located(self.domain.source, op.line):
                cop = self._ops[name] = CompiledOperator(op, self.ctx)
        return cop

    def methods(self, name):
        cms = self._methods.get(name)
        if cms is None:
            cms = []
            for m in self.domain.methods_for(name):
                with _located(self.domain.source, m.line):
                    cms.append(CompiledMethod(m, self.ctx))
            self._methods[name] = cms
        return cms

    def check(self, problem: Problem) -> None:
        """Every task the problem or a method names must be an operator or a method."""
        def check_atom(atom: TaskAtom, where: str, line):
            if atom.name.startswith("!"):
                op = self.domain.operator(atom.name)
                if op is None:
                    raise UnknownTaskError(f"unknown operator {atom.name}{where}: the domain defines no "
                                           f"(:operator ({atom.name} ...) ...)", source=self.domain.source
                                           if "method" in where else problem.source, line=line)
            elif not self.domain.methods_for(atom.name):
                raise UnknownTaskError(f"unknown task {atom.name}{where}: the domain defines no "
                                       f"(:method ({atom.name} ...) ...)",
                                       source=self.domain.source if "method" in where else problem.source,
                                       line=line)
        for atom in problem.tasks.atoms():
            check_atom(atom, f" in problem {problem.name}", problem.line)
        for m in self.domain.methods:
            for br in m.branches:
                for atom in br.tasks.atoms():
                    check_atom(atom, f" in method {m.name}", m.line)

    # -- protections -----------------------------------------------------------------------------
    def _holds(self, literal) -> bool:
        fn = self._checkers.get(literal)
        if fn is None:
            if len(self._checkers) >= 20_000:
                self._checkers.clear()
            positive = literal
            negate = False
            if isinstance(literal, tuple) and literal and literal[0] == "not" and len(literal) == 2:
                positive, negate = literal[1], True
            if isinstance(positive, tuple) and positive and not self.domain.axioms_for(positive[0]):
                def fn(positive=positive, negate=negate):
                    return (positive in self.ctx.state) != negate
            else:
                solve, n = self.ctx.dynamic_goal(literal, "first")

                def fn(solve=solve, n=n):
                    return solve([UNBOUND] * n, lambda: True)
            self._checkers[literal] = fn
        return fn()

    def _simple_literal(self, literal) -> bool:
        """A stored atom, or ``(not atom)``, of a predicate no axiom defines."""
        if isinstance(literal, tuple) and len(literal) == 2 and literal[0] == "not":
            literal = literal[1]
        return (isinstance(literal, tuple) and bool(literal) and isinstance(literal[0], str)
                and literal[0] not in ("not", "and", "or", "imply", "forall", "exists", "eval", "call")
                and not self.domain.axioms_for(literal[0]))

    # -- one operator application ----------------------------------------------------------------
    def apply(self, cop: CompiledOperator, args, bindings, state: State):
        env = [UNBOUND] * cop.nslots
        aliases = _unify_head(cop.head, args, env, cop.head_slots)
        if aliases is None:
            return None
        if cop.has_pre:
            with _located(self.domain.source, cop.op.line):
                snap = cop.pre.first(env)
            if snap is None:
                return None
            env = list(snap)
        bindings = _bind_aliases(aliases, env, bindings)
        if bindings is None:
            return None
        with _located(self.domain.source, cop.op.line):
            dels = cop.dels.expand(env)
            adds = cop.adds.expand(env)
            cost = cop.cost(env)
        if isinstance(cost, bool) or not isinstance(cost, (int, float)):
            cost = 1
        # Apply, then check, then undo on failure -- never check first: SHOP3 applies the effects
        # before it tests protections and its undo puts deleted atoms back in front of their
        # predicate's list, which changes the satisfier order from then on; doing the same keeps our
        # plans identical to SHOP3's.
        mark = state.mark()
        for kind, x in dels:
            if kind == _PROT:
                state.unprotect(x)
            else:
                state.delete(x)
        for kind, x in adds:
            if kind == _ATOM:
                state.add(x)
        prots = state.protections
        if prots:
            for kind, x in dels:
                if kind == _ATOM and x in prots and x not in state:
                    state.undo_to(mark)
                    return None
            for kind, x in adds:
                if kind == _ATOM and ("not", x) in prots:
                    state.undo_to(mark)
                    return None
            for literal in state.complex_protections:
                if not self._holds(literal):
                    state.undo_to(mark)
                    return None
        for kind, x in adds:
            if kind == _PROT:
                if not self._holds(x):
                    state.undo_to(mark)
                    raise ShopError(f"operator {cop.name} adds the protection {format_term(x)}, which "
                                    f"does not hold in the state{cop.where}")
                state.protect(x, self._simple_literal(x))
        step_args = tuple(_build_fresh(p, env, {}) for p in cop.head)
        return Step(cop.name, step_args, float(cost)), bindings

    def reductions(self, cm: CompiledMethod, args, bindings, ground_env=False):
        """SHOP's apply-method, lazily: the first branch whose precondition holds gives one reduction
        per satisfier (made immediate, repeats dropped); later branches are not tried."""
        env0 = [UNBOUND] * cm.nslots
        aliases = _unify_head(cm.head, args, env0, cm.head_slots)
        if aliases is None:
            return
        for name, cond, tmpl in cm.branches:
            with _located(self.domain.source, cm.method.line):
                sols = cond.all(env0)
            if not sols:
                continue
            seen = set()
            fresh: dict = {}
            for snap in sols:
                env = list(snap)
                nb = _bind_aliases(aliases, env, bindings)
                if nb is None:
                    continue
                red = _instantiate(tmpl, env, fresh, ground_env and not aliases)
                if red is None:
                    if None not in seen:
                        seen.add(None)
                        yield name, None, nb
                    continue
                for alt in force_immediate(red):
                    key = alt.key()
                    if key in seen:
                        continue
                    seen.add(key)
                    yield name, alt, nb
            return

    # -- the search --------------------------------------------------------------------------------
    def search(self, problem: Problem, which="first", time_limit=None, max_nodes=None, max_depth=None,
               progress=None, cost_bound=None) -> SearchResult:
        if which not in WHICH:
            raise ValueError(f"which must be one of {', '.join(WHICH)}, not {which!r}")
        self.check(problem)
        if max_depth is None:
            max_depth = DEFAULT_MAX_DEPTH
        old_limit = sys.getrecursionlimit()
        sys.setrecursionlimit(max(old_limit, 200_000))
        state = State(problem.state)
        self.ctx.state = state
        started = time.perf_counter()
        deadline = started + time_limit if time_limit is not None else None
        net = network_of(problem.tasks)
        self.ctx.inferences = 0
        root = (net, tuple(top_tasks(net)), None, 0.0, 0, 0, {}, None)
        plans: list = []
        best_len = None
        best_cost = None
        nodes = 0
        backtracks = 0
        limit = None
        depth_cut = False
        stack = [[self._expand(root, state), state.mark(), root, False]]
        dead_end = None      # the deepest node none of whose tasks could be done, for the explanation
        try:
            while stack:
                entry = stack[-1]
                if state.mark() != entry[1]:
                    state.undo_to(entry[1])
                child = next(entry[0], None)
                if child is None:
                    stack.pop()
                    backtracks += 1
                    if not entry[3] and (dead_end is None or entry[2][5] > dead_end[5]):
                        dead_end = entry[2]
                    continue
                entry[3] = True
                nodes += 1
                if nodes & 63 == 0:
                    if deadline is not None and time.perf_counter() > deadline:
                        limit = "time"
                        break
                    if progress is not None and nodes & 1023 == 0:
                        progress(nodes)
                if which == "shortest" and best_len is not None and child[4] >= best_len:
                    continue
                if which == "cheapest" and best_cost is not None and child[3] >= best_cost:
                    continue
                if cost_bound is not None and child[3] > cost_bound:
                    continue
                if not child[1]:
                    plan = self._plan(child, net)
                    if which == "first":
                        plans.append(plan)
                        break
                    if which == "all":
                        plans.append(plan)
                    elif which == "shortest":
                        plans[:] = [plan]
                        best_len = child[4]
                    else:
                        plans[:] = [plan]
                        best_cost = child[3]
                elif child[5] >= max_depth:
                    depth_cut = True
                else:
                    stack.append([self._expand(child, state), state.mark(), child, False])
                if max_nodes is not None and nodes >= max_nodes and stack:
                    limit = "nodes"
                    break
        except RecursionError:
            raise ShopError("a precondition recurses without end (more than 200000 nested proofs): a "
                            "recursive axiom probably calls itself before any base case can stop it",
                            source=self.domain.source) from None
        finally:
            sys.setrecursionlimit(old_limit)
            state.undo_to(0)
        if limit is None and depth_cut and not (which == "first" and plans):
            limit = "depth"     # branches were cut: the plans (if any) may not be all there are
        seconds = time.perf_counter() - started
        if progress is not None:
            progress(nodes)
        stats = Stats(nodes_expanded=nodes, backtracks=backtracks, seconds=seconds, plans_found=len(plans),
                      inferences=self.ctx.inferences)
        explanation = None
        if not plans:
            from .explain import explain_failure
            explanation = explain_failure(self, problem, dead_end)
        return SearchResult(plans=tuple(plans), stats=stats, limit=limit, explanation=explanation)

    def _expand(self, node, state):
        top = node[1]
        for leaf in top:
            if leaf.immediate:
                yield from self._expand_task(node, leaf, state)
                return
        for leaf in top:
            yield from self._expand_task(node, leaf, state)

    def _expand_task(self, node, leaf, state):
        net, top, plan, cost, nact, depth, bindings, events = node
        args = leaf.args if leaf.ground else resolve(leaf.args, bindings)
        if leaf.primitive:
            cop = self.operator(leaf.name)
            if cop is None:
                raise UnknownTaskError(f"unknown operator {leaf.name}: the domain defines no "
                                       f"(:operator ({leaf.name} ...) ...)", source=self.domain.source)
            res = self.apply(cop, args, bindings, state)
            if res is None:
                return
            step, nb = res
            new_net, new_top = complete(net, top, leaf)
            yield (new_net, new_top, (step, plan), cost + step.cost,
                   nact + (0 if step.internal else 1), depth + 1, nb, (("s", leaf, step), events))
            return
        cms = self.methods(leaf.name)
        if not cms:
            raise UnknownTaskError(f"unknown task {leaf.name}: the domain defines no method for it",
                                   source=self.domain.source)
        for cm in cms:
            for name, alt, nb in self.reductions(cm, args, bindings, leaf.ground):
                if alt is None:
                    new_net, new_top = complete(net, top, leaf)
                else:
                    new_net, new_top = reduce(net, top, leaf, alt)
                yield (new_net, new_top, plan, cost, nact, depth + 1, nb,
                       (("r", leaf, cm.name, name, alt), events))

    def steps_of(self, node) -> list:
        steps = []
        p = node[2]
        while p is not None:
            steps.append(p[0])
            p = p[1]
        steps.reverse()
        return steps

    def _plan(self, node, root_net) -> Plan:
        steps = self.steps_of(node)
        bindings = node[6]
        events = []
        e = node[7]
        while e is not None:
            events.append(e[0])
            e = e[1]
        events.reverse()
        info = {}
        step_no = {}
        index = 0
        for ev in events:
            if ev[0] == "s":
                info[id(ev[1])] = ("s", index)
                index += 1
            else:
                info[id(ev[1])] = ("r", ev[2], ev[3], tuple(leaves(ev[4])))

        def node_of(leaf):
            task = (leaf.name,) + (leaf.args if leaf.ground else tuple(resolve(leaf.args, bindings)))
            rec = info.get(id(leaf))
            if rec is None:
                return TreeNode(task=task)
            if rec[0] == "s":
                return TreeNode(task=task, step=rec[1])
            return TreeNode(task=task, method=rec[1], branch=rec[2], children=tuple(node_of(c) for c in rec[3]))

        old = sys.getrecursionlimit()
        sys.setrecursionlimit(max(old, 200_000))
        try:
            roots = tuple(node_of(l) for l in leaves(root_net))
        finally:
            sys.setrecursionlimit(old)
        return Plan(steps=tuple(steps), cost=float(node[3]), tree=PlanTree(roots))


_CACHE_LOCK = threading.Lock()


def planner_for(domain: Domain) -> "Planner":
    """The compiled planner of ``domain``, kept on the (immutable) domain object for reuse; a
    planner in use by another thread is not shared, a new one is compiled instead."""
    with _CACHE_LOCK:
        cached = domain.__dict__.get("_planner")
        if cached is not None and not cached.busy:
            cached.busy = True
            return cached
        planner = Planner(domain)
        planner.busy = True
        if cached is None:
            object.__setattr__(domain, "_planner", planner)
        return planner


def find_plans(domain: Domain, problem: Problem, which: str = "first", time_limit=None, max_nodes=None,
               max_depth=None, progress=None, cost_bound=None) -> SearchResult:
    """Search for plans of ``problem`` in ``domain`` (SHOP2 semantics).

    ``which``: "first", "all", "shortest" (fewest actions, ties: first found) or "cheapest"
    (lowest cost, branch and bound, ties: first found).  ``cost_bound`` prunes partial plans costing
    more (SHOP's ``:optimize-cost N``).  Limits never hang: the result says which one was hit and
    carries the plans found so far."""
    planner = planner_for(domain)
    try:
        return planner.search(problem, which=which, time_limit=time_limit, max_nodes=max_nodes,
                              max_depth=max_depth, progress=progress, cost_bound=cost_bound)
    finally:
        planner.busy = False
