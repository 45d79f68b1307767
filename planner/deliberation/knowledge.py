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
from dataclasses import dataclass
from functools import cached_property

from rdflib import BNode, Graph, Literal, URIRef
from rdflib.collection import Collection
from rdflib.namespace import OWL, RDF, RDFS

from .errors import UnknownIdentifierError


@dataclass(frozen=True)
class Restriction:
    """An ``owl:Restriction`` node read as (property, kind, filler); kind is ``some``, ``value``,
    ``all``, ``min`` or ``exactly`` (cardinalities keep the number as filler)."""

    node: object
    on_property: URIRef
    kind: str
    filler: object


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

    def __init__(self, graph: Graph, names: tuple[str, ...] = ()):
        self.graph = graph
        self.names = names

    @classmethod
    def merge(cls, graphs, names=()) -> Knowledge:
        merged = Graph()
        for g in graphs:
            for triple in g:
                merged.add(triple)
        return cls(merged, tuple(names))

    # -- lists -----------------------------------------------------------------------------------
    def rdf_list(self, head) -> list:
        """The members of an RDF collection, in order (``rdf:parseType="Collection"`` / Turtle ``( )``)."""
        if head is None or head == RDF.nil:
            return []
        return list(Collection(self.graph, head))

    # -- subsumption -----------------------------------------------------------------------------
    @cached_property
    def _direct_supers(self) -> dict:
        supers: dict = defaultdict(set)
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
    def _super_cache(self) -> dict:
        return {}

    def superclasses(self, cls) -> frozenset:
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

    def is_subclass(self, cls, of) -> bool:
        return of in self.superclasses(cls)

    @cached_property
    def _direct_subs(self) -> dict:
        subs: dict = defaultdict(set)
        for c, ds in self._direct_supers.items():
            for d in ds:
                subs[d].add(c)
        return subs

    def subclasses(self, cls) -> frozenset:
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
    def _restrictions(self) -> dict:
        found = {}
        g = self.graph
        for node in g.subjects(OWL.onProperty, None):
            prop = g.value(node, OWL.onProperty)
            for pred, kind in _RESTRICTION_KINDS:
                filler = g.value(node, pred)
                if filler is not None:
                    if kind in ("min", "exactly") and g.value(node, OWL.onClass) is not None:
                        filler = g.value(node, OWL.onClass)
                    found[node] = Restriction(node, prop, kind, filler)
                    break
        return found

    def restrictions(self, cls, on_property=None, kind=None) -> list[Restriction]:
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

    def direct_subclasses(self, cls) -> frozenset:
        return frozenset(self._direct_subs.get(cls, ()))

    def asserted_types(self, individual) -> frozenset:
        return frozenset(self._asserted_types.get(individual, ()))

    def own_restrictions(self, cls, on_property=None) -> list[Restriction]:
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
    def _asserted_types(self) -> dict:
        types: dict = defaultdict(set)
        for s, o in self.graph.subject_objects(RDF.type):
            types[s].add(o)
        return types

    def types(self, individual) -> frozenset:
        """Asserted and entailed classes of an individual (cax-sco, cls-int2)."""
        out = set()
        for t in self._asserted_types.get(individual, ()):
            out |= self.superclasses(t)
        return frozenset(out)

    def is_instance(self, individual, cls) -> bool:
        return cls in self.types(individual)

    def instances(self, cls) -> list:
        """Individuals that are instances of ``cls``, sorted by IRI for stable output."""
        subs = self.subclasses(cls)
        found = {s for s, ts in self._asserted_types.items() if ts & subs}
        return sorted(found, key=str)

    def exists(self, iri) -> bool:
        return (iri, None, None) in self.graph or (None, None, iri) in self.graph

    def require(self, iri, what: str):
        if not self.exists(iri):
            shown = ", ".join(self.names[:6]) + (" ..." if len(self.names) > 6 else "")
            raise UnknownIdentifierError(
                f"{what} {iri} is not described in the knowledge given ({shown or 'no documents'}); "
                f"check the IRI (a typo in the namespace is common) or add the document that defines it"
            )
        return iri

    def value(self, s, p, default=None):
        v = self.graph.value(s, p)
        return default if v is None else v

    def objects(self, s, p) -> list:
        return sorted(self.graph.objects(s, p), key=str)

    def subjects(self, p, o) -> list:
        return sorted(self.graph.subjects(p, o), key=str)

    def literal(self, s, p, default=None):
        v = self.graph.value(s, p)
        if isinstance(v, Literal):
            return v.toPython()
        return default
