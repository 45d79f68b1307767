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

import sys
import threading
import time

from .clauses import (
    ATOM,
    PROT,
    CompiledMethod,
    CompiledOperator,
    bind_aliases,
    build_fresh,
    instantiate,
    network_of,
    unify_head,
)
from .conditions import Context, TimeUp
from .errors import ShopError, UnknownTaskError, located
from .lisp import UNBOUND
from .model import Domain, Problem, TaskAtom
from .network import complete, force_immediate, leaves, reduce, resolve, top_tasks
from .plan import Plan, PlanTree, SearchResult, Stats, Step, TreeNode
from .state import State
from .terms import format_term

WHICH = ("first", "all", "shortest", "cheapest")
DEFAULT_MAX_DEPTH = 100_000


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
            with located(self.domain.source, op.line):
                cop = self._ops[name] = CompiledOperator(op, self.ctx)
        return cop

    def methods(self, name):
        cms = self._methods.get(name)
        if cms is None:
            cms = []
            for m in self.domain.methods_for(name):
                with located(self.domain.source, m.line):
                    cms.append(CompiledMethod(m, self.ctx))
            self._methods[name] = cms
        return cms

    def check(self, problem: Problem) -> None:
        """Every task the problem or a method names must be an operator or a method."""

        def check_atom(atom: TaskAtom, where: str, line):
            if atom.name.startswith("!"):
                op = self.domain.operator(atom.name)
                if op is None:
                    raise UnknownTaskError(
                        f"unknown operator {atom.name}{where}: the domain defines no (:operator ({atom.name} ...) ...)",
                        source=self.domain.source if "method" in where else problem.source,
                        line=line,
                    )
            elif not self.domain.methods_for(atom.name):
                raise UnknownTaskError(
                    f"unknown task {atom.name}{where}: the domain defines no (:method ({atom.name} ...) ...)",
                    source=self.domain.source if "method" in where else problem.source,
                    line=line,
                )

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
        return (
            isinstance(literal, tuple)
            and bool(literal)
            and isinstance(literal[0], str)
            and literal[0] not in ("not", "and", "or", "imply", "forall", "exists", "eval", "call")
            and not self.domain.axioms_for(literal[0])
        )

    # -- one operator application ----------------------------------------------------------------
    def apply(self, cop: CompiledOperator, args, bindings, state: State):
        env = [UNBOUND] * cop.nslots
        aliases = unify_head(cop.head, args, env, cop.head_slots)
        if aliases is None:
            return None
        if cop.has_pre:
            with located(self.domain.source, cop.op.line):
                snap = cop.pre.first(env)
            if snap is None:
                return None
            env = list(snap)
        bindings = bind_aliases(aliases, env, bindings)
        if bindings is None:
            return None
        with located(self.domain.source, cop.op.line):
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
            if kind == PROT:
                state.unprotect(x)
            else:
                state.delete(x)
        for kind, x in adds:
            if kind == ATOM:
                state.add(x)
        prots = state.protections
        if prots:
            for kind, x in dels:
                if kind == ATOM and x in prots and x not in state:
                    state.undo_to(mark)
                    return None
            for kind, x in adds:
                if kind == ATOM and ("not", x) in prots:
                    state.undo_to(mark)
                    return None
            for literal in state.complex_protections:
                if not self._holds(literal):
                    state.undo_to(mark)
                    return None
        for kind, x in adds:
            if kind == PROT:
                if not self._holds(x):
                    state.undo_to(mark)
                    raise ShopError(
                        f"operator {cop.name} adds the protection {format_term(x)}, which "
                        f"does not hold in the state{cop.where}"
                    )
                state.protect(x, self._simple_literal(x))
        step_args = tuple(build_fresh(p, env, {}) for p in cop.head)
        return Step(cop.name, step_args, float(cost)), bindings

    def reductions(self, cm: CompiledMethod, args, bindings, ground_env=False):
        """SHOP's apply-method, lazily: the first branch whose precondition holds gives one reduction
        per satisfier (made immediate, repeats dropped); later branches are not tried."""
        env0 = [UNBOUND] * cm.nslots
        aliases = unify_head(cm.head, args, env0, cm.head_slots)
        if aliases is None:
            return
        for name, cond, tmpl in cm.branches:
            with located(self.domain.source, cm.method.line):
                sols = cond.all(env0)
            if not sols:
                continue
            seen = set()
            fresh: dict = {}
            for snap in sols:
                env = list(snap)
                nb = bind_aliases(aliases, env, bindings)
                if nb is None:
                    continue
                red = instantiate(tmpl, env, fresh, ground_env and not aliases)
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
    def search(
        self,
        problem: Problem,
        which="first",
        time_limit=None,
        max_nodes=None,
        max_depth=None,
        progress=None,
        cost_bound=None,
    ) -> SearchResult:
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
        self.ctx.deadline = deadline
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
        if not root[1]:
            plans.append(self._plan(root, net))  # nothing to do: the empty plan
            stack = []
        dead_end = None  # the deepest node none of whose tasks could be done, for the explanation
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
        except TimeUp:
            limit = "time"
        except RecursionError:
            raise ShopError(
                "a precondition recurses without end (more than 200000 nested proofs): a "
                "recursive axiom probably calls itself before any base case can stop it",
                source=self.domain.source,
            ) from None
        finally:
            sys.setrecursionlimit(old_limit)
            self.ctx.deadline = None
            state.undo_to(0)
        if limit is None and depth_cut and not (which == "first" and plans):
            limit = "depth"  # branches were cut: the plans (if any) may not be all there are
        seconds = time.perf_counter() - started
        if progress is not None:
            progress(nodes)
        stats = Stats(
            nodes_expanded=nodes,
            backtracks=backtracks,
            seconds=seconds,
            plans_found=len(plans),
            inferences=self.ctx.inferences,
        )
        explanation = None
        if not plans:
            from .explain import explain_failure

            # explaining re-proves preconditions, which can be as slow as the search: bound it too
            budget = 2.0 if time_limit is None else max(0.2, min(2.0, 0.2 * time_limit))
            self.ctx.deadline = time.perf_counter() + budget
            try:
                explanation = explain_failure(self, problem, dead_end)
            finally:
                self.ctx.deadline = None
        return SearchResult(plans=tuple(plans), stats=stats, limit=limit, explanation=explanation)

    def _expand(self, node, state):
        """The successors of a search node, one at a time (SHOP's seek-plans for one node): the
        first :immediate top task if there is one, otherwise every top task in order."""
        net, top, plan, cost, nact, depth, bindings, events = node
        chosen = top
        for leaf in top:
            if leaf.immediate:
                chosen = (leaf,)
                break
        for leaf in chosen:
            args = leaf.args if leaf.ground else resolve(leaf.args, bindings)
            if leaf.primitive:
                cop = self._ops.get(leaf.name) or self.operator(leaf.name)
                if cop is None:
                    raise UnknownTaskError(
                        f"unknown operator {leaf.name}: the domain defines no (:operator ({leaf.name} ...) ...)",
                        source=self.domain.source,
                    )
                res = self.apply(cop, args, bindings, state)
                if res is None:
                    continue
                step, nb = res
                new_net, new_top = complete(net, top, leaf)
                yield (
                    new_net,
                    new_top,
                    (step, plan),
                    cost + step.cost,
                    nact + (0 if step.internal else 1),
                    depth + 1,
                    nb,
                    (("s", leaf, step), events),
                )
                continue
            cms = self._methods.get(leaf.name) or self.methods(leaf.name)
            if not cms:
                raise UnknownTaskError(
                    f"unknown task {leaf.name}: the domain defines no method for it", source=self.domain.source
                )
            for cm in cms:
                for name, alt, nb in self.reductions(cm, args, bindings, leaf.ground):
                    if alt is None:
                        new_net, new_top = complete(net, top, leaf)
                    else:
                        new_net, new_top = reduce(net, top, leaf, alt)
                    yield (new_net, new_top, plan, cost, nact, depth + 1, nb, (("r", leaf, cm.name, name, alt), events))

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


def planner_for(domain: Domain) -> Planner:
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


def find_plans(
    domain: Domain,
    problem: Problem,
    which: str = "first",
    time_limit=None,
    max_nodes=None,
    max_depth=None,
    progress=None,
    cost_bound=None,
) -> SearchResult:
    """Search for plans of ``problem`` in ``domain`` (SHOP2 semantics).

    ``which``: "first", "all", "shortest" (fewest actions, ties: first found) or "cheapest"
    (lowest cost, branch and bound, ties: first found).  ``cost_bound`` prunes partial plans costing
    more (SHOP's ``:optimize-cost N``).  Limits never hang: the result says which one was hit and
    carries the plans found so far."""
    planner = planner_for(domain)
    try:
        return planner.search(
            problem,
            which=which,
            time_limit=time_limit,
            max_nodes=max_nodes,
            max_depth=max_depth,
            progress=progress,
            cost_bound=cost_bound,
        )
    finally:
        planner.busy = False
