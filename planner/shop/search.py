"""SHOP2's search: depth-first forward decomposition with backtracking, on an explicit stack.

``seek-plans`` in SHOP3 is recursive; here the stack holds, for every :class:`SearchNode` on the
current path, a generator of its successors, so a 2000-step plan needs no deep recursion.  The state
is changed in place by operators and rolled back from its undo log whenever the search returns to a
node (no state copies).  The time limit is one deadline, looked at between nodes and, through the
context's :class:`~planner.shop.solutions.Budget`, inside the proofs and effects of a node.

Which task is tried, in which order, follows SHOP3: if a top task is ``:immediate`` only the first
such task is tried; otherwise every top task is tried in order; methods in the order written,
branches as if-then-else, satisfiers in SHOP's order (see :mod:`planner.shop.conditions`), and method
reductions are forced immediate (SHOP's ``force-immediate-reduction``).
"""

from __future__ import annotations

import random
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, Literal, TypeAlias

from .clauses import (
    ATOM,
    PROT,
    CompiledMethod,
    CompiledOperator,
    Effect,
    bind_aliases,
    build_fresh,
    instantiate,
    network_of,
    unify_head,
)
from .conditions import Context
from .errors import ShopError, UnknownTaskError, UnsupportedFunctionError, located
from .lisp import UNBOUND
from .lisp_scan import check_lisp, combined_error, unsupported_calls
from .model import Domain, Problem, TaskAtom
from .network import Leaf, Net, Top, complete, force_immediate, leaves, reduce, resolve, top_tasks
from .plan import Plan, PlanTree, SearchResult, Stats, Step, TreeNode
from .solutions import CHECK_EVERY, FIRST, Budget, Solver, TimeUp
from .state import Literal as StateLiteral
from .state import State
from .terms import Term, Var, format_term

Which: TypeAlias = Literal["first", "all", "shortest", "all-shortest", "cheapest", "random", "id-first", "id-all"]
WHICH: tuple[Which, ...] = ("first", "all", "shortest", "all-shortest", "cheapest", "random", "id-first", "id-all")
OnPlan: TypeAlias = Callable[[Plan], None]
DEFAULT_MAX_DEPTH = 100_000
EXPLANATION_BUDGET = 2.0  # seconds an explanation may take when the search had no time limit
Progress: TypeAlias = Callable[[int], None]


@dataclass(slots=True)
class Applied:
    """The event of a node made by applying an operator: ``leaf`` became plan step ``step``.  Never
    changed once made (like :class:`SearchNode`, not frozen because one is made per node)."""

    leaf: Leaf
    step: Step


@dataclass(slots=True)
class Reduced:
    """The event of a node made by reducing ``leaf`` with ``method``'s ``branch`` into ``reduction``
    (None when the branch has no subtasks)."""

    leaf: Leaf
    method: str
    branch: str
    reduction: Net | None


# Persistent linked lists, newest first, shared between a node and its successors: (item, rest).
PlanLink: TypeAlias = "tuple[Step, PlanLink] | None"
EventLink: TypeAlias = "tuple[Applied | Reduced, EventLink] | None"


@dataclass(slots=True)
class SearchNode:
    """One node of the search: the task network still to do and what led there.  Treated as immutable
    (successors are new nodes); not frozen only because frozen dataclasses are slower to create, and
    the search creates one per step it tries."""

    network: Net | None
    top: Top  # the network's top tasks, in SHOP's order
    plan: PlanLink  # the steps so far, newest first
    cost: float
    actions: int  # steps that are not !!internal
    depth: int  # operators applied and methods reduced so far
    bindings: dict[Var, Term]  # task variables bound by earlier operators
    events: EventLink  # every application and reduction so far, newest first


class _Frame:
    """A node on the search stack: its successors still to try and the state mark to return to."""

    __slots__ = ("successors", "mark", "node", "expanded")

    def __init__(self, successors: Iterator[SearchNode], mark: int, node: SearchNode) -> None:
        self.successors = successors
        self.mark = mark
        self.node = node
        self.expanded = False  # some successor was generated (else the node is a dead end)


class Planner:
    """A domain compiled for search.  Compiling is done once per domain; searches reuse it."""

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.ctx = Context(domain)
        self._ops: dict[str, CompiledOperator] = {}
        self._methods: dict[str, list[CompiledMethod]] = {}
        self._checkers: dict[StateLiteral, Callable[[], bool]] = {}
        self.busy = False
        self._unknown: dict[str, tuple[str, str | None, int | None]] = {}
        self._rng: random.Random | None = None

    def operator(self, name: str) -> CompiledOperator | None:
        cop = self._ops.get(name)
        if cop is None:
            op = self.domain.operator(name)
            if op is None:
                return None
            with located(self.domain.source, op.line):
                cop = self._ops[name] = CompiledOperator(op, self.ctx)
        return cop

    def methods(self, name: str) -> list[CompiledMethod]:
        cms = self._methods.get(name)
        if cms is None:
            cms = []
            for m in self.domain.methods_for(name):
                with located(self.domain.source, m.line):
                    cms.append(CompiledMethod(m, self.ctx))
            self._methods[name] = cms
        return cms

    def check(self, problem: Problem, strict: bool = False) -> tuple[str, ...]:
        """Every task the problem names must be an operator or a method (else UnknownTaskError).  A task
        only a method names is, as in SHOP3, an error when the search reaches it and a warning before
        (UMT2 names ``!!do-nothing``, which it never defines, in branches SHOP3 never takes); with
        ``strict`` it is an error now.  Returns the warnings, one per unknown task."""
        found: dict[str, tuple[str, str | None, int | None]] = {}

        def check_atom(atom: TaskAtom, where: str, source: str | None, line: int | None) -> None:
            if atom.primitive:
                if self.domain.operator(atom.name) is None and atom.name not in found:
                    found[atom.name] = (
                        f"unknown operator {atom.name}{where}: the domain defines no (:operator ({atom.name} ...) ...)",
                        source,
                        line,
                    )
            elif not self.domain.methods_for(atom.name) and atom.name not in found:
                found[atom.name] = (
                    f"unknown task {atom.name}{where}: the domain defines no (:method ({atom.name} ...) ...)",
                    source,
                    line,
                )

        for atom in problem.tasks.atoms():
            check_atom(atom, f" in problem {problem.name}", problem.source, problem.line)
            if found:
                message, source, line = next(iter(found.values()))
                raise UnknownTaskError(message, source=source, line=line)
        for m in self.domain.methods:
            where = f" in method {m.name}" + (f" ({m.origin})" if m.origin else "")
            for br in m.branches:
                for atom in br.tasks.atoms() if br.tasks is not None else ():
                    check_atom(atom, where, self.domain.source, m.line)
        if strict and found:
            message, source, line = next(iter(found.values()))
            raise UnknownTaskError(message, source=source, line=line)
        if strict:
            check_lisp(self.domain)  # every unsupported Lisp call of the domain, in one error
        self._unknown = found
        warnings = [
            UnknownTaskError(message, source=source, line=line).__str__() for message, source, line in found.values()
        ]
        # SHOP3 evaluates Lisp only when a search reaches it: an unsupported function is a warning
        # now and an error (listing every one of the domain) if the search reaches it
        for ln, name, where in unsupported_calls(self.domain):
            place = f"{self.domain.source or '<domain>'}:{ln}" if ln is not None else (self.domain.source or "<domain>")
            warnings.append(
                f"{place}: Lisp function {name!r} is not in the planner's safe set (in {where}); "
                "a search that reaches it stops with an error"
            )
        return tuple(warnings)

    def _unknown_task(self, name: str, primitive: bool) -> UnknownTaskError:
        known = self._unknown.get(name)
        if known is not None:
            message, source, line = known
            return UnknownTaskError(
                message.replace("unknown", "the search reached the unknown", 1), source=source, line=line
            )
        what = "operator" if primitive else "task"
        return UnknownTaskError(
            f"unknown {what} {name}: the domain defines no " + ("operator" if primitive else "method") + " for it",
            source=self.domain.source,
        )

    # -- protections -----------------------------------------------------------------------------
    def _holds(self, literal: StateLiteral) -> bool:
        fn = self._checkers.get(literal)
        if fn is None:
            if len(self._checkers) >= 20_000:
                self._checkers.clear()
            positive = literal
            negate = False
            if isinstance(literal, tuple) and literal and literal[0] == "not" and len(literal) == 2:
                positive, negate = literal[1], True
            if isinstance(positive, tuple) and positive and not self.domain.axioms_for(positive[0]):
                fn = self._stored_checker(positive, negate)
            else:
                fn = self._proof_checker(*self.ctx.dynamic_goal(literal, FIRST))
            self._checkers[literal] = fn
        return fn()

    def _stored_checker(self, atom: StateLiteral, negate: bool) -> Callable[[], bool]:
        ctx = self.ctx
        return lambda: (atom in ctx.state) != negate

    @staticmethod
    def _proof_checker(solve: Solver, n: int) -> Callable[[], bool]:
        return lambda: solve([UNBOUND] * n, lambda: True)

    def _simple_literal(self, literal: StateLiteral) -> bool:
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
    def apply(
        self, cop: CompiledOperator, args: tuple[Term, ...], bindings: dict[Var, Term], state: State
    ) -> tuple[Step, dict[Var, Term]] | None:
        """Apply the operator to the task's arguments in ``state`` (changed in place, on its undo log):
        the plan step and the task-variable bindings after it, or None if it does not apply."""
        env = [UNBOUND] * cop.nslots
        aliases = unify_head(cop.head, args, env, cop.head_slots)
        if aliases is None:
            return None
        if cop.pre is not None:
            with located(self.domain.source, cop.op.line):
                snap = cop.pre.first(env)
            if snap is None:
                return None
            env = list(snap)
        new_bindings = bind_aliases(aliases, env, bindings)
        if new_bindings is None:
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
        if len(dels) + len(adds) > CHECK_EVERY:  # a forall over a big state: look at the clock as it goes
            _change_checked(state, dels, adds, self.ctx.budget)
        else:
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
        return Step(cop.name, step_args, float(cost)), new_bindings

    def reductions(
        self, cm: CompiledMethod, args: tuple[Term, ...], bindings: dict[Var, Term], ground_env: bool = False
    ) -> Iterator[tuple[str, Net | None, dict[Var, Term]]]:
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
            seen: set[Any] = set()
            fresh: dict[int, Var] = {}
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
        which: Which = "first",
        time_limit: float | None = None,
        max_nodes: int | None = None,
        max_depth: int | None = None,
        progress: Progress | None = None,
        cost_bound: float | None = None,
        deadline: float | None = None,
        explain: bool = True,
        max_plans: int | None = None,
        trees: bool = True,
        on_plan: OnPlan | None = None,
        cpu_limit: float | None = None,
        seed: int | None = None,
    ) -> SearchResult:
        """See :func:`find_plans`."""
        if which not in WHICH:
            raise ValueError(f"which must be one of {', '.join(WHICH)}, not {which!r}")
        if which in ("id-first", "id-all"):
            return self._deepening(
                problem,
                which,
                time_limit,
                max_nodes,
                max_depth,
                progress,
                cost_bound,
                deadline,
                explain,
                max_plans,
                trees,
                on_plan,
                cpu_limit,
            )
        warnings = self.check(problem)
        cpu_deadline = time.process_time() + cpu_limit if cpu_limit is not None else None
        self._rng = random.Random(seed) if which == "random" else None
        kept = 0  # plans handed to on_plan (not kept in memory)
        if max_depth is None:
            max_depth = DEFAULT_MAX_DEPTH
        started = time.perf_counter()
        if time_limit is not None:
            deadline = started + time_limit if deadline is None else min(deadline, started + time_limit)
        old_limit = sys.getrecursionlimit()
        sys.setrecursionlimit(max(old_limit, 200_000))
        state = State(problem.state)
        self.ctx.state = state
        self.ctx.budget.start(deadline, cpu_deadline)
        self.ctx.inferences = 0
        net = network_of(problem.tasks)
        root = SearchNode(net, tuple(top_tasks(net)), None, 0.0, 0, 0, {}, None)
        plans: list[Plan] = []
        best_len: int | None = None
        best_cost: float | None = None
        nodes = 0
        backtracks = 0
        limit: str | None = None
        depth_cut = False
        stack = [_Frame(self._expand(root, state), state.mark(), root)]
        if not root.top:
            plans.append(self._plan(root, net))  # nothing to do: the empty plan
            stack = []
        dead_end: SearchNode | None = None  # the deepest node none of whose tasks could be done
        try:
            while stack:
                frame = stack[-1]
                if state.mark() != frame.mark:
                    state.undo_to(frame.mark)
                child = next(frame.successors, None)
                if child is None:
                    stack.pop()
                    backtracks += 1
                    if not frame.expanded and (dead_end is None or frame.node.depth > dead_end.depth):
                        dead_end = frame.node
                    continue
                frame.expanded = True
                nodes += 1
                if nodes & 7 == 0:
                    if deadline is not None and time.perf_counter() > deadline:
                        limit = "time"
                        break
                    if cpu_deadline is not None and time.process_time() > cpu_deadline:
                        limit = "cpu time"
                        break
                    if progress is not None and nodes & 1023 == 0:
                        progress(nodes)
                if which == "shortest" and best_len is not None and child.actions >= best_len:
                    continue
                if which == "all-shortest" and best_len is not None and child.actions > best_len:
                    continue
                if which == "cheapest" and best_cost is not None and child.cost >= best_cost:
                    continue
                if cost_bound is not None and child.cost > cost_bound:
                    continue
                if not child.top:
                    plan = self._plan(child, net, trees)
                    if which in ("first", "random"):
                        plans.append(plan)
                        break
                    if which == "all":
                        if on_plan is not None:
                            on_plan(plan)  # streamed, not kept: memory stays bounded
                            kept += 1
                        else:
                            plans.append(plan)
                        if max_plans is not None and kept + len(plans) >= max_plans:
                            break
                    elif which == "all-shortest":
                        if best_len is None or child.actions < best_len:
                            plans[:] = []
                            best_len = child.actions
                        plans.append(plan)
                    elif which == "shortest":
                        plans[:] = [plan]
                        best_len = child.actions
                    else:
                        plans[:] = [plan]
                        best_cost = child.cost
                elif child.depth >= max_depth:
                    depth_cut = True
                else:
                    stack.append(_Frame(self._expand(child, state), state.mark(), child))
                if max_nodes is not None and nodes >= max_nodes and stack:
                    limit = "nodes"
                    break
        except TimeUp as up:
            limit = up.kind
        except RecursionError:
            raise ShopError(
                "a precondition recurses without end (more than 200000 nested proofs): a "
                "recursive axiom probably calls itself before any base case can stop it",
                source=self.domain.source,
            ) from None
        finally:
            sys.setrecursionlimit(old_limit)
            self.ctx.budget.start(None)
            self.ctx.state = State()  # the search's state is not restored, just dropped: it may be huge
        if limit is None and depth_cut and not (which == "first" and plans):
            limit = "depth"  # branches were cut: the plans (if any) may not be all there are
        seconds = time.perf_counter() - started
        if progress is not None:
            progress(nodes)
        stats = Stats(
            nodes_expanded=nodes,
            backtracks=backtracks,
            seconds=seconds,
            plans_found=len(plans) + kept,
            inferences=self.ctx.inferences,
        )
        explanation = None
        if not plans and not kept and explain:
            from .explain import explain_failure

            # explaining re-proves preconditions, which can be as slow as the search: it shares the
            # search's deadline, and without one it gets a bounded budget of its own
            self.ctx.budget.start(deadline if deadline is not None else time.perf_counter() + EXPLANATION_BUDGET)
            try:
                explanation = explain_failure(self, problem, dead_end)
            finally:
                self.ctx.budget.start(None)
        return SearchResult(plans=tuple(plans), stats=stats, limit=limit, explanation=explanation, warnings=warnings)

    def _deepening(
        self,
        problem: Problem,
        which: Which,
        time_limit: float | None,
        max_nodes: int | None,
        max_depth: int | None,
        progress: Progress | None,
        cost_bound: float | None,
        deadline: float | None,
        explain: bool,
        max_plans: int | None,
        trees: bool,
        on_plan: OnPlan | None,
        cpu_limit: float | None,
    ) -> SearchResult:
        """SHOP3's iterative deepening (``:id-first``, ``:id-all``): depth-first searches with the depth
        bound 1, 2, 3... (a depth is one task done or reduced) until one finds plans -- the first of
        them, or all plans within that bound -- or no branch was cut by the bound (then there is no
        plan).  The limits hold for the whole sequence of searches."""
        start = time.perf_counter()
        if time_limit is not None:
            deadline = start + time_limit if deadline is None else min(deadline, start + time_limit)
        cpu_end = time.process_time() + cpu_limit if cpu_limit is not None else None
        ceiling = max_depth if max_depth is not None else DEFAULT_MAX_DEPTH
        bound = 1
        nodes = 0
        while True:
            result = self.search(
                problem,
                which="first" if which == "id-first" else "all",
                max_nodes=None if max_nodes is None else max(1, max_nodes - nodes),
                max_depth=bound,
                progress=progress,
                cost_bound=cost_bound,
                deadline=deadline,
                explain=False,
                max_plans=max_plans,
                trees=trees,
                on_plan=on_plan,
                cpu_limit=None if cpu_end is None else max(0.0, cpu_end - time.process_time()),
            )
            nodes += result.stats.nodes_expanded
            if result.plans or result.stats.plans_found or result.limit != "depth" or bound >= ceiling:
                if not result.plans and not result.stats.plans_found and explain and result.limit is None:
                    return self.search(problem, which="first", max_depth=bound, deadline=deadline, explain=True)
                return result
            bound = min(ceiling, bound * 2 if bound < 8 else bound + max(1, bound // 2))

    def _expand(self, node: SearchNode, state: State) -> Iterator[SearchNode]:
        """The successors of a search node, one at a time (SHOP's seek-plans for one node): the
        first :immediate top task if there is one, otherwise every top task in order; with
        ``which="random"`` the top tasks and each method's reductions in a random order."""
        net, top, bindings = node.network, node.top, node.bindings
        chosen = top
        for leaf in top:
            if leaf.immediate:
                chosen = (leaf,)
                break
        rng = self._rng
        if rng is not None and len(chosen) > 1:
            chosen = tuple(rng.sample(chosen, len(chosen)))
        for leaf in chosen:
            args = leaf.args if leaf.ground else resolve(leaf.args, bindings)
            if leaf.primitive:
                cop = self._ops.get(leaf.name) or self.operator(leaf.name)
                if cop is None:
                    raise self._unknown_task(leaf.name, True)
                res = self.apply(cop, args, bindings, state)
                if res is None:
                    continue
                step, nb = res
                new_net, new_top = complete(net, top, leaf)
                yield SearchNode(
                    new_net,
                    new_top,
                    (step, node.plan),
                    node.cost + step.cost,
                    node.actions + (0 if step.internal else 1),
                    node.depth + 1,
                    nb,
                    (Applied(leaf, step), node.events),
                )
                continue
            cms = self._methods.get(leaf.name) or self.methods(leaf.name)
            if not cms:
                raise self._unknown_task(leaf.name, False)
            for cm in cms if rng is None else rng.sample(cms, len(cms)):
                reds: Iterable[tuple[str, Net | None, dict[Var, Term]]] = self.reductions(
                    cm, args, bindings, leaf.ground
                )
                if rng is not None:
                    listed = list(reds)
                    rng.shuffle(listed)
                    reds = listed
                for name, alt, nb in reds:
                    if alt is None:
                        new_net, new_top = complete(net, top, leaf)
                    else:
                        new_net, new_top = reduce(net, top, leaf, alt)
                    yield SearchNode(
                        new_net,
                        new_top,
                        node.plan,
                        node.cost,
                        node.actions,
                        node.depth + 1,
                        nb,
                        (Reduced(leaf, cm.name, name, alt), node.events),
                    )

    @staticmethod
    def steps_of(node: SearchNode) -> list[Step]:
        steps = []
        link = node.plan
        while link is not None:
            steps.append(link[0])
            link = link[1]
        steps.reverse()
        return steps

    def _plan(self, node: SearchNode, root_net: Net | None, tree: bool = True) -> Plan:
        steps = self.steps_of(node)
        if not tree:
            return Plan(steps=tuple(steps), cost=float(node.cost))
        bindings = node.bindings
        events: list[Applied | Reduced] = []
        link = node.events
        while link is not None:
            events.append(link[0])
            link = link[1]
        events.reverse()
        step_of: dict[int, int] = {}  # id(leaf) -> index of its plan step
        reduction_of: dict[int, Reduced] = {}
        for ev in events:
            if isinstance(ev, Applied):
                step_of[id(ev.leaf)] = len(step_of)  # steps are applied in plan order
            else:
                reduction_of[id(ev.leaf)] = ev

        def node_of(leaf: Leaf) -> TreeNode:
            task = (leaf.name,) + (leaf.args if leaf.ground else tuple(resolve(leaf.args, bindings)))
            if id(leaf) in step_of:
                return TreeNode(task=task, step=step_of[id(leaf)])
            red = reduction_of.get(id(leaf))
            if red is None:
                return TreeNode(task=task)
            children = tuple(node_of(c) for c in leaves(red.reduction))
            return TreeNode(task=task, method=red.method, branch=red.branch, children=children)

        old = sys.getrecursionlimit()
        sys.setrecursionlimit(max(old, 200_000))
        try:
            roots = tuple(node_of(leaf) for leaf in leaves(root_net))
        finally:
            sys.setrecursionlimit(old)
        return Plan(steps=tuple(steps), cost=float(node.cost), tree=PlanTree(roots))


def _change_checked(state: State, dels: list[Effect], adds: list[Effect], budget: Budget) -> None:
    """Apply ``dels`` then ``adds`` as :meth:`Planner.apply` does, charging the budget as it goes."""
    for i, (kind, x) in enumerate(dels):
        if i % CHECK_EVERY == 0:
            budget.charge(CHECK_EVERY)
        if kind == PROT:
            state.unprotect(x)
        else:
            state.delete(x)
    for i, (kind, x) in enumerate(adds):
        if i % CHECK_EVERY == 0:
            budget.charge(CHECK_EVERY)
        if kind == ATOM:
            state.add(x)


_CACHE_LOCK = threading.Lock()


def planner_for(domain: Domain) -> Planner:
    """The compiled planner of ``domain``, kept in the domain's index for reuse; a planner in use by
    another thread is not shared, a new one is compiled instead."""
    with _CACHE_LOCK:
        cached = domain.index.planner
        if cached is not None and not cached.busy:
            cached.busy = True
            return cached
        planner = Planner(domain)
        planner.busy = True
        if cached is None:
            domain.index.planner = planner
        return planner


def find_plans(
    domain: Domain,
    problem: Problem,
    which: Which = "first",
    time_limit: float | None = None,
    max_nodes: int | None = None,
    max_depth: int | None = None,
    progress: Progress | None = None,
    cost_bound: float | None = None,
    deadline: float | None = None,
    explain: bool = True,
    max_plans: int | None = None,
    trees: bool = True,
    on_plan: OnPlan | None = None,
    cpu_limit: float | None = None,
    seed: int | None = None,
) -> SearchResult:
    """Search for plans of ``problem`` in ``domain`` (SHOP2 semantics).

    ``which``: "first", "all", "shortest" (fewest actions, ties: first found), "all-shortest" (every
    plan of the fewest actions, SHOP3's ``:all-shallowest``), "cheapest" (lowest cost, branch and
    bound, ties: first found), "random" (the first plan with alternatives tried in a random order,
    from ``seed``), "id-first"/"id-all" (iterative deepening, SHOP3's ``:id-first``/``:id-all``).
    ``cost_bound`` prunes partial plans costing more (SHOP's ``:optimize-cost N``).  ``max_plans``
    stops "all" after that many plans (SHOP3's ``:plan-num-limit``).  ``trees=False`` skips building
    decomposition trees; ``on_plan`` receives each plan of "all" as it is found instead of keeping it
    (memory stays bounded; ``stats.plans_found`` counts them).  ``time_limit`` (wall seconds from now),
    ``cpu_limit`` (CPU seconds of this process from now, SHOP3's ``:time-limit``) and ``deadline`` (a
    ``time.perf_counter()`` value, for a caller whose several searches share one deadline) bound the
    search and the explanation of a failure together; the earlier one holds.  Limits never hang: the
    result says which one was hit and carries the plans found so far.  With ``explain`` (the default)
    a search without a plan says why (:mod:`planner.shop.explain`)."""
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
            deadline=deadline,
            explain=explain,
            max_plans=max_plans,
            trees=trees,
            on_plan=on_plan,
            cpu_limit=cpu_limit,
            seed=seed,
        )
    except UnsupportedFunctionError as exc:
        raise combined_error(domain, exc) from None
    finally:
        planner.busy = False


def prepare(domain: Domain, problem: Problem) -> None:
    """Check that every task ``problem`` and ``domain`` name exists and compile every clause of the
    domain now, so that what the planner refuses (an unsupported function, an effect variable nothing
    binds...) is raised here, located, rather than during a search; later searches reuse the work."""
    planner = planner_for(domain)
    try:
        planner.check(problem, strict=True)
        for op in domain.operators:
            planner.operator(op.name)
        for m in domain.methods:
            planner.methods(m.name)
    finally:
        planner.busy = False
