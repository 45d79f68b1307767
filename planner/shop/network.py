"""The task network SHOP2 searches over, and SHOP2's exact bookkeeping of its "top tasks".

A network is an immutable tree: :class:`Leaf` (one task occurrence) or :class:`Seq` (an ordered or
unordered list of subnetworks).  SHOP keeps, beside the network, the list of tasks that have no
predecessor, and the order of that list decides which task is tried first.  SHOP does not recompute
it from the tree; it edits it: a finished task is removed and the tasks it released are appended at
the end (``delete-task-top-list`` / ``find-next-main-list``), and a reduced task is replaced by the
top tasks of its reduction, also appended (``replace-task-top-list``).  These functions reproduce that
behaviour, including ``force-immediate-reduction``, which makes SHOP descend into a reduction at once.
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, TypeAlias, final

from .terms import Term, Var, format_term, is_ground

TaskKey: TypeAlias = tuple[str, tuple[Term, ...], bool]  # a task occurrence's value


@final
class Leaf:
    """One task occurrence; ``k`` is its value (name, arguments, immediate flag)."""

    __slots__ = ("name", "args", "immediate", "primitive", "ground", "k")

    def __init__(self, name: str, args: tuple[Term, ...], immediate: bool = False, ground: bool | None = None) -> None:
        self.name = name
        self.args = args
        self.immediate = immediate
        self.primitive = name.startswith("!")
        self.ground = is_ground(args) if ground is None else ground
        self.k: TaskKey = (name, args, immediate)

    def as_immediate(self) -> Leaf:
        return Leaf(self.name, self.args, True, self.ground)

    def key(self) -> TaskKey:
        return self.k

    def __repr__(self) -> str:
        body = format_term((self.name,) + tuple(self.args))
        return f"(:immediate {body[1:]}" if self.immediate else body


@final
class Seq:
    __slots__ = ("ordered", "children", "_tk")

    def __init__(self, ordered: bool, children: tuple[Net, ...]) -> None:
        self.ordered = ordered
        self.children = children
        # the keys of the top tasks below, computed on demand by _top_keys (the children never change)
        self._tk: frozenset[TaskKey] | None = None

    def key(self) -> tuple[Any, ...]:
        return (self.ordered, tuple(c.key() for c in self.children))

    def __repr__(self) -> str:
        return "(" + (":ordered " if self.ordered else ":unordered ") + " ".join(map(repr, self.children)) + ")"


Net: TypeAlias = Leaf | Seq
Top: TypeAlias = tuple[Leaf, ...]  # the top tasks of a network, in SHOP's order


def seq(ordered: bool, children: tuple[Net, ...]) -> Net | None:
    """A list of subnetworks; an empty list is nothing and a one-element list is its element.

    SHOP keeps such wrappers (``(:ordered (:ordered ... ))`` grows by one level per recursive
    reduction), but they change neither the top tasks nor what finishing a task releases, and
    collapsing them keeps every network operation proportional to the width of the network instead of
    the depth of the recursion so far."""
    if not children:
        return None
    if len(children) == 1:
        return children[0]
    return Seq(ordered, children)


def top_tasks(net: Net | None) -> list[Leaf]:
    """SHOP's ``get-top-tasks``: the tasks with no predecessor, in tree order."""
    if net is None:
        return []
    if type(net) is Leaf:
        return [net]
    if net.ordered:
        return top_tasks(net.children[0]) if net.children else []
    out: list[Leaf] = []
    for c in net.children:
        out.extend(top_tasks(c))
    return out


def _top_keys(net: Net) -> frozenset[TaskKey]:
    """The values of the tasks SHOP's search order can reach in ``net`` (its top tasks)."""
    if type(net) is Leaf:
        return frozenset((net.k,))
    cached = net._tk
    if cached is None:
        if net.ordered:
            cached = _top_keys(net.children[0])
        else:
            keys: set[TaskKey] = set()
            for c in net.children:
                if type(c) is Leaf:
                    keys.add(c.k)
                else:
                    keys |= c._tk if c._tk is not None else _top_keys(c)
            cached = frozenset(keys)
        net._tk = cached
    return cached


def _path(net: Net, tk: TaskKey) -> list[int] | None:
    """Child indexes from ``net`` down to the first leaf equal to ``tk``, in SHOP's search order
    (every child of an unordered list, only the first of an ordered one), reversed; or None."""
    if type(net) is Leaf:
        return [] if net.k == tk else None
    children = net.children
    if net.ordered:
        first = children[0]
        if type(first) is Leaf:
            return [0] if first.k == tk else None
        p = _path(first, tk)
        if p is not None:
            p.append(0)
        return p
    for i, sub in enumerate(children):
        if type(sub) is Leaf:
            if sub.k == tk:
                return [i]
        else:
            keys = sub._tk
            if keys is None:
                keys = _top_keys(sub)
            if tk in keys:
                p = _path(sub, tk)
                assert p is not None  # its top keys say it is there
                p.append(i)
                return p
    return None


def _lists_on(net: Net, path: list[int]) -> list[Seq]:
    """The lists from ``net`` down to the leaf at the end of ``path`` (the leaf left out)."""
    lists: list[Seq] = []
    node: Any = net  # a Seq on every step of the path (the path only goes through lists)
    for idx in reversed(path):
        lists.append(node)
        node = node.children[idx]
    return lists


def complete(net: Net | None, top: Top, task: Leaf) -> tuple[Net | None, Top]:
    """Remove a finished task: (new network, new top tasks).

    One walk finds the task; what it releases is then read off the path exactly as SHOP's
    ``find-next-main-list`` computes it, and the path is rebuilt without the task."""
    path = _path(net, task.k) if net is not None else None
    if net is None or path is None:
        return net, _without(top, task)
    nodes = _lists_on(net, path)  # the lists above the leaf
    indexes = path[::-1]  # indexes[d] is the child index taken at nodes[d]
    released: list[Leaf] = []
    go_next = True
    for d in range(len(indexes) - 1, -1, -1):
        parent = nodes[d]
        n = len(parent.children)
        if not go_next:
            break
        if parent.ordered:
            if n > 1:
                released = top_tasks(parent.children[1])
                go_next = False
        else:
            go_next = n <= 1
    new: Net | None = None
    for d in range(len(indexes) - 1, -1, -1):
        parent = nodes[d]
        i = indexes[d]
        children = parent.children
        if new is None:
            new = seq(parent.ordered, children[:i] + children[i + 1 :])
        else:
            new = Seq(parent.ordered, children[:i] + (new,) + children[i + 1 :])
    return new, _without(top, task) + tuple(released)


def reduce(net: Net | None, top: Top, task: Leaf, reduction: Net) -> tuple[Net | None, Top]:
    """Replace ``task`` by ``reduction`` (a non-empty Seq or Leaf): (new network, new top tasks)."""
    path = _path(net, task.k) if net is not None else None
    new_top = _without(top, task) + tuple(top_tasks(reduction))
    if net is None or path is None:
        return net, new_top
    nodes = _lists_on(net, path)
    indexes = path[::-1]
    new = reduction
    for d in range(len(indexes) - 1, -1, -1):
        parent = nodes[d]
        i = indexes[d]
        children = parent.children
        new = Seq(parent.ordered, children[:i] + (new,) + children[i + 1 :])
    return new, new_top


def _without(top: Top, task: Leaf) -> Top:
    tk = task.k
    for i, t in enumerate(top):
        if t.k == tk:
            return top[:i] + top[i + 1 :]
    return top


def _already_immediate(red: Net) -> bool:
    if isinstance(red, Leaf):
        return red.immediate
    if not red.children:
        return False
    if red.ordered:
        return _already_immediate(red.children[0])
    return any(_already_immediate(c) for c in red.children)


def force_immediate(red: Net) -> list[Net]:
    """SHOP's ``force-immediate-reduction``: alternatives of ``red`` with a first task made
    immediate (one alternative per possible first task of an unordered list)."""
    if _already_immediate(red):
        return [red]
    if isinstance(red, Leaf):
        return [red.as_immediate()]
    children = red.children
    if not children:
        return []
    if red.ordered:
        return [Seq(True, (f,) + children[1:]) for f in force_immediate(children[0])]
    out: list[Net] = []
    for i, c in enumerate(children):
        for f in force_immediate(c):
            out.append(Seq(False, children[:i] + (f,) + children[i + 1 :]))
    return out


def leaves(net: Net | None) -> Iterator[Leaf]:
    if net is None:
        return
    if type(net) is Leaf:
        yield net
    else:
        for c in net.children:
            yield from leaves(c)


def resolve(term: Term, bindings: dict[Var, Term]) -> Term:
    """``term`` with task variables bound by earlier operators replaced by their values."""
    if isinstance(term, Var):
        seen = 0
        while isinstance(term, Var) and term in bindings and seen < 1000:
            term = bindings[term]
            seen += 1
        return term if not isinstance(term, tuple) else resolve(term, bindings)
    if isinstance(term, tuple):
        return tuple(resolve(t, bindings) for t in term)
    return term
