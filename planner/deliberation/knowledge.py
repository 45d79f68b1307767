"""The merged knowledge of one request, with the few indexes every compiler step needs.

Instead of an OWL-RL closure (owlrl needs 30+ s for KnowRob + SRDL + a recipe), this computes only
the entailments the deliberation layer uses, and computes them the way OWL-RL's rules do:

- class subsumption is the reflexive-transitive closure of ``rdfs:subClassOf`` and
  ``owl:equivalentClass`` (rules scm-sco, scm-eqc1/2), where a class that is the intersection of a list
  is a subclass of every member (scm-int); anonymous restriction classes are nodes like any other;
- an individual is an instance of every superclass of its asserted types (cax-sco), and an instance of
  an intersection is an instance of its members (cls-int2);
- a class "has" a restriction when the restriction node is among its superclasses.

Each index is built on first use and kept, so a warm request is a dictionary lookup.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from functools import cached_property
from typing import Any

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.collection import Collection
from rdflib.namespace import OWL, RDF, RDFS
from rdflib.term import Node

from .errors import UnknownIdentifierError

KNOWROB_ORG = "http://knowrob.org/kb/"
IAS_KB = "http://ias.cs.tum.edu/kb/"


def normalize_term(term: Node) -> Node:
    """An IRI of KnowRob's ``http://knowrob.org/kb/`` generation as the same name under
    ``http://ias.cs.tum.edu/kb/`` (``knowrob.owl#``, ``srdl2-comp.owl#``, ``srdl2-cap.owl#`` ... kept)."""
    if isinstance(term, URIRef) and term.startswith(KNOWROB_ORG):
        return URIRef(IAS_KB + term[len(KNOWROB_ORG) :])
    return term


@dataclass(frozen=True)
class Restriction:
    """An ``owl:Restriction`` node read as (property, kind, filler); kind is ``some``, ``value``,
    ``all``, ``min`` or ``exactly`` (cardinalities keep the number as filler)."""

    node: Node
    on_property: Node
    kind: str
    filler: Node


_RESTRICTION_KINDS = (
    (OWL.someValuesFrom, "some"),
    (OWL.hasValue, "value"),
    (OWL.allValuesFrom, "all"),
    (OWL.minQualifiedCardinality, "min"),
    (OWL.minCardinality, "min"),
    (OWL.cardinality, "exactly"),
    (OWL.qualifiedCardinality, "exactly"),
)


class Knowledge:
    """One merged graph plus lazily built indexes. Treat it as immutable once built."""

    def __init__(self, graph: Graph, names: tuple[str, ...] = ()) -> None:
        self.graph = graph
        self.names = names

    @classmethod
    def merge(cls, graphs: Iterable[Graph], names: Iterable[str] = ()) -> Knowledge:
        """One graph of all ``graphs``; KnowRob's later namespaces (``http://knowrob.org/kb/...``) are read
        as the earlier ones (``http://ias.cs.tum.edu/kb/...``) the corpus and the fixtures use, so files of
        both generations combine (see :func:`normalize_term`)."""
        merged = Graph()
        for g in graphs:
            for s, p, o in g:
                merged.add((normalize_term(s), normalize_term(p), normalize_term(o)))
        return cls(merged, tuple(names))

    # -- lists -----------------------------------------------------------------------------------
    def rdf_list(self, head: Node | None) -> list[Node]:
        """The members of an RDF collection, in order (``rdf:parseType="Collection"`` / Turtle ``( )``)."""
        if head is None or head == RDF.nil:
            return []
        return list(Collection(self.graph, head))

    # -- subsumption -----------------------------------------------------------------------------
    @cached_property
    def _direct_supers(self) -> dict[Node, set[Node]]:
        supers: dict[Node, set[Node]] = defaultdict(set)
        g = self.graph
        for c, d in g.subject_objects(RDFS.subClassOf):
            supers[c].add(d)
        for c, d in g.subject_objects(OWL.equivalentClass):
            supers[c].add(d)
            supers[d].add(c)
        for c, lst in g.subject_objects(OWL.intersectionOf):
            for member in self.rdf_list(lst):
                supers[c].add(member)
        return supers

    @cached_property
    def _super_cache(self) -> dict[Node, frozenset[Node]]:
        return {}

    def superclasses(self, cls: Node) -> frozenset[Node]:
        """Every class (named or anonymous) that subsumes ``cls``, ``cls`` included."""
        cache = self._super_cache
        hit = cache.get(cls)
        if hit is not None:
            return hit
        seen = {cls}
        stack = [cls]
        direct = self._direct_supers
        while stack:
            for d in direct.get(stack.pop(), ()):
                if d not in seen:
                    seen.add(d)
                    stack.append(d)
        result = frozenset(seen)
        cache[cls] = result
        return result

    def is_subclass(self, cls: Node, of: Node) -> bool:
        return of in self.superclasses(cls)

    @cached_property
    def _direct_subs(self) -> dict[Node, set[Node]]:
        subs: dict[Node, set[Node]] = defaultdict(set)
        for c, ds in self._direct_supers.items():
            for d in ds:
                subs[d].add(c)
        return subs

    def subclasses(self, cls: Node) -> frozenset[Node]:
        """Every class subsumed by ``cls``, ``cls`` included."""
        seen = {cls}
        stack = [cls]
        while stack:
            for d in self._direct_subs.get(stack.pop(), ()):
                if d not in seen:
                    seen.add(d)
                    stack.append(d)
        return frozenset(seen)

    # -- restrictions ----------------------------------------------------------------------------
    @cached_property
    def _restrictions(self) -> dict[Node, Restriction]:
        found = {}
        g = self.graph
        for node in g.subjects(OWL.onProperty, None):
            prop = g.value(node, OWL.onProperty)
            if prop is None:
                continue
            for pred, kind in _RESTRICTION_KINDS:
                filler = g.value(node, pred)
                if filler is not None:
                    on_class = g.value(node, OWL.onClass)
                    if kind in ("min", "exactly") and on_class is not None:
                        filler = on_class
                    found[node] = Restriction(node, prop, kind, filler)
                    break
        return found

    def restrictions(self, cls: Node, on_property: Node | None = None, kind: str | None = None) -> list[Restriction]:
        """Restrictions that hold for every instance of ``cls`` (its own and inherited ones),
        in a stable order."""
        out = []
        table = self._restrictions
        for node in self.superclasses(cls):
            r = table.get(node)
            if r is None:
                continue
            if on_property is not None and r.on_property != on_property:
                continue
            if kind is not None and r.kind != kind:
                continue
            out.append(r)
        out.sort(key=lambda r: (str(r.on_property), r.kind, str(r.filler)))
        return out

    def all_restrictions(self) -> list[Restriction]:
        """Every restriction node of the knowledge."""
        return list(self._restrictions.values())

    def direct_subclasses(self, cls: Node) -> frozenset[Node]:
        return frozenset(self._direct_subs.get(cls, ()))

    def asserted_types(self, individual: Node) -> frozenset[Node]:
        return frozenset(self._asserted_types.get(individual, ()))

    def own_restrictions(self, cls: Node, on_property: Node | None = None) -> list[Restriction]:
        """Restrictions stated on ``cls`` itself (directly or inside its intersection superclasses),
        not inherited from named superclasses: a recipe's own sub-actions."""
        out = []
        table = self._restrictions
        stack = [cls]
        seen = {cls}
        while stack:
            node = stack.pop()
            for d in self._direct_supers.get(node, ()):
                if d in seen:
                    continue
                seen.add(d)
                if d in table:
                    r = table[d]
                    if on_property is None or r.on_property == on_property:
                        out.append(r)
                elif isinstance(d, BNode):  # an anonymous intersection: look inside
                    stack.append(d)
        out.sort(key=lambda r: (str(r.on_property), r.kind, str(r.filler)))
        return out

    # -- individuals -----------------------------------------------------------------------------
    @cached_property
    def _asserted_types(self) -> dict[Node, set[Node]]:
        types: dict[Node, set[Node]] = defaultdict(set)
        for s, o in self.graph.subject_objects(RDF.type):
            types[s].add(o)
        return types

    def types(self, individual: Node) -> frozenset[Node]:
        """Asserted and entailed classes of an individual (cax-sco, cls-int2)."""
        out: set[Node] = set()
        for t in self._asserted_types.get(individual, ()):
            out |= self.superclasses(t)
        return frozenset(out)

    def is_instance(self, individual: Node, cls: Node) -> bool:
        return cls in self.types(individual)

    def instances(self, cls: Node) -> list[Node]:
        """Individuals that are instances of ``cls``, sorted by IRI for stable output."""
        subs = self.subclasses(cls)
        found = {s for s, ts in self._asserted_types.items() if ts & subs}
        return sorted(found, key=str)

    def exists(self, iri: Node) -> bool:
        return (iri, None, None) in self.graph or (None, None, iri) in self.graph

    def require(self, iri: Node, what: str) -> Node:
        if not self.exists(iri):
            shown = ", ".join(self.names[:6]) + (" ..." if len(self.names) > 6 else "")
            raise UnknownIdentifierError(
                f"{what} {iri} is not described in the knowledge given ({shown or 'no documents'}); "
                f"check the IRI (a typo in the namespace is common) or add the document that defines it"
            )
        return iri

    def literal(self, s: Node, p: Node, default: Any = None) -> Any:
        """The Python value of the literal ``s p ?``, or ``default`` when there is none."""
        v = self.graph.value(s, p)
        if isinstance(v, Literal):
            return v.toPython()
        return default
