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

from .terms import Var, is_ground


class Leaf:
    """One task occurrence; ``k`` is its value (name, arguments, immediate flag)."""

    __slots__ = ("name", "args", "immediate", "primitive", "ground", "k")

    def __init__(self, name: str, args: tuple, immediate: bool = False, ground: bool | None = None):
        self.name = name
        self.args = args
        self.immediate = immediate
        self.primitive = name.startswith("!")
        self.ground = is_ground(args) if ground is None else ground
        self.k = (name, args, immediate)

    def as_immediate(self) -> Leaf:
        return Leaf(self.name, self.args, True, self.ground)

    def key(self):
        return self.k

    def __repr__(self):
        from .terms import format_term

        body = format_term((self.name,) + tuple(self.args))
        return f"(:immediate {body[1:]}" if self.immediate else body


class Seq:
    __slots__ = ("ordered", "children", "_tk")

    def __init__(self, ordered: bool, children: tuple):
        self.ordered = ordered
        self.children = children
        self._tk = None  # keys of the top tasks below, computed on demand (the Seq is immutable)

    def key(self):
        return (self.ordered, tuple(c.key() for c in self.children))

    def __repr__(self):
        return "(" + (":ordered " if self.ordered else ":unordered ") + " ".join(map(repr, self.children)) + ")"


def seq(ordered: bool, children: tuple):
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


def top_tasks(net) -> list:
    """SHOP's ``get-top-tasks``: the tasks with no predecessor, in tree order."""
    if net is None:
        return []
    if isinstance(net, Leaf):
        return [net]
    if net.ordered:
        return top_tasks(net.children[0]) if net.children else []
    out = []
    for c in net.children:
        out.extend(top_tasks(c))
    return out


def _find_next(task, net):
    """SHOP's ``find-next-main-list``: the tasks that become top tasks once ``task`` is done.

    Returns (released, found, go_next); ``go_next`` means the enclosing list must release its next
    element because ``task`` was the last thing left in this one."""
    if isinstance(net, Leaf):
        return [], False, True
    children = net.children
    tk = task.k
    if not net.ordered:
        for sub in children:
            if sub.__class__ is Leaf and sub.k == tk:
                return [], True, len(children) <= 1
            answer, found, go_next = _find_next(task, sub)
            if found:
                return answer, True, go_next and len(children) <= 1
        return [], False, True
    if not children:
        return [], False, True
    first = children[0]
    if first.__class__ is Leaf and first.k == tk:
        if len(children) <= 1:
            return [], True, True
        return top_tasks(children[1]), True, False
    answer, found, go_next = _find_next(task, first)
    if found:
        if go_next:
            if len(children) <= 1:
                return answer, True, True
            return top_tasks(children[1]), True, False
        return answer, True, False
    return [], False, False


def _delete(net, task):
    """The network without ``task``; lists that become empty disappear (None if nothing is left)."""
    if net.__class__ is Leaf:
        return (None, True) if net.k == task.k else (net, False)
    children = net.children
    if net.ordered:
        if not children:
            return None, False
        new_first, found = _delete(children[0], task)
        if not found:
            return net, False
        rest = children[1:]
        new_children = ((new_first,) + rest) if new_first is not None else rest
        return seq(True, new_children), True
    for i, sub in enumerate(children):
        new_sub, found = _delete(sub, task)
        if found:
            if new_sub is None:
                new_children = children[:i] + children[i + 1 :]
            else:
                new_children = children[:i] + (new_sub,) + children[i + 1 :]
            return seq(False, new_children), True
    return net, False


def _replace(net, task, reduction):
    if net.__class__ is Leaf:
        return (reduction, True) if net.k == task.k else (net, False)
    children = net.children
    if net.ordered:
        if not children:
            return net, False
        new_first, found = _replace(children[0], task, reduction)
        if not found:
            return net, False
        return Seq(True, (new_first,) + children[1:]), True
    for i, sub in enumerate(children):
        new_sub, found = _replace(sub, task, reduction)
        if found:
            return Seq(False, children[:i] + (new_sub,) + children[i + 1 :]), True
    return net, False


def _top_keys(net) -> frozenset:
    """The values of the tasks SHOP's search order can reach in ``net`` (its top tasks)."""
    if net.__class__ is Leaf:
        return frozenset((net.k,))
    cached = net._tk
    if cached is None:
        if net.ordered:
            cached = _top_keys(net.children[0])
        else:
            keys = set()
            for c in net.children:
                if c.__class__ is Leaf:
                    keys.add(c.k)
                else:
                    keys |= c._tk if c._tk is not None else _top_keys(c)
            cached = frozenset(keys)
        net._tk = cached
    return cached


def _path(net, tk):
    """Child indexes from ``net`` down to the first leaf equal to ``tk``, in SHOP's search order
    (every child of an unordered list, only the first of an ordered one), reversed; or None."""
    if net.__class__ is Leaf:
        return [] if net.k == tk else None
    children = net.children
    if net.ordered:
        first = children[0]
        if first.__class__ is Leaf:
            return [0] if first.k == tk else None
        p = _path(first, tk)
        if p is not None:
            p.append(0)
        return p
    for i, sub in enumerate(children):
        if sub.__class__ is Leaf:
            if sub.k == tk:
                return [i]
        else:
            keys = sub._tk
            if keys is None:
                keys = _top_keys(sub)
            if tk in keys:
                p = _path(sub, tk)
                p.append(i)
                return p
    return None


def _nodes_on(net, path):
    nodes = [net]
    for idx in reversed(path):
        nodes.append(nodes[-1].children[idx])
    return nodes


def complete(net, top: tuple, task):
    """Remove a finished task: (new network, new top tasks).

    One walk finds the task; what it releases is then read off the path exactly as SHOP's
    ``find-next-main-list`` computes it, and the path is rebuilt without the task."""
    path = _path(net, task.k)
    if path is None:
        return net, _without(top, task)
    nodes = _nodes_on(net, path)  # nodes[-1] is the leaf
    indexes = path[::-1]  # indexes[d] is the child index taken at nodes[d]
    released: list = []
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
    new = None
    for d in range(len(indexes) - 1, -1, -1):
        parent = nodes[d]
        i = indexes[d]
        children = parent.children
        if new is None:
            new = seq(parent.ordered, children[:i] + children[i + 1 :])
        else:
            new = Seq(parent.ordered, children[:i] + (new,) + children[i + 1 :])
    return new, _without(top, task) + tuple(released)


def reduce(net, top: tuple, task, reduction):
    """Replace ``task`` by ``reduction`` (a non-empty Seq or Leaf): (new network, new top tasks)."""
    path = _path(net, task.k)
    new_top = _without(top, task) + tuple(top_tasks(reduction))
    if path is None:
        return net, new_top
    nodes = _nodes_on(net, path)
    indexes = path[::-1]
    new = reduction
    for d in range(len(indexes) - 1, -1, -1):
        parent = nodes[d]
        i = indexes[d]
        children = parent.children
        new = Seq(parent.ordered, children[:i] + (new,) + children[i + 1 :])
    return new, new_top


def _without(top: tuple, task) -> tuple:
    tk = task.k
    for i, t in enumerate(top):
        if t.k == tk:
            return top[:i] + top[i + 1 :]
    return top


def _already_immediate(red) -> bool:
    if isinstance(red, Leaf):
        return red.immediate
    if not red.children:
        return False
    if red.ordered:
        return _already_immediate(red.children[0])
    return any(_already_immediate(c) for c in red.children)


def force_immediate(red) -> list:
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
    out = []
    for i, c in enumerate(children):
        for f in force_immediate(c):
            out.append(Seq(False, children[:i] + (f,) + children[i + 1 :]))
    return out


def leaves(net):
    if net is None:
        return
    if isinstance(net, Leaf):
        yield net
    else:
        for c in net.children:
            yield from leaves(c)


def resolve(term, bindings: dict):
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
