"""Triple-level differences between two revisions of an ontology, readable by people.

Blank nodes are why a plain set difference of triples does not work: every parse gives them new
labels, so re-serialising the same ontology would "change" every restriction. Here each blank node
gets an identity from its content instead: a restriction, a class expression or an RDF list is a
tree of blank nodes, and its rendering (with full IRIs) names it. A triple together with the
blank-node tree under its object is one *statement*; two graphs are compared statement by statement.

The same trees are rendered for people in Manchester-like syntax::

    amigo:Amigo subClassOf (srdl2-cap:hasCapability some srdl2-cap:move_base)

and the triples that differ are kept as N-Triples with content-derived blank-node labels (a blank
node's content, and where it hangs when another has the same content), so a revision can store
exactly which triples it added and removed. A blank node reached from two
or more triples (not produced by OWL's RDF mapping, but easy to write in Turtle) is rendered once,
as a statement of its own, and referred to by its content-derived label, so every rendering and
diff is linear in the size of the graph. Blank-node cycles fall back to a per-node label and show as
changed, never lost.
"""

from __future__ import annotations

import difflib
import hashlib
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from difflib import Match

import rdflib
from rdflib import OWL, RDF, RDFS, BNode, Literal
from rdflib.term import Node

_READABLE_VOCABULARIES = (str(RDF), str(RDFS), str(OWL))
_LIST_OPERATORS = {OWL.intersectionOf: "and", OWL.unionOf: "or"}
_RESTRICTION_VALUES = {
    OWL.someValuesFrom: "some",
    OWL.allValuesFrom: "only",
    OWL.hasValue: "value",
}
# Canonical blank-node keys longer than this stand for themselves by their digest (keeps them linear).
_MAX_KEY_CHARS = 512
# Readable renderings of blank nodes nested deeper than this are abbreviated to "[...]".
_MAX_READABLE_DEPTH = 64
_CARDINALITIES = {
    OWL.cardinality: "exactly",
    OWL.qualifiedCardinality: "exactly",
    OWL.minCardinality: "min",
    OWL.minQualifiedCardinality: "min",
    OWL.maxCardinality: "max",
    OWL.maxQualifiedCardinality: "max",
}


@dataclass(frozen=True)
class Statement:
    """A triple plus the blank-node tree hanging from it."""

    key: str  # full-IRI rendering: the identity used for comparison
    text: str  # readable rendering
    triples: tuple[str, ...]  # the triples as N-Triples lines (content-derived blank-node labels)


@dataclass(frozen=True)
class GraphDiff:
    """What changed from one graph to another."""

    added: tuple[str, ...]  # readable statements, sorted
    removed: tuple[str, ...]
    added_ntriples: str  # the triples themselves, one N-Triples line each
    removed_ntriples: str
    added_count: int  # number of triples
    removed_count: int
    text_diff: str = ""  # unified diff of the two sources, when the caller has them
    unchanged_count: int = field(default=0)

    @property
    def is_empty(self) -> bool:
        return not self.added and not self.removed


def graph_statements(graph: rdflib.Graph) -> dict[str, list[Statement]]:
    """The statements of ``graph`` by key; a key occurs more than once when a subject has several
    structurally identical blank-node objects (e.g. a restriction stated twice)."""
    return _Renderer(graph).statements()


def graph_diff(
    old: rdflib.Graph | None,
    new: rdflib.Graph,
    *,
    old_text: str | None = None,
    new_text: str | None = None,
    old_name: str = "old",
    new_name: str = "new",
) -> GraphDiff:
    """The statements and triples ``new`` adds to and removes from ``old`` (None: an empty graph).

    When both texts are given, ``text_diff`` is their unified line diff.
    """
    before = graph_statements(old) if old is not None else {}
    after = graph_statements(new)
    added = _surplus(after, before)
    removed = _surplus(before, after)
    # the triples themselves differ as sets of lines: exact, since each graph's lines are its triples
    before_lines = _triples_of(s for group in before.values() for s in group)
    after_lines = _triples_of(s for group in after.values() for s in group)
    added_triples = after_lines - before_lines
    removed_triples = before_lines - after_lines
    text = ""
    if old_text is not None and new_text is not None:
        text = unified_text_diff(old_text, new_text, old_name=old_name, new_name=new_name)
    return GraphDiff(
        added=tuple(sorted(s.text for s in added)),
        removed=tuple(sorted(s.text for s in removed)),
        added_ntriples="".join(line + "\n" for line in sorted(added_triples)),
        removed_ntriples="".join(line + "\n" for line in sorted(removed_triples)),
        added_count=len(added_triples),
        removed_count=len(removed_triples),
        text_diff=text,
        unchanged_count=sum(min(len(group), len(before.get(key, ()))) for key, group in after.items()),
    )


def _surplus(these: dict[str, list[Statement]], those: dict[str, list[Statement]]) -> list[Statement]:
    """Occurrences in ``these`` beyond what ``those`` has of the same key."""
    extra = []
    for key, group in these.items():
        have = len(those.get(key, ()))
        if len(group) > have:
            extra.extend(group[have:])
    return extra


# Work (lines scanned) a text diff may cost: about a second. difflib is quadratic in the lines of a
# region with scattered changes (two 20,000-line revisions differing in every other line: 25 s).
TEXT_DIFF_BUDGET = 10_000_000


class TextDiffTooLarge(Exception):
    """The line diff would cost more than :data:`TEXT_DIFF_BUDGET`."""


class _BudgetedMatcher(difflib.SequenceMatcher[str]):
    def __init__(self, a: list[str], b: list[str], budget: int) -> None:
        self._budget = budget
        self._sizes = (len(a), len(b))
        super().__init__(None, a, b)

    def find_longest_match(self, alo: int = 0, ahi: int | None = None, blo: int = 0, bhi: int | None = None) -> Match:
        ahi = self._sizes[0] if ahi is None else ahi
        bhi = self._sizes[1] if bhi is None else bhi
        self._budget -= (ahi - alo) + (bhi - blo) + 1
        if self._budget < 0:
            raise TextDiffTooLarge
        return super().find_longest_match(alo, ahi, blo, bhi)


def _unified_range(start: int, stop: int) -> str:
    """A hunk's line range as ``diff -u`` writes it (difflib's own rule)."""
    beginning, length = start + 1, stop - start
    if length == 1:
        return f"{beginning}"
    if not length:
        beginning -= 1
    return f"{beginning},{length}"


def unified_text_diff(
    old_text: str,
    new_text: str,
    *,
    old_name: str = "old",
    new_name: str = "new",
    context: int = 3,
    budget: int | None = None,
) -> str:
    """``difflib.unified_diff`` of the two texts, or a one-line note when that would cost more than
    ``budget`` (default :data:`TEXT_DIFF_BUDGET`) -- the triple-level diff is exact either way."""
    a, b = old_text.splitlines(keepends=True), new_text.splitlines(keepends=True)
    matcher = _BudgetedMatcher(a, b, TEXT_DIFF_BUDGET if budget is None else budget)
    try:
        groups = list(matcher.get_grouped_opcodes(context))
    except TextDiffTooLarge:
        return (
            f"--- {old_name}\n+++ {new_name}\n"
            f"(no text diff: {len(a):,} and {len(b):,} lines with changes scattered throughout are too "
            "many to compare line by line; the triple-level diff lists every change)\n"
        )
    if not groups:
        return ""
    lines = [f"--- {old_name}\n", f"+++ {new_name}\n"]
    for group in groups:
        first, last = group[0], group[-1]
        lines.append(f"@@ -{_unified_range(first[1], last[2])} +{_unified_range(first[3], last[4])} @@\n")
        for tag, i1, i2, j1, j2 in group:
            if tag == "equal":
                lines.extend(" " + line for line in a[i1:i2])
                continue
            if tag in ("replace", "delete"):
                lines.extend("-" + line for line in a[i1:i2])
            if tag in ("replace", "insert"):
                lines.extend("+" + line for line in b[j1:j2])
    return "".join(lines)


def _triples_of(statements: Iterable[Statement]) -> set[str]:
    return {line for s in statements for line in s.triples}


class _Prefixes:
    """Prefixed names for IRIs in time linear in the IRI, however many prefixes a document binds.

    The longest bound namespace that is a proper prefix of the IRI wins. Namespaces ending in
    ``#``, ``/`` or ``:`` (nearly all) are found by looking up the IRI cut after each of its last
    :data:`_PREFIX_CUTS` such characters; up to :data:`_MAX_ODD_PREFIXES` others are tried in turn.
    """

    def __init__(self, namespaces: Iterable[tuple[str, Node]]) -> None:
        self.by_namespace: dict[str, str] = {}
        for prefix, namespace in namespaces:
            self.by_namespace.setdefault(str(namespace), prefix)
        odd = [ns for ns in self.by_namespace if ns and ns[-1] not in "#/:"]
        self.odd = sorted(odd, key=len, reverse=True)[:_MAX_ODD_PREFIXES]

    def split(self, iri: str) -> tuple[str, str] | None:
        """(prefix, local part) for ``iri``, or None when no namespace fits."""
        best = -1
        position, cuts = len(iri) - 1, 0
        while cuts < _PREFIX_CUTS:
            position = max(iri.rfind("#", 0, position), iri.rfind("/", 0, position), iri.rfind(":", 0, position))
            if position < 0:
                break
            cuts += 1
            if iri[: position + 1] in self.by_namespace:
                best = position + 1
                break
        for namespace in self.odd:
            if len(namespace) > best and len(iri) > len(namespace) and iri.startswith(namespace):
                best = len(namespace)
                break
        if best < 0:
            return None
        return self.by_namespace[iri[:best]], iri[best:]


_PREFIX_CUTS = 16
_MAX_ODD_PREFIXES = 32


class _Renderer:
    """Renders a graph's statements twice: canonically (full IRIs) and for people (prefixed names).

    A blank node that is the object of two or more triples is *shared*: it becomes a statement of
    its own (``_:label = ...``) and every triple pointing at it shows its label instead of a copy of
    its tree. Every blank node's triples are thus carried by exactly one statement, and the output is
    linear in the graph (inlining a node reached twice doubles the text per level: 300 MB for 24
    levels; a list shared by 1000 subjects: a million list cells).
    """

    def __init__(self, graph: rdflib.Graph) -> None:
        self.graph = graph
        self.prefixes = _Prefixes(graph.namespaces())
        self._canonical: dict[BNode, str] = {}
        self._readable: dict[BNode, str] = {}
        self._labels: dict[BNode, str] = {}
        self._label_uses: dict[str, int] = {}
        self._contexts: dict[BNode, BNode | str] = {}
        self._parents: dict[BNode, tuple[BNode, Node]] = {}
        self._key_counts: Counter[str] | None = None
        self._covered: set[BNode] = set()  # blank nodes whose triples some statement carries
        self._in_degree: Counter[BNode] = Counter()
        self._blank_nodes: set[BNode] = set()
        for subject, _, value in graph:  # one pass: who points at each blank node, and all of them
            if isinstance(subject, BNode):
                self._blank_nodes.add(subject)
            if isinstance(value, BNode):
                self._in_degree[value] += 1
                self._blank_nodes.add(value)

    def _shared(self, node: Node) -> bool:
        return isinstance(node, BNode) and self._in_degree[node] > 1

    # -- statements ------------------------------------------------------------------------

    def statements(self) -> dict[str, list[Statement]]:
        graph = self.graph
        result: dict[str, list[Statement]] = {}
        for s, p, o in graph:
            if isinstance(s, BNode):
                continue
            key = f"{self._key(s)} {self._key(p)} {self._key(o)}"
            text = f"{self._name(s)} {self._name(p)} {self._name(o)}"
            result.setdefault(key, []).append(Statement(key, text, tuple(self._closure((s, p, o)))))
        for root in graph.subjects(unique=True):
            if not isinstance(root, BNode):
                continue
            degree = self._in_degree[root]
            if degree == 0:
                key = self._key(root)
                text = self._expression(root, ())
            elif degree > 1:
                key = f"shared {self._key(root)}"
                text = f"_:{self._label(root)} = {self._expression(root, ())}"
            else:
                continue
            result.setdefault(key, []).append(Statement(key, text, tuple(self._closure_of(root))))
        # Blank nodes reachable from no statement (cycles of blank nodes only): keep their triples
        # visible rather than drop them; their labels are per parse, so they always show as changed.
        for node in graph.subjects(unique=True):
            if isinstance(node, BNode) and node not in self._covered:
                key = f"cycle {self._label(node)}"
                result[key] = [
                    Statement(key, f"(blank-node cycle at _:{self._label(node)})", tuple(self._closure_of(node)))
                ]
        return result

    def _closure(self, triple: tuple[Node, Node, Node]) -> list[str]:
        s, p, o = triple
        lines = [f"{self._nt(s)} {self._nt(p)} {self._nt(o)} ."]
        if isinstance(o, BNode) and not self._shared(o):
            lines.extend(self._closure_of(o))
        return lines

    def _closure_of(self, node: BNode) -> list[str]:
        """The triples of the blank-node tree under ``node``, depth first, stopping at shared nodes
        (their own statements carry their triples). Iterative: an RDF list or a blank-node chain is
        as deep as it is long, far deeper than Python's recursion limit."""
        seen = {node}
        self._covered.add(node)
        lines: list[str] = []
        pending = [(node, iter(self.graph.predicate_objects(node)))]
        while pending:
            subject, pairs = pending[-1]
            for p, o in pairs:
                lines.append(f"{self._nt(subject)} {self._nt(p)} {self._nt(o)} .")
                if isinstance(o, BNode) and o not in seen and not self._shared(o):
                    seen.add(o)
                    self._covered.add(o)
                    pending.append((o, iter(self.graph.predicate_objects(o))))
                    break
            else:
                pending.pop()
        return lines

    # -- terms -----------------------------------------------------------------------------

    def _nt(self, term: Node) -> str:
        if isinstance(term, BNode):
            return f"_:{self._label(term)}"
        return str(term.n3())

    def _label(self, node: BNode) -> str:
        """A blank node's N-Triples label, from its content: the digest of its canonical key, and when
        another blank node has the same content, of where it hangs too (its parent's label and the
        predicate), so labels do not depend on the order a parse happens to list triples in. Nodes
        still alike after that (identical siblings, identical shared nodes) are numbered."""
        label = self._labels.get(node)
        if label is not None:
            return label
        # walk up through parents that need their own label first (iteratively: chains are deep)
        chain = [node]
        while True:
            context = self._context(chain[-1])
            if not isinstance(context, BNode):
                break
            if context in self._labels:
                break
            if context in chain:  # a cycle of alike blank nodes: no stable context exists
                self._contexts[chain[-1]] = "cycle"
                break
            chain.append(context)
        for current in reversed(chain):
            self._labels[current] = self._new_label(current)
        return self._labels[node]

    def _context(self, node: BNode) -> BNode | str:
        """What tells ``node`` apart from alike nodes: "" when its content is unique, else its parent
        (a blank node, whose label is needed first) or a text."""
        cached = self._contexts.get(node)
        if cached is not None:
            return cached
        if self._key_uses()[self._key(node)] < 2:
            context: BNode | str = ""
        elif self._in_degree[node] != 1:
            context = "shared" if self._in_degree[node] else "root"
        else:
            parent, predicate = next(iter(self.graph.subject_predicates(node)))
            if isinstance(parent, BNode):
                self._parents[node] = (parent, predicate)
                context = parent
            else:
                context = f"{parent.n3()} {predicate.n3()}"
        self._contexts[node] = context
        return context

    def _new_label(self, node: BNode) -> str:
        context = self._contexts.get(node, "")
        if isinstance(context, BNode):  # the parent, labelled first by _label
            context = f"_:{self._labels[context]} {self._parents[node][1].n3()}"
        digest = hashlib.sha256(f"{context}\n{self._key(node)}".encode()).hexdigest()[:20]
        seen = self._label_uses.get(digest, 0)
        self._label_uses[digest] = seen + 1
        return f"b{digest}" + (f"x{seen}" if seen else "")

    def _key_uses(self) -> Counter[str]:
        if self._key_counts is None:
            self._key_counts = Counter(self._key(n) for n in self._blank_nodes)
        return self._key_counts

    def _key(self, term: Node) -> str:
        if isinstance(term, BNode):
            return self._canonical_key(term)
        return str(term.n3())

    def _canonical_key(self, root: BNode) -> str:
        """The full-IRI identity of the blank-node graph under ``root``: ``[p o; ...]`` with the
        pairs sorted, a nested node standing for itself by its own key, and any key longer than
        :data:`_MAX_KEY_CHARS` replaced by its digest. Computed bottom-up without recursion and
        once per node, so the cost is linear in the graph's size even for a list of thousands of
        items (whose every cell is a tree of its own), for shared nodes, and at any depth."""
        cache = self._canonical
        if root in cache:
            return cache[root]
        graph = self.graph
        path = [root]
        on_path = {root}
        pending = [iter(graph.objects(root))]
        while path:
            for child in pending[-1]:
                if isinstance(child, BNode) and child not in cache and child not in on_path:
                    path.append(child)
                    on_path.add(child)
                    pending.append(iter(graph.objects(child)))
                    break
            else:
                node = path.pop()
                pending.pop()
                on_path.discard(node)
                parts = []
                for p, o in graph.predicate_objects(node):
                    if isinstance(o, BNode):
                        value = cache.get(o, f"(cycle {o})")  # not cached yet: o is on the path
                    else:
                        value = o.n3()
                    parts.append(f"{p.n3()} {value}")
                text = "[" + "; ".join(sorted(parts)) + "]"
                if len(text) > _MAX_KEY_CHARS:
                    text = "#" + hashlib.sha256(text.encode("utf-8")).hexdigest()
                cache[node] = text
        return cache[root]

    def _name(self, term: Node) -> str:
        if isinstance(term, BNode):
            if self._shared(term):
                return f"_:{self._label(term)}"
            return self._expression(term, ())
        if isinstance(term, Literal):
            text = str(term)
            shown = text if len(text) <= 80 else text[:77] + "..."
            shown = '"' + shown.replace("\n", " ") + '"'
            if term.language:
                return f"{shown}@{term.language}"
            if term.datatype:
                return f"{shown}^^{self._name(term.datatype)}"
            return shown
        iri = str(term)
        for vocabulary in _READABLE_VOCABULARIES:
            if iri.startswith(vocabulary) and len(iri) > len(vocabulary):
                return iri[len(vocabulary) :]
        split = self.prefixes.split(iri)
        if split is not None:
            prefix, rest = split
            return f"{prefix}:{rest}" if prefix else rest
        return f"<{iri}>"

    def _expression(self, node: BNode, stack: tuple[BNode, ...]) -> str:
        """The readable text of ``node``'s tree; a shared node below it shows as its label."""
        cached = self._readable.get(node)
        if cached is not None:
            return cached
        if node in stack:
            return "(cycle)"
        if len(stack) >= _MAX_READABLE_DEPTH:  # readable text only; identity is _canonical_key's
            return "[...]"
        stack = stack + (node,)

        def sub(value: Node) -> str:
            if isinstance(value, BNode) and not self._shared(value):
                return self._expression(value, stack)
            return self._name(value)

        graph = self.graph
        pairs = sorted(graph.predicate_objects(node), key=lambda po: (str(po[0]), str(po[1])))
        predicates = {p for p, _ in pairs}
        text = None
        if RDF.first in predicates and predicates <= {RDF.first, RDF.rest, RDF.type}:
            items = self._list_items(node, inline=False)
            if items is not None:
                text = "(" + " ".join(sub(i) for i in items) + ")"
        if text is None:
            text = self._owl_expression(node, predicates, sub)
        if text is None:
            text = "[" + "; ".join(f"{self._name(p)} {sub(o)}" for p, o in pairs) + "]"
        self._readable[node] = text
        return text

    def _list_items(self, head: Node, *, inline: bool = True) -> list[Node] | None:
        """The items of the RDF list at ``head``, or None when it is not a plain list of blank
        cells owned by it (a shared cell is rendered by its own statement, so it ends no list here)."""
        items: list[Node] = []
        seen: set[Node] = set()
        node = head
        while node != RDF.nil:
            if node in seen or not isinstance(node, BNode):
                return None
            if self._shared(node) and (inline or node != head):
                return None
            seen.add(node)
            first = self.graph.value(node, RDF.first)
            rest = self.graph.value(node, RDF.rest)
            if first is None or rest is None:
                return None
            items.append(first)
            node = rest
        return items

    def _owl_expression(self, node: BNode, predicates: set[Node], sub: Callable[[Node], str]) -> str | None:
        """Manchester-like text for the class expressions KnowRob and SRDL files use."""
        graph = self.graph
        if OWL.onProperty in predicates:
            on_property = graph.value(node, OWL.onProperty)
            assert on_property is not None
            prop = sub(on_property)
            for predicate, word in _RESTRICTION_VALUES.items():
                value = graph.value(node, predicate)
                if value is not None:
                    return f"({prop} {word} {sub(value)})"
            for predicate, word in _CARDINALITIES.items():
                value = graph.value(node, predicate)
                if value is not None:
                    filler = graph.value(node, OWL.onClass) or graph.value(node, OWL.onDataRange)
                    return f"({prop} {word} {value}" + (f" {sub(filler)}" if filler is not None else "") + ")"
            return None
        for predicate, word in _LIST_OPERATORS.items():
            value = graph.value(node, predicate)
            if value is not None:
                items = self._list_items(value)
                if items is not None:
                    return "(" + f" {word} ".join(sub(i) for i in items) + ")"
        value = graph.value(node, OWL.complementOf)
        if value is not None:
            return f"(not {sub(value)})"
        value = graph.value(node, OWL.oneOf)
        if value is not None:
            items = self._list_items(value)
            if items is not None:
                return "{" + ", ".join(sub(i) for i in items) + "}"
        return None
