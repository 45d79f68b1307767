"""What an ontology document says about itself: its IRI, what it imports, and the classes,
individuals and properties it defines, with their rdfs:labels.

"Defines" is narrower than "mentions": KnowRob files restate imported classes as bare
``<owl:Class rdf:about="&knowrob;Place"/>`` inside restrictions, which rdflib turns into a type
triple. An entity counts as defined here when its IRI is in the document's own namespace or the
document says something about it besides its type. This is what search and the summary page show.
"""

from __future__ import annotations

from dataclasses import dataclass

import rdflib
from rdflib import OWL, RDF, RDFS, BNode, Literal, URIRef
from rdflib.term import Node

from .names import local_name

CLASS_TYPES = frozenset({OWL.Class, RDFS.Class})
PROPERTY_TYPES = frozenset(
    {
        RDF.Property,
        OWL.ObjectProperty,
        OWL.DatatypeProperty,
        OWL.AnnotationProperty,
        OWL.OntologyProperty,
        OWL.TransitiveProperty,
        OWL.SymmetricProperty,
        OWL.AsymmetricProperty,
        OWL.FunctionalProperty,
        OWL.InverseFunctionalProperty,
        OWL.ReflexiveProperty,
        OWL.IrreflexiveProperty,
    }
)
# Types that make a node part of the ontology's machinery rather than an individual.
_STRUCTURAL_TYPES = (
    CLASS_TYPES
    | PROPERTY_TYPES
    | frozenset(
        {
            OWL.Ontology,
            OWL.Restriction,
            OWL.AllDisjointClasses,
            OWL.AllDifferent,
            OWL.AllDisjointProperties,
            OWL.Axiom,
            OWL.Annotation,
            RDF.List,
            RDF.Statement,
            OWL.DataRange,
            RDFS.Datatype,
            OWL.NegativePropertyAssertion,
        }
    )
)

ENTITY_KINDS = ("class", "individual", "property")
_PRIORITY = {"class": 0, "property": 1, "individual": 2}


@dataclass(frozen=True)
class Entity:
    """One named thing a document defines."""

    iri: str
    kind: str  # one of ENTITY_KINDS
    label: str = ""

    @property
    def local_name(self) -> str:
        return local_name(self.iri)


@dataclass(frozen=True)
class OntologySummary:
    ontology_iri: str
    imports: tuple[str, ...]
    classes: tuple[Entity, ...]
    individuals: tuple[Entity, ...]
    properties: tuple[Entity, ...]
    triple_count: int

    @property
    def entities(self) -> tuple[Entity, ...]:
        return self.classes + self.individuals + self.properties

    @property
    def labels(self) -> tuple[tuple[str, str], ...]:
        """(iri, label) for every defined entity that has an rdfs:label."""
        return tuple((e.iri, e.label) for e in self.entities if e.label)


def ontology_iri(graph: rdflib.Graph) -> str:
    """The IRI of the document's owl:Ontology (the one with imports first when there are several)."""
    candidates = sorted(
        {s for s in graph.subjects(RDF.type, OWL.Ontology) if isinstance(s, URIRef)},
        key=lambda s: (graph.value(s, OWL.imports) is None, str(s)),
    )
    return str(candidates[0]) if candidates else ""


def summarize(graph: rdflib.Graph) -> OntologySummary:
    """Summarise ``graph``; deterministic (entities sorted by IRI)."""
    iri = ontology_iri(graph)
    namespace = iri.rstrip("#/")
    imports = tuple(sorted({str(o) for s, o in graph.subject_objects(OWL.imports) if isinstance(o, URIRef)}))

    def defined_here(node: URIRef) -> bool:
        if namespace and str(node).startswith(namespace):
            return True
        return any(p != RDF.type for p in graph.predicates(node))

    kinds: dict[URIRef, str] = {}
    for subject, type_ in graph.subject_objects(RDF.type):
        if not isinstance(subject, URIRef) or str(subject) == iri:
            continue
        if type_ in PROPERTY_TYPES:
            kind = "property"
        elif type_ in CLASS_TYPES:
            kind = "class"
        elif type_ == OWL.NamedIndividual or (type_ not in _STRUCTURAL_TYPES and not isinstance(type_, BNode)):
            kind = "individual"
        else:
            continue
        previous = kinds.get(subject)
        # a punned node (typed as a class and as an individual) shows as a class
        if previous is None or _PRIORITY[kind] < _PRIORITY[previous]:
            kinds[subject] = kind

    def label(node: URIRef) -> str:
        def preference(text: Node) -> tuple[bool, str]:  # English or untagged first, then alphabetical
            language = text.language if isinstance(text, Literal) else None
            return language not in (None, "en"), str(text)

        labels = sorted(graph.objects(node, RDFS.label), key=preference)
        return str(labels[0]) if labels else ""

    entities = sorted(
        (Entity(str(node), kind, label(node)) for node, kind in kinds.items() if defined_here(node)),
        key=lambda e: e.iri,
    )
    return OntologySummary(
        ontology_iri=iri,
        imports=imports,
        classes=tuple(e for e in entities if e.kind == "class"),
        individuals=tuple(e for e in entities if e.kind == "individual"),
        properties=tuple(e for e in entities if e.kind == "property"),
        triple_count=len(graph),
    )
