"""Triple-level differences between two revisions of an ontology, readable by people.

Blank nodes are why a plain set difference of triples does not work: every parse gives them new
labels, so re-serialising the same ontology would "change" every restriction. Here each blank node
gets an identity from its content instead: a restriction, a class expression or an RDF list is a
tree of blank nodes, and its rendering (with full IRIs) names it. A triple together with the
blank-node tree under its object is one *statement*; two graphs are compared statement by statement.

The same trees are rendered for people in Manchester-like syntax::

    amigo:Amigo subClassOf (srdl2-cap:hasCapability some srdl2-cap:move_base)

and the triples of changed statements are kept as N-Triples with content-derived blank-node labels,
so a revision can store exactly which triples it added and removed. Blank-node cycles (not
produced by OWL's RDF mapping) fall back to a per-node label and show as changed, never lost.
"""

from __future__ import annotations

import difflib
import hashlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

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
    added_triples = _triples_of(added, exclude=_triples_of(s for group in before.values() for s in group))
    removed_triples = _triples_of(removed, exclude=_triples_of(s for group in after.values() for s in group))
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


class _BudgetedMatcher(difflib.SequenceMatcher):
    def __init__(self, a: list[str], b: list[str], budget: int) -> None:
        self._budget = budget
        super().__init__(None, a, b)

    def find_longest_match(self, alo=0, ahi=None, blo=0, bhi=None):
        ahi = len(self.a) if ahi is None else ahi
        bhi = len(self.b) if bhi is None else bhi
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


def _triples_of(statements: Iterable[Statement], exclude: set[str] | None = None) -> set[str]:
    lines = {line for s in statements for line in s.triples}
    return lines - exclude if exclude else lines


class _Renderer:
    """Renders a graph's statements twice: canonically (full IRIs) and for people (prefixed names)."""

    def __init__(self, graph: rdflib.Graph) -> None:
        self.graph = graph
        self.prefixes = sorted(((str(ns), prefix) for prefix, ns in graph.namespaces()), key=lambda item: -len(item[0]))
        self._canonical: dict[BNode, str] = {}
        self._readable: dict[BNode, str] = {}
        self._labels: dict[BNode, str] = {}
        self._label_uses: dict[str, int] = {}
        self._covered: set[BNode] = set()  # blank nodes whose triples some statement carries

    # -- statements ------------------------------------------------------------------------

    def statements(self) -> dict[str, list[Statement]]:
        graph = self.graph
        result: dict[str, list[Statement]] = {}
        referenced = {o for o in graph.objects() if isinstance(o, BNode)}
        for s, p, o in graph:
            if isinstance(s, BNode):
                continue
            key = f"{self._key(s)} {self._key(p)} {self._key(o)}"
            text = f"{self._name(s)} {self._name(p)} {self._name(o)}"
            result.setdefault(key, []).append(Statement(key, text, tuple(self._closure((s, p, o)))))
        for root in graph.subjects(unique=True):
            if isinstance(root, BNode) and root not in referenced:
                key = self._key(root)
                result.setdefault(key, []).append(Statement(key, self._name(root), tuple(self._closure_of(root))))
        # Blank nodes reachable from no statement (cycles of blank nodes only): keep their triples
        # visible rather than drop them; their labels are per parse, so they always show as changed.
        for node in graph.subjects(unique=True):
            if isinstance(node, BNode) and node not in self._covered:
                key = f"cycle {self._label(node)}"
                result[key] = [
                    Statement(key, f"(blank-node cycle at _:{self._label(node)})", tuple(self._closure_of(node)))
                ]
        return result

    def _closure(self, triple) -> list[str]:
        s, p, o = triple
        lines = [f"{self._nt(s)} {self._nt(p)} {self._nt(o)} ."]
        if isinstance(o, BNode):
            lines.extend(self._closure_of(o))
        return lines

    def _closure_of(self, node: BNode) -> list[str]:
        """The triples of the blank-node tree under ``node``, depth first. Iterative: an RDF list
        or a blank-node chain is as deep as it is long, far deeper than Python's recursion limit."""
        seen = {node}
        self._covered.add(node)
        lines: list[str] = []
        pending = [(node, iter(self.graph.predicate_objects(node)))]
        while pending:
            subject, pairs = pending[-1]
            for p, o in pairs:
                lines.append(f"{self._nt(subject)} {self._nt(p)} {self._nt(o)} .")
                if isinstance(o, BNode) and o not in seen:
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
        return term.n3()

    def _label(self, node: BNode) -> str:
        label = self._labels.get(node)
        if label is None:
            digest = hashlib.sha256(self._key(node).encode("utf-8")).hexdigest()[:20]
            # structurally identical blank nodes stay distinct triples: number the repeats
            seen = self._label_uses.get(digest, 0)
            self._label_uses[digest] = seen + 1
            label = self._labels[node] = f"b{digest}" + (f"x{seen}" if seen else "")
        return label

    def _key(self, term: Node) -> str:
        if isinstance(term, BNode):
            return self._canonical_key(term)
        return term.n3()

    def _canonical_key(self, root: BNode) -> str:
        """The full-IRI identity of the blank-node tree under ``root``: ``[p o; ...]`` with the
        pairs sorted, a nested tree standing for itself by its own key, and any key longer than
        :data:`_MAX_KEY_CHARS` replaced by its digest. Computed bottom-up without recursion, so
        the cost is linear in the tree's size even for a list of thousands of items (whose every
        cell is a tree of its own) and no depth exhausts the stack."""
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
            return self._expression(term, self._readable, self._name, canonical=False, stack=())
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
        for namespace, prefix in self.prefixes:
            if iri.startswith(namespace) and len(iri) > len(namespace):
                return f"{prefix}:{iri[len(namespace) :]}" if prefix else iri[len(namespace) :]
        return f"<{iri}>"

    def _expression(
        self,
        node: BNode,
        cache: dict[BNode, str],
        term: Callable[[Node], str],
        *,
        canonical: bool,
        stack: tuple[BNode, ...],
    ) -> str:
        cached = cache.get(node)
        if cached is not None:
            return cached
        if node in stack:
            return "(cycle)" if not canonical else f"(cycle {node})"
        if len(stack) >= _MAX_READABLE_DEPTH:  # readable text only; identity is _canonical_key's
            return "[...]"
        stack = stack + (node,)

        def sub(value: Node) -> str:
            if isinstance(value, BNode):
                return self._expression(value, cache, term, canonical=canonical, stack=stack)
            return term(value)

        graph = self.graph
        pairs = sorted(graph.predicate_objects(node), key=lambda po: (str(po[0]), str(po[1])))
        predicates = {p for p, _ in pairs}
        text = None
        if RDF.first in predicates and predicates <= {RDF.first, RDF.rest, RDF.type}:
            items = self._list_items(node)
            if items is not None:
                text = "(" + " ".join(sub(i) for i in items) + ")"
        if text is None and not canonical:
            text = self._owl_expression(node, predicates, sub)
        if text is None:
            text = "[" + "; ".join(f"{term(p)} {sub(o)}" for p, o in pairs) + "]"
        cache[node] = text
        return text

    def _list_items(self, node: BNode) -> list[Node] | None:
        items, seen = [], set()
        while node != RDF.nil:
            if node in seen or not isinstance(node, BNode):
                return None
            seen.add(node)
            first = self.graph.value(node, RDF.first)
            rest = self.graph.value(node, RDF.rest)
            if first is None or rest is None:
                return None
            items.append(first)
            node = rest
        return items

    def _owl_expression(self, node: BNode, predicates: set, sub: Callable[[Node], str]) -> str | None:
        """Manchester-like text for the class expressions KnowRob and SRDL files use."""
        graph = self.graph
        if OWL.onProperty in predicates:
            prop = sub(graph.value(node, OWL.onProperty))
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
