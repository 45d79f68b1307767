"""Clauses compiled for search: operators (head, precondition, effect lists, cost) and methods
(head, if-then-else branches with their task templates), plus the unification of a task with a
clause head.  Compiled once per domain; every search reuses them.

Effect lists are expanded the way SHOP3's ``process-delete-list``/``process-add-list`` do (the last
written effect first, each atom once), because the order of state changes decides the order in which
satisfiers are found later (see :mod:`planner.shop.state`).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable
from typing import Any, TypeAlias

from .conditions import Condition, Context, normalize
from .errors import ShopError, UnboundVariableError
from .lisp import UNBOUND, Evaluator, LispCompiler, strip
from .model import Axiom, Method, Operator, TaskAtom, TaskList
from .network import Leaf, Net, seq
from .patterns import Env, Pattern, Scope, build, compile_pattern, match, tuple_builder, unbound_names
from .solutions import ALL, Solver, collect_all
from .terms import Term, Var, format_term, make_list, variables_of

PROT = 1
ATOM = 0
_FORALL = 2
Effect: TypeAlias = tuple[int, Any]  # (ATOM, atom) or (PROT, protected literal)
# a compiled effect item: (ATOM | PROT, pattern, the effect as written) or (_FORALL, bounds, items)
_Item: TypeAlias = tuple[Any, ...]
_fresh_counter = itertools.count(1)


def _where(kind: str, item: Operator | Method | Axiom) -> str:
    place = f"line {item.line}" if item.line else item.origin
    return f" in {kind} {item.name}" + (f" ({place})" if place else "")


class _Effects:
    """A delete or add list, expanded per application in SHOP's order."""

    def __init__(self, form: Term, scope: Scope, ctx: Context, where: str, what: str) -> None:
        self.scope = scope
        self.where = where
        self.what = what
        self.ctx = ctx
        self.var: Pattern | None = None
        self.items: list[_Item] | None = None
        if isinstance(form, Var):
            self.var = compile_pattern(form, scope)
        else:
            self.items = [self._compile_item(e) for e in (form or ())]
        # no forall, no list variable: build the items directly, last written first
        self.plain: list[tuple[int, Pattern, Term, Callable[[Env], tuple[Any, ...]] | None]] | None = None
        if self.items is not None and all(i[0] != _FORALL for i in self.items):
            self.plain = [
                (kind, pat, form, tuple_builder(pat[1]) if pat[0] == "l" else None)
                for kind, pat, form in reversed(self.items)
            ]

    def _compile_item(self, e: Term) -> _Item:
        e = strip(e)
        if isinstance(e, Var):  # (:op (!!assert ?fact) :add (?fact)): an atom given at run time
            return (ATOM, compile_pattern(e, self.scope), e)
        if not isinstance(e, tuple) or not e:
            raise ShopError(f"{e!r} is not an effect (an atom, (:protection atom) or (forall ...)){self.where}")
        if e[0] == ":protection":
            return (PROT, compile_pattern(e[1], self.scope), e)
        if e[0] == "forall":
            if len(e) != 4:
                raise ShopError(f"(forall (?vars) bounds effects) expected, got {format_term(e)}{self.where}")
            bounds = self.ctx.compile_precondition(e[2], self.scope, ALL, self.where)
            body = e[3]
            if not (isinstance(body, tuple) and body and isinstance(body[0], tuple)):
                body = (body,)  # a single effect written without its list
            subs = [self._compile_item(x) for x in body]
            return (_FORALL, bounds, subs)
        return (ATOM, compile_pattern(e, self.scope), e)

    def expand(self, env: Env) -> list[Effect]:
        """SHOP's process-*-list + shop-union: last written first, each atom once."""
        plain = self.plain
        if plain is not None:
            out: dict[Effect, None] = {}  # an ordered set: each effect once, first place kept
            for kind, pat, form, fast in plain:
                if fast is not None:
                    value = fast(env)
                    if UNBOUND in value:
                        value = UNBOUND
                else:
                    value = build(pat, env)
                if value is UNBOUND:
                    names = ", ".join(unbound_names(pat, env, self.scope))
                    raise UnboundVariableError(
                        f"unbound variable {names} in the {self.what} effect {format_term(form)}"
                        f"{self.where}: bind it in the precondition or the operator's head"
                    )
                if pat[0] == "v" and isinstance(value, tuple) and value and value[0] == ":protection":
                    kind, value = PROT, value[1]
                item = (kind, value)
                if item not in out:
                    out[item] = None
            return list(out)
        seq: list[Effect] = []
        if self.var is not None:
            value = build(self.var, env)
            if value is UNBOUND:
                raise UnboundVariableError(f"the {self.what} list variable has no value{self.where}")
            if not isinstance(value, tuple):
                raise ShopError(
                    f"the {self.what} list variable holds {format_term(value)}, not a list of atoms{self.where}"
                )
            for atom in value:
                if isinstance(atom, tuple) and atom and atom[0] == ":protection":
                    seq.append((PROT, atom[1]))
                else:
                    seq.append((ATOM, atom))
        elif self.items is not None:
            self._expand_items(self.items, env, seq)
        return list(dict.fromkeys(reversed(seq)))

    def _expand_items(self, items: list[_Item], env: Env, seq: list[Effect]) -> None:
        for item in items:
            if item[0] == _FORALL:
                bounds: Solver = item[1]
                budget = self.ctx.budget
                for snap in collect_all(bounds, env, budget):
                    budget.work += 1
                    if budget.work >= budget.next_check:
                        budget.check()
                    self._expand_items(item[2], list(snap), seq)
                continue
            kind, pat, form = item
            value = build(pat, env)
            if value is UNBOUND:
                names = ", ".join(unbound_names(pat, env, self.scope))
                raise UnboundVariableError(
                    f"unbound variable {names} in the {self.what} effect {format_term(form)}{self.where}: "
                    f"bind it in the precondition or the operator's head"
                )
            seq.append((kind, value))


def _effect_vars(effects: Term, out: dict[Var, Term], bound_here: frozenset[Var] = frozenset()) -> None:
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


def _check_effect_variables(op: Operator, where: str) -> None:
    """An effect variable that neither the head nor the precondition can bind is a domain error
    (SHOP3 only notices when it tries to add a non-ground atom)."""
    known = set(variables_of(op.head)) | set(variables_of(op.precondition))
    found: dict[Var, Term] = {}
    _effect_vars(op.delete, found)
    _effect_vars(op.add, found)
    for v, e in found.items():
        if v not in known:
            raise UnboundVariableError(
                f"unbound variable {v.name} in the effect {format_term(e)}{where}: it appears in neither "
                f"the operator's head nor its precondition"
            )


class CompiledOperator:
    """An operator compiled for search: head patterns, precondition, effect lists and cost."""

    def __init__(self, op: Operator, ctx: Context) -> None:
        self.op = op
        self.name = op.name
        self.where = _where("operator", op)
        scope = self.scope = Scope()
        self.head = [compile_pattern(strip(a), scope) for a in op.head[1:]]
        self.head_slots = _head_slots(self.head)
        self.has_pre = normalize(op.precondition) != ("and",)  # () is no precondition
        self.pre: Condition | None = Condition(op.precondition, scope, ctx, self.where) if self.has_pre else None
        self.dels = _Effects(op.delete, scope, ctx, self.where, "delete")
        self.adds = _Effects(op.add, scope, ctx, self.where, "add")
        _check_effect_variables(op, self.where)
        cost = strip(op.cost)
        if isinstance(cost, (int, float)):
            self.cost: Evaluator = lambda _env: cost
        else:
            self.cost = LispCompiler(scope.slot, self.where).compile(cost)
        self.nslots = len(scope)


class CompiledMethod:
    """A method compiled for search: head patterns and its branches (name, condition, task template)."""

    def __init__(self, method: Method, ctx: Context) -> None:
        self.method = method
        self.name = method.name
        self.where = _where("method", method)
        scope = self.scope = Scope()
        self.head = [compile_pattern(strip(a), scope) for a in method.head[1:]]
        self.head_slots = _head_slots(self.head)
        self.branches: list[tuple[str, Condition, _Template]] = []
        for i, br in enumerate(method.branches):
            cond = Condition(br.precondition, scope, ctx, self.where + f", branch {br.name or i + 1}")
            tasks = br.tasks if br.tasks is not None else TaskList(True, ())
            self.branches.append((br.name or f"branch-{i + 1}", cond, _compile_tasks(tasks, scope)))
        self.nslots = len(scope)


# a task template: ("t", name, arg patterns, immediate, fast builder) or ("s", ordered, templates)
_Template: TypeAlias = tuple[Any, ...]


def _compile_tasks(tl: TaskList, scope: Scope) -> _Template:
    def comp(item: TaskAtom | TaskList) -> _Template:
        if isinstance(item, TaskAtom):
            pats = [compile_pattern(strip(a), scope) for a in item.args]
            return ("t", item.name, pats, item.immediate, tuple_builder(pats))
        return ("s", item.ordered, [comp(i) for i in item.items])

    return comp(tl)


def build_fresh(p: Pattern, env: Env, fresh: dict[int, Var], made_var: list[bool] | None = None) -> Term:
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
        return tuple(build_fresh(q, env, fresh, made_var) for q in p[1])
    items = tuple(build_fresh(q, env, fresh, made_var) for q in p[1])
    return make_list(items, build_fresh(p[2], env, fresh, made_var))


def instantiate(tmpl: _Template, env: Env, fresh: dict[int, Var], ground_env: bool) -> Net | None:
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
        args = tuple(build_fresh(p, env, fresh, made) for p in tmpl[2])
        return Leaf(tmpl[1], args, tmpl[3], (not made[0]) if ground_env else None)
    return seq(tmpl[1], tuple(c for c in (instantiate(x, env, fresh, ground_env) for x in tmpl[2]) if c is not None))


def network_of(tl: TaskList) -> Net | None:
    def conv(item: TaskAtom | TaskList) -> Net | None:
        if isinstance(item, TaskAtom):
            return Leaf(item.name, tuple(strip(a) for a in item.args), item.immediate)
        return seq(item.ordered, tuple(c for c in (conv(i) for i in item.items) if c is not None))

    return conv(tl)


def _head_slots(head: list[Pattern]) -> list[int] | None:
    """The slots of a head made only of distinct variables (the common case), else None."""
    slots = [p[1] for p in head if p[0] == "v"]
    if len(slots) == len(head) and len(set(slots)) == len(slots):
        return slots
    return None


def unify_head(
    head: list[Pattern], args: tuple[Term, ...], env: Env, slots: list[int] | None = None
) -> list[tuple[Pattern, Var]] | None:
    """Bind the clause's head slots to the task's arguments; free task variables become aliases."""
    if slots is not None and len(slots) == len(args):
        fast: list[tuple[Pattern, Var]] | None = None
        for slot, a in zip(slots, args):
            if a.__class__ is Var:
                if fast is None:
                    fast = []
                fast.append((("v", slot), a))
            else:
                env[slot] = a
        return fast or []
    aliases: list[tuple[Pattern, Var]] = []
    trail: list[int] = []
    if len(head) != len(args):
        return None
    for hp, a in zip(head, args):
        if isinstance(a, Var):
            aliases.append((hp, a))
            continue
        if not match(hp, a, env, trail):
            return None
    return aliases


def bind_aliases(aliases: list[tuple[Pattern, Var]], env: Env, bindings: dict[Var, Term]) -> dict[Var, Term] | None:
    """After a precondition: give free task variables the values their head slots got."""
    if not aliases:
        return bindings
    new: dict[Var, Term] | None = None
    for hp, var in aliases:
        value = build(hp, env)
        if value is UNBOUND:
            if hp[0] == "v":
                env[hp[1]] = var  # the variable travels on, still free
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
