"""From Lisp forms to the domain model: ``defdomain``, ``defproblem`` and ``make-problem`` as they
are written in the wild (inside ``defun``/``let``/``eval-when``, quoted, SHOP2 and SHOP3 argument
forms).  Shape errors name the form, its line and what a correct form looks like."""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

from . import pddl
from .errors import ShopSyntaxError
from .lisp import strip
from .model import EMPTY_TASKS, Atom, Axiom, Branch, Domain, Method, Operator, Problem, TaskAtom, TaskList
from .sexpr import read_all
from .terms import DottedList, LispString, Term, Var

_ARITHMETIC_HEADS = {
    "+",
    "-",
    "*",
    "/",
    "max",
    "min",
    "abs",
    "1+",
    "1-",
    "expt",
    "sqrt",
    "float",
    "if",
    "eval",
    "quote",
    "length",
}


def _pos(form: Any, source: str) -> dict[str, Any]:
    return {"source": source, "line": getattr(form, "line", None), "column": getattr(form, "column", None)}


def _unquote(form: Any) -> Any:
    while isinstance(form, tuple) and len(form) == 2 and form[0] in ("quote", "quasiquote"):
        form = form[1]
    return form


def _walk(forms: Any, heads: tuple[str, ...]) -> Iterator[tuple[Any, ...]]:
    """Yield every form headed by one of ``heads``, looking inside wrappers but not inside a hit."""
    for form in forms:
        if isinstance(form, tuple) and form:
            if form[0] in heads:
                yield form
            else:
                yield from _walk(form, heads)


def parse_domains(text: str, source: str = "<domain>") -> tuple[Domain, ...]:
    """Every ``defdomain`` in ``text``, in order (wrappers, comments and other forms are tolerated)."""
    forms = read_all(text, source)
    classes = _domain_classes(forms)
    domains = tuple(domain_from_form(form, source, classes) for form in _walk(forms, ("defdomain",)))
    if not domains:
        raise ShopSyntaxError(
            "no (defdomain name (...)) form found; a SHOP domain file must contain one", source=source
        )
    return domains


def parse_domain(text: str, source: str = "<domain>", name: str | None = None) -> Domain:
    """The ``defdomain`` called ``name`` in ``text`` (default: the first one)."""
    domains = parse_domains(text, source)
    if name is None:
        return domains[0]
    for domain in domains:
        if domain.name == name.lower():
            return domain
    raise ShopSyntaxError(
        f"no domain named {name.lower()} in the file; it defines: " + ", ".join(d.name for d in domains),
        source=source,
    )


def parse_problems(text: str, source: str = "<problem>") -> tuple[Problem, ...]:
    """Every ``defproblem`` / ``make-problem`` form in ``text`` (also under ``#.``), in order."""
    forms = read_all(text, source)
    problems = tuple(problem_from_form(f, source) for f in _walk(forms, ("defproblem", "make-problem")))
    if not problems:
        raise ShopSyntaxError("no (defproblem ...) or (make-problem ...) form found", source=source)
    return problems


def _domain_classes(forms: Any) -> dict[str, tuple[str, ...]]:
    """``(defclass name (superclasses...) ...)`` forms of the file: a domain's ``:type`` may name one."""
    out: dict[str, tuple[str, ...]] = {}
    for form in _walk(forms, ("defclass",)):
        if len(form) >= 3 and isinstance(form[1], str) and isinstance(form[2], tuple):
            out[form[1]] = tuple(s for s in form[2] if isinstance(s, str))
    return out


def _is_pddl_class(name: Any, classes: dict[str, tuple[str, ...]], seen: frozenset[str] = frozenset()) -> bool:
    if not isinstance(name, str) or name in seen:
        return False
    if name in pddl.PDDL_CLASSES:
        return True
    return any(_is_pddl_class(s, classes, seen | {name}) for s in classes.get(name, ()))


def _options(form: Any) -> dict[str, Any]:
    name = form[1]
    if not isinstance(name, tuple):
        return {}
    rest = name[1:]
    return {k: v for k, v in zip(rest[::2], rest[1::2]) if isinstance(k, str)}


def domain_from_form(form: Any, source: str, classes: dict[str, tuple[str, ...]] | None = None) -> Domain:
    if len(form) < 3:
        raise ShopSyntaxError(
            "defdomain needs a name and a list of items: (defdomain name (items...))", **_pos(form, source)
        )
    name = form[1]
    if isinstance(name, tuple):  # (defdomain (name :type pddl-domain ...) ...)
        name = name[0] if name else None
    if not isinstance(name, str):
        raise ShopSyntaxError("the domain name must be a symbol", **_pos(form, source))
    items = _unquote(form[2])
    if not isinstance(items, tuple):
        raise ShopSyntaxError("defdomain's second argument must be a list of items", **_pos(form, source))
    is_pddl = _is_pddl_class(_unquote(_options(form).get(":type")), classes or {})
    operators: list[Operator] = []
    methods: list[Method] = []
    axioms: list[Axiom] = []
    if is_pddl:  # SHOP3 puts its equality axiom in front of a PDDL domain's items
        axioms.append(axiom_from_form(pddl.EQUALITY_AXIOM, source))
    _domain_items(items, form, source, operators, methods, axioms, 0)
    return Domain(name=name, operators=tuple(operators), methods=tuple(methods), axioms=tuple(axioms), source=source)


_MAX_INCLUDES = 8


def _domain_items(
    items: tuple[Any, ...],
    form: Any,
    source: str,
    operators: list[Operator],
    methods: list[Method],
    axioms: list[Axiom],
    depth: int,
) -> None:
    for item in items:
        if not isinstance(item, tuple) or not item:
            raise ShopSyntaxError(
                f"a domain item must be a list such as (:operator ...), got {item!r}", **_pos(form, source)
            )
        kind = item[0]
        if kind == ":operator":
            operators.append(operator_from_form(item, source))
        elif kind == ":op":
            operators.append(op_from_form(item, source))
        elif kind == ":method":
            methods.append(method_from_form(item, source))
        elif kind == ":-":
            axioms.append(axiom_from_form(item, source))
        elif kind == ":action":
            operators.append(Operator(**pddl.action_parts(item, source), line=getattr(item, "line", None)))
        elif kind == ":pddl-method":
            head, bname, pre, tasks = pddl.pddl_method_parts(item, source)
            mhead = _check_head(head, item, source, "a method", False)
            branch = Branch(bname, pre, task_list_from_form(tasks, item, source))
            methods.append(Method(head=mhead, branches=(branch,), line=getattr(item, "line", None)))
        elif kind == ":types":
            axioms.extend(axiom_from_form(a, source) for a in pddl.type_axioms(item, source))
        elif kind in pddl.DECLARATIONS:
            continue
        elif kind == ":include":
            if depth >= _MAX_INCLUDES:
                raise ShopSyntaxError(f"(:include ...) nested more than {_MAX_INCLUDES} deep", **_pos(item, source))
            path, included = _include(item, source)
            _domain_items(included, item, path, operators, methods, axioms, depth + 1)
        else:
            raise ShopSyntaxError(
                f"unsupported domain item {kind!r}: the planner reads :operator, :op, :method, :-, :action, "
                ":pddl-method, :types, :include, :requirements, :predicates, :static and :constants items",
                **_pos(item, source),
            )


def _first_string(form: Any) -> str | None:
    if isinstance(form, LispString):
        return str(form)
    if isinstance(form, tuple):
        for x in form:
            found = _first_string(x)
            if found is not None:
                return found
    return None


def _include(item: Any, source: str) -> tuple[str, tuple[Any, ...]]:
    """``(:include domain-name path)``: the items of ``(define (domain domain-name) ...)`` in the PDDL
    file ``path`` (a string, or ``#.(merge-pathnames "file" ...)``: the file next to this one)."""
    if len(item) != 3 or not isinstance(item[1], str):
        raise ShopSyntaxError('(:include domain-name "file.pddl") expected', **_pos(item, source))
    wanted = item[1]
    rel = _first_string(item[2])
    if rel is None:
        raise ShopSyntaxError(
            f'(:include {wanted} ...): the file must be a string or (merge-pathnames "file" ...)',
            **_pos(item, source),
        )
    path = os.path.join(os.path.dirname(source), rel) if not os.path.isabs(rel) else rel
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise ShopSyntaxError(f"(:include {wanted} {rel!r}): cannot read {path}: {exc}", **_pos(item, source)) from None
    for form in _walk(read_all(text, path), ("define",)):
        if len(form) >= 2 and isinstance(form[1], tuple) and tuple(form[1][:2]) == ("domain", wanted):
            return path, tuple(form[2:])
    raise ShopSyntaxError(
        f"(:include {wanted} ...): {path} has no (define (domain {wanted}) ...)", **_pos(item, source)
    )


def _check_head(head: Any, item: Any, source: str, what: str, bang: bool | None) -> Atom:
    if not isinstance(head, tuple) or not head or not isinstance(head[0], str):
        raise ShopSyntaxError(f"{what} head must be a list starting with a symbol, got {head!r}", **_pos(item, source))
    if bang is True and not head[0].startswith("!"):
        raise ShopSyntaxError(f"operator name {head[0]!r} must start with '!'", **_pos(item, source))
    if bang is False and head[0].startswith("!"):
        raise ShopSyntaxError(
            f"method name {head[0]!r} must not start with '!' (that marks operators)", **_pos(item, source)
        )
    return tuple(head)


def _is_cost(form: Any) -> bool:
    if isinstance(form, (int, float, Var)):
        return True
    return isinstance(form, tuple) and bool(form) and form[0] in _ARITHMETIC_HEADS


def _effects(form: Any) -> Term:
    """A delete or add list: a list of atoms, a single atom, or a variable holding a list."""
    if isinstance(form, Var):
        return form
    if isinstance(form, tuple) and form and isinstance(form[0], str) and form[0] not in (":protection", "forall"):
        return (tuple(form),)  # a single atom written without the enclosing list
    if isinstance(form, tuple) and form and form[0] in (":protection", "forall"):
        return (tuple(form),)
    return tuple(form) if isinstance(form, tuple) else form


def operator_from_form(item: Any, source: str) -> Operator:
    """SHOP2 ``(:operator h pre del add [cost])``; also SHOP1 ``(:operator h del add [cost])``,
    which SHOP3 still accepts and the logistics and blocks domains use."""
    parts = item[1:]
    if not parts:
        raise ShopSyntaxError(
            "(:operator (!name ?args) precondition delete add [cost]) needs a head", **_pos(item, source)
        )
    head = _check_head(parts[0], item, source, "an operator", True)
    rest = parts[1:]
    if len(rest) == 2:
        pre, dele, add, cost = (), rest[0], rest[1], 1.0
    elif len(rest) == 3:
        if _is_cost(rest[2]) and not isinstance(rest[2], Var):
            pre, dele, add, cost = (), rest[0], rest[1], rest[2]
        else:
            pre, dele, add, cost = rest[0], rest[1], rest[2], 1.0
    elif len(rest) == 4:
        pre, dele, add, cost = rest
    else:
        raise ShopSyntaxError(
            f"operator {head[0]} has {len(rest)} parts after its head; expected "
            "precondition, delete list, add list and an optional cost",
            **_pos(item, source),
        )
    return Operator(
        head=head,
        precondition=pre,
        delete=_effects(dele),
        add=_effects(add),
        cost=cost,
        line=getattr(item, "line", None),
    )


_OP_KEYS = {":precond": "precondition", ":delete": "delete", ":add": "add", ":cost": "cost"}


def op_from_form(item: Any, source: str) -> Operator:
    """SHOP3's keyword form ``(:op (!name ?args) :precond P :delete D :add A :cost C)``; every
    keyword is optional."""
    if len(item) < 2:
        raise ShopSyntaxError(
            "(:op (!name ?args) [:precond P] [:delete D] [:add A] [:cost C]) needs a head", **_pos(item, source)
        )
    head = _check_head(item[1], item, source, "an operator", True)
    parts: dict[str, Any] = {"precondition": (), "delete": (), "add": (), "cost": 1.0}
    rest = item[2:]
    if len(rest) % 2:
        raise ShopSyntaxError(
            f"operator {head[0]}: (:op ...) takes keyword/value pairs after the head", **_pos(item, source)
        )
    for key, value in zip(rest[::2], rest[1::2]):
        field_name = _OP_KEYS.get(key)
        if field_name is None:
            raise ShopSyntaxError(
                f"operator {head[0]}: unknown keyword {key!r}; (:op ...) accepts " + ", ".join(_OP_KEYS),
                **_pos(item, source),
            )
        parts[field_name] = value
    return Operator(
        head=head,
        precondition=parts["precondition"],
        delete=_effects(parts["delete"]),
        add=_effects(parts["add"]),
        cost=parts["cost"],
        line=getattr(item, "line", None),
    )


def method_from_form(item: Any, source: str) -> Method:
    parts = item[1:]
    if not parts:
        raise ShopSyntaxError(
            "(:method (name ?args) [branch-name] precondition tasks ...) needs a head", **_pos(item, source)
        )
    head = _check_head(parts[0], item, source, "a method", False)
    rest = list(parts[1:])
    branches: list[Branch] = []
    while rest:
        name = None
        if isinstance(rest[0], str) and len(rest) >= 3:
            name = rest.pop(0)
        if len(rest) < 2:
            raise ShopSyntaxError(
                f"method {head[0]}: each branch needs a precondition and a task list "
                f"(branch {len(branches) + 1} is incomplete)",
                **_pos(item, source),
            )
        pre = rest.pop(0)
        tasks = task_list_from_form(rest.pop(0), item, source)
        branches.append(Branch(name, pre, tasks))
    if not branches:
        raise ShopSyntaxError(f"method {head[0]} has no branches", **_pos(item, source))
    return Method(head=head, branches=tuple(branches), line=getattr(item, "line", None))


def axiom_from_form(item: Any, source: str) -> Axiom:
    parts = item[1:]
    if not parts:
        raise ShopSyntaxError("(:- (head ?args) [name] tail ...) needs a head", **_pos(item, source))
    head = _check_head(parts[0], item, source, "an axiom", None)
    rest = list(parts[1:])
    if not rest:
        return Axiom(head=head, branches=(Branch(None, ()),), line=getattr(item, "line", None))
    branches: list[Branch] = []
    while rest:
        name = None
        if isinstance(rest[0], str) and len(rest) >= 2:
            name = rest.pop(0)
        branches.append(Branch(name, rest.pop(0)))
    return Axiom(head=head, branches=tuple(branches), line=getattr(item, "line", None))


def task_from_form(form: Any, item: Any, source: str) -> TaskAtom:
    body = tuple(form)
    immediate = False
    if body and body[0] == ":task":
        body = body[1:]
    if body and body[0] == ":immediate":
        immediate = True
        body = body[1:]
    if not body or not isinstance(body[0], str):
        raise ShopSyntaxError(f"a task must be (name args...), got {form!r}", **_pos(item, source))
    return TaskAtom(body[0], tuple(body[1:]), immediate)


def task_list_from_form(form: Any, item: Any, source: str) -> TaskList:
    """SHOP's ``process-task-list``: () is empty; (:ordered ..)/(:unordered ..) are kept; a bare
    task becomes a one-task ordered list; a list of tasks is ordered."""
    form = _unquote(form)
    if isinstance(form, DottedList) or not isinstance(form, tuple):
        raise ShopSyntaxError(f"a task list must be a list, got {form!r}", **_pos(item, source))
    if not form:
        return EMPTY_TASKS
    head = form[0]
    items: list[TaskAtom | TaskList] = []
    if head in (":ordered", ":unordered"):
        for sub in form[1:]:
            tl = task_list_from_form(sub, item, source) if _is_task_list(sub) else None
            if tl is None:
                items.append(task_from_form(sub, item, source))
            elif tl.items:
                items.append(tl)
        return TaskList(head == ":ordered", tuple(items))
    if isinstance(head, str):
        return TaskList(True, (task_from_form(form, item, source),))
    for sub in form:
        if _is_task_list(sub):
            tl = task_list_from_form(sub, item, source)
            if tl.items:
                items.append(tl)
        else:
            if not isinstance(sub, tuple):
                raise ShopSyntaxError(f"a task must be a list (name args...), got {sub!r}", **_pos(item, source))
            items.append(task_from_form(sub, item, source))
    return TaskList(True, tuple(items))


def _is_task_list(form: Any) -> bool:
    return isinstance(form, tuple) and bool(form) and form[0] in (":ordered", ":unordered")


def problem_from_form(form: Any, source: str) -> Problem:
    line = getattr(form, "line", None)
    args = [_unquote(a) for a in form[1:]]
    if len(args) == 4:
        name, domain_name, state, tasks = args
    elif len(args) == 3:
        name, state, tasks = args
        domain_name = None
    else:
        raise ShopSyntaxError(
            f"({form[0]} name [domain] state tasks) takes 3 or 4 arguments, got {len(args)}", **_pos(form, source)
        )
    if isinstance(name, tuple) and name:  # SHOP3: (defproblem (name :keys...) ...)
        name = name[0]
    if isinstance(domain_name, tuple):
        domain_name = domain_name[0] if domain_name else None
    if not isinstance(name, str):
        raise ShopSyntaxError("a problem name must be a symbol", **_pos(form, source))
    if not isinstance(state, tuple):
        raise ShopSyntaxError(f"problem {name}: the initial state must be a list of atoms", **_pos(form, source))
    atoms: list[Atom] = []
    for atom in state:
        if not isinstance(atom, tuple) or not atom or not isinstance(atom[0], str):
            raise ShopSyntaxError(f"problem {name}: {atom!r} is not an atom (pred args...)", **_pos(form, source))
        atoms.append(strip(atom))
    return Problem(
        name=name,
        domain_name=domain_name,
        state=tuple(atoms),
        tasks=task_list_from_form(tasks, form, source),
        source=source,
        line=line,
    )
