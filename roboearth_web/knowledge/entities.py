"""One entity (a class, individual or property) of a document: what the document states about it, its
place in the document's rdfs:subClassOf hierarchy, where else the knowledge base mentions it, and
editing its statements, which makes a new revision of the document like any other edit.

An entity's statements are its concise bounded description: the triples whose subject is its IRI,
and, recursively, those of the blank nodes they point at (restrictions, lists). Everything derived
from one revision is computed once per revision content (``derived.cached``).
"""

from __future__ import annotations

from dataclasses import dataclass

import rdflib
from rdflib import RDFS, BNode, URIRef
from rdflib.compare import isomorphic

from planner.owl.formats import format_named, serialize_graph
from planner.owl.names import local_name

from . import derived
from .exceptions import InvalidInputError, StaleRevisionError, UnchangedSourceError
from .models import Document, Revision
from .permissions import check_can_edit, readable_slugs
from .services import revision_create, revision_graph, source_parse


class EntityNotFoundError(InvalidInputError, LookupError):
    def __init__(self, document, iri: str) -> None:
        self.document = document
        self.iri = iri
        super().__init__(f"the document {document.slug!r} states nothing about {iri!r}", field="iri")


@dataclass(frozen=True)
class EntityView:
    iri: str
    kind: str  # "class", "individual", "property" or "" (mentioned with statements, not defined)
    label: str
    statements: tuple[tuple[str, str, str], ...]  # (predicate, value, "iri" | "literal" | "blank")
    turtle: str
    superclasses: tuple[str, ...]
    subclasses: tuple[str, ...]
    types: tuple[str, ...]


@dataclass(frozen=True)
class TreeStep:
    """One step of walking the class tree: ``open`` a node with children, a ``leaf``, ``close`` a
    node, or ``again``: a class already shown above (multiple inheritance), not expanded twice."""

    step: str
    iri: str = ""
    name: str = ""
    depth: int = 0


def _description(graph: rdflib.Graph, iri: URIRef) -> rdflib.Graph:
    """The concise bounded description of ``iri`` in ``graph`` (a new graph, bounded by the graph)."""
    out = rdflib.Graph()
    for prefix, namespace in graph.namespaces():
        out.bind(prefix, namespace, override=True, replace=True)
    seen: set = set()
    todo: list = [iri]
    while todo:
        node = todo.pop()
        if node in seen:
            continue
        seen.add(node)
        for _s, p, o in graph.triples((node, None, None)):
            out.add((node, p, o))
            if isinstance(o, BNode):
                todo.append(o)
    return out


def _statement(graph: rdflib.Graph, predicate, value) -> tuple[str, str, str]:
    if isinstance(value, URIRef):
        return str(predicate), str(value), "iri"
    if isinstance(value, BNode):  # a restriction, a list...: named by its type; its triples are in the Turtle
        kind = graph.value(value, rdflib.RDF.type)
        return str(predicate), f"an anonymous {local_name(str(kind))}" if kind else "an anonymous node", "blank"
    return str(predicate), str(value), "literal"


def _turtle(graph: rdflib.Graph) -> str:
    return graph.serialize(format="turtle")


def entity_view(*, revision: Revision, iri: str) -> EntityView:
    """What ``revision`` says about ``iri`` (raises EntityNotFoundError when it states nothing)."""
    slug = revision.document.slug

    def compute() -> EntityView | None:
        from .selectors import revision_summary

        graph = revision_graph(revision, slug=slug)
        node = URIRef(iri)
        description = _description(graph, node)
        if not len(description):
            return None
        summary = revision_summary(revision=revision)
        entity = next((e for e in summary.entities if e.iri == iri), None)
        statements = sorted(_statement(graph, p, o) for _s, p, o in graph.triples((node, None, None)))
        return EntityView(
            iri=iri,
            kind=entity.kind if entity else "",
            label=entity.label if entity else "",
            statements=tuple(statements),
            turtle=_turtle(description),
            superclasses=tuple(sorted(str(o) for o in graph.objects(node, RDFS.subClassOf) if isinstance(o, URIRef))),
            subclasses=tuple(sorted(str(s) for s in graph.subjects(RDFS.subClassOf, node) if isinstance(s, URIRef))),
            types=tuple(sorted(str(o) for o in graph.objects(node, rdflib.RDF.type) if isinstance(o, URIRef))),
        )

    # an IRI the revision says nothing about is refused before anything is cached for it
    if (URIRef(iri), None, None) not in revision_graph(revision, slug=slug):
        raise EntityNotFoundError(revision.document, iri)
    view = derived.cached("entity", f"{derived.revision_key(revision, slug=slug)}:{iri}", compute)
    if view is None:
        raise EntityNotFoundError(revision.document, iri)
    return view


def class_tree(*, revision: Revision) -> tuple[TreeStep, ...]:
    """The rdfs:subClassOf hierarchy of the classes ``revision`` defines, as a walk (open/leaf/close):
    roots are the classes none of whose named superclasses the document defines. A class with several
    defined superclasses is expanded under the first and marked ``again`` under the others, so the
    walk has at most one step per class plus one per subClassOf edge. Once per revision content."""
    slug = revision.document.slug

    def compute() -> tuple[TreeStep, ...]:
        from .selectors import revision_summary

        graph = revision_graph(revision, slug=slug)
        summary = revision_summary(revision=revision)
        names = {e.iri: e.label or local_name(e.iri) or e.iri for e in summary.classes}
        children: dict[str, list[str]] = {iri: [] for iri in names}
        has_parent: set[str] = set()
        for sub, sup in graph.subject_objects(RDFS.subClassOf):
            s, o = str(sub), str(sup)
            if isinstance(sup, URIRef) and s in names and o in names and s != o:
                children[o].append(s)
                has_parent.add(s)
        order = lambda iri: (names[iri].lower(), iri)  # noqa: E731
        steps: list[TreeStep] = []
        shown: set[str] = set()

        def walk(root: str) -> None:
            stack: list[tuple[str, bool, int]] = [(root, False, 0)]
            while stack:
                iri, closing, depth = stack.pop()
                if closing:
                    steps.append(TreeStep("close", depth=depth))
                    continue
                if iri in shown:
                    steps.append(TreeStep("again", iri, names[iri], depth))
                    continue
                shown.add(iri)
                kids = sorted(set(children[iri]), key=order)
                if not kids:
                    steps.append(TreeStep("leaf", iri, names[iri], depth))
                    continue
                steps.append(TreeStep("open", iri, names[iri], depth))
                stack.append((iri, True, depth))
                stack.extend((kid, False, depth + 1) for kid in reversed(kids))

        for root in sorted((i for i in names if i not in has_parent), key=order):
            walk(root)
        for rest in sorted((i for i in names if i not in shown), key=order):  # cycles only
            walk(rest)
        return tuple(steps)

    return derived.cached("class-tree", derived.revision_key(revision, slug=slug), compute)


def entity_usage(*, iri: str, user, exclude: Document | None = None) -> list[tuple[Document, bool]]:
    """The documents ``user`` may read (archived ones left out) whose current revision mentions ``iri``
    (as subject, property or value), each with whether it states something about it. Candidates are
    found by the database (the source contains the IRI's local name); their graphs are read only on a
    cache miss, once per state of those revisions."""
    name = local_name(iri) or iri
    candidates = list(
        Document.objects.filter(current_revision__source__contains=name, archived_at__isnull=True)
        .exclude(pk=getattr(exclude, "pk", None))
        .select_related("owner", "current_revision")
        .defer("current_revision__source", "current_revision__added_triples", "current_revision__removed_triples")
        .order_by("title", "slug")
    )
    readable = readable_slugs(user, [d.slug for d in candidates])
    visible = [d for d in candidates if d.slug in readable]
    revisions = [d.current_revision for d in visible]
    for document in visible:
        document.current_revision.document = document

    def compute() -> dict[int, bool]:
        node = URIRef(iri)
        found: dict[int, bool] = {}
        for revision in revisions:
            graph = revision_graph(revision)
            if (node, None, None) in graph:
                found[revision.document_id] = True
            elif (None, node, None) in graph or (None, None, node) in graph:
                found[revision.document_id] = False
        return found

    found = derived.cached("entity-usage", f"{iri}|{derived.revisions_key(revisions)}", compute)
    return [(d, found[d.pk]) for d in visible if d.pk in found]


def entity_update(
    *, document: Document, author, iri: str, turtle: str, message: str, base_revision_number: int
) -> Revision:
    """A new revision of ``document`` in which ``iri``'s statements are those of ``turtle``.

    ``turtle`` may state things only about ``iri`` and blank nodes; the document's own triples about
    ``iri`` (and the blank nodes they lead to) are replaced, and the document is written in its own
    format. A parse error (DocumentParseError, located in ``turtle``), a stale base (StaleRevisionError)
    or an unchanged description (UnchangedSourceError) store nothing."""
    check_can_edit(author, document)
    current = document.current_revision
    if current is None or current.number != base_revision_number:
        raise StaleRevisionError(document, base_revision_number, current)
    current.document = document
    parsed = source_parse(source=turtle, format="turtle", name="the entity's statements", slug=document.slug)
    node = URIRef(iri)
    foreign = sorted({str(s) for s in parsed.graph.subjects() if not isinstance(s, BNode) and s != node})
    if foreign:
        raise InvalidInputError(
            f"these statements may only be about {iri}, but they also describe {', '.join(foreign[:3])}; "
            "edit those on their own pages",
            field="statements",
        )
    old_graph = revision_graph(current, slug=document.slug)
    old = _description(old_graph, node)
    if isomorphic(old, parsed.graph):
        raise UnchangedSourceError(document, current)
    new_graph = rdflib.Graph()
    for prefix, namespace in old_graph.namespaces():
        new_graph.bind(prefix, namespace, override=True, replace=True)
    for prefix, namespace in parsed.graph.namespaces():
        if prefix not in dict(new_graph.namespaces()):
            new_graph.bind(prefix, namespace)
    old_triples = set(old)
    for triple in old_graph:
        if triple not in old_triples:
            new_graph.add(triple)
    for triple in parsed.graph:
        new_graph.add(triple)
    source = serialize_graph(new_graph, format_named(current.format))
    return revision_create(
        document=document,
        author=author,
        source=source,
        format=current.format,
        message=message,
        base_revision_number=base_revision_number,
    )
