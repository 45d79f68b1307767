"""Overlay documents of a map: the one home of facts added to a semantic map after it was written.

A map (an ``environment`` document) stays as its author wrote it; what is measured in simulation or
by a robot, and what is derived from the map's geometry, goes into its **overlay**: a normal
knowledge-base document (kind ``environment``) whose ontology ``owl:imports`` the map and holds the
added facts. Each save is a new revision made by the knowledge base's own services, so history, diff,
revert, permissions, the SPARQL store and caches work on overlays as on any document. Planning with a
map reads its overlay's current revision too (``planning.services.plan_request_resolve``), and the
plan run records which revision it read (role ``overlay``).

A save merges with what is there: every triple of the current revision stays (people's corrections
included) unless the new facts give a subject a new value for the same property (a new measurement
replaces the old one, and its provenance with it); types are only ever added. Provenance is written
into the OWL (PROV-O): each subject the save touches gets ``prov:wasGeneratedBy`` the run (a
``prov:Activity`` with its label and ``prov:wasAssociatedWith`` the agent) and ``prov:generatedAtTime``;
a fact stated on one of the map's own individuals (a door's ``plan:observedOpenFor``) is annotated by
an ``owl:Axiom`` instead, since the run did not generate the door. The revision message names the run
and the time as well.

What the facts may say is checked before anything is stored (``InvalidInputError``, nothing saved):
Turtle that parses, no ontology header of its own, subjects that are the map's individuals or new
individuals in the overlay's namespace, no restated type of a map individual (two documents defining
it would make plan requests ambiguous), measured numbers (``plan:seconds``, ``plan:observedOpenFor``)
finite and not negative, ``plan:fromRegion`` / ``plan:toRegion`` regions of the map, and
``knowrob:objectActedOn`` things the map describes.
"""

from __future__ import annotations

import datetime as dt
from collections.abc import Mapping
from decimal import Decimal, InvalidOperation
from typing import Any

import rdflib
from django.db import transaction
from django.utils import timezone
from rdflib import OWL, RDF, RDFS, XSD, BNode, Literal, URIRef
from rdflib.term import Node

from planner.owl.names import local_name

from .exceptions import InvalidInputError, SlugTakenError, StaleRevisionError, UnchangedSourceError
from .models import Document, DocumentRole, OntologyImport, Revision
from .permissions import check_can_edit
from .services import document_create, revision_create, revision_graph, source_parse

PLAN = rdflib.Namespace("http://roboearth-deliberation.org/kb/plan.owl#")
KNOWROB = rdflib.Namespace("http://ias.cs.tum.edu/kb/knowrob.owl#")
PROV = rdflib.Namespace("http://www.w3.org/ns/prov#")
OVERLAY_SUFFIX = "-overlay"
# Measured values: one number per subject, finite and not negative.
MEASURED_NUMBERS = (PLAN.seconds, PLAN.observedOpenFor)
REGION_PROPERTIES = (PLAN.fromRegion, PLAN.toRegion)
_SAVE_ATTEMPTS = 3


# --------------------------------------------------------------------------------------------
# naming


def map_overlay_iri(map_document: Document) -> str:
    """The ontology IRI of ``map_document``'s overlay: ``.../paper-world.owl`` -> ``.../paper-world-overlay.owl``
    (new individuals of the overlay are ``<that>#name``). Raises InvalidInputError for a map without
    an ontology IRI (an overlay must be able to import it)."""
    iri = (map_document.ontology_iri or "").rstrip("#/")
    if not iri:
        raise InvalidInputError(
            f"{map_document.slug!r} has no ontology IRI (owl:Ontology), so no overlay can import it; "
            "give the map an owl:Ontology first",
            field="map_document",
        )
    head, dot, ext = iri.rpartition(".")
    if dot and ext.lower() in ("owl", "rdf", "ttl", "xml") and "/" not in ext:
        return f"{head}{OVERLAY_SUFFIX}.{ext}"
    return iri + OVERLAY_SUFFIX


def map_overlay_namespace(map_document: Document) -> str:
    """Where the overlay's own individuals live (``<overlay IRI>#``): pass it to whatever writes facts."""
    return map_overlay_iri(map_document) + "#"


def _map_individual(graph: rdflib.Graph) -> URIRef | None:
    for s in graph.subjects(RDF.type, KNOWROB.SemanticEnvironmentMap):
        if isinstance(s, URIRef):
            return s
    return None


def _check_is_map(map_document: Document) -> rdflib.Graph:
    """The map's current graph, or InvalidInputError when ``map_document`` is not a semantic map."""
    if not isinstance(map_document, Document) or map_document.pk is None:
        raise InvalidInputError("the map must be a stored knowledge-base document", field="map_document")
    if map_document.kind != "environment" or map_document.current_revision_id is None:
        raise InvalidInputError(
            f"{map_document.slug!r} is not a map (its kind is {map_document.get_kind_display()}); "
            "overlays are made for environment documents with a knowrob:SemanticEnvironmentMap",
            field="map_document",
        )
    revision = map_document.current_revision
    graph = revision_graph(revision, slug=map_document.slug)
    if _map_individual(graph) is None:
        raise InvalidInputError(
            f"{map_document.slug!r} describes no knowrob:SemanticEnvironmentMap, so it is not a map",
            field="map_document",
        )
    map_overlay_iri(map_document)
    return graph


def _imports_map(overlay: Document, map_document: Document) -> bool:
    return OntologyImport.objects.filter(
        revision_id=overlay.current_revision_id, resolved_document=map_document
    ).exists()


def map_overlay_for(map_document: Document) -> Document | None:
    """The overlay of ``map_document``, if it has one: the oldest environment document with the
    overlay's ontology IRI whose current revision imports the map. None for a document that is not a
    map with an ontology IRI. Permissions are the caller's check (``can_view``)."""
    if map_document is None or map_document.pk is None or map_document.kind != "environment":
        return None
    try:
        iri = map_overlay_iri(map_document)
    except InvalidInputError:
        return None
    for candidate in (
        Document.objects.filter(ontology_iri=iri, kind="environment", current_revision__isnull=False)
        .exclude(pk=map_document.pk)
        .select_related("current_revision", "owner")
        .order_by("pk")
    ):
        if _imports_map(candidate, map_document):
            return candidate
    return None


def is_map_overlay(document: Document) -> bool:
    """Whether ``document`` is the overlay of some map (it imports a map whose overlay it is)."""
    for item in OntologyImport.objects.filter(revision_id=document.current_revision_id).select_related(
        "resolved_document"
    ):
        target = item.resolved_document
        if target is not None and target.pk != document.pk and map_overlay_for(target) == document:
            return True
    return False


# --------------------------------------------------------------------------------------------
# checking the facts


def _map_regions(graph: rdflib.Graph) -> set[URIRef]:
    """Regions of the map as the simulator and planner read them: typed ``...#Region`` (any vocabulary)
    or linked by ``adjacentTo``."""
    regions = {s for s, t in graph.subject_objects(RDF.type) if isinstance(s, URIRef) and local_name(t) == "Region"}
    for s, p, o in graph:
        if local_name(p) == "adjacentTo":
            regions.update(x for x in (s, o) if isinstance(x, URIRef))
    return regions


def _number(value: Node, where: str) -> Decimal:
    if not isinstance(value, Literal):
        raise InvalidInputError(f"{where}: expected a number, found the resource {value}", field="turtle")
    try:
        number = Decimal(str(value))
    except InvalidOperation:
        raise InvalidInputError(f"{where}: {str(value)!r} is not a number", field="turtle") from None
    if not number.is_finite():
        raise InvalidInputError(f"{where}: {value} is not a finite number", field="turtle")
    if number < 0:
        raise InvalidInputError(f"{where}: {value} is negative; a measured time is 0 or more", field="turtle")
    return number


def _check_facts(facts: rdflib.Graph, map_graph: rdflib.Graph, namespace: str) -> None:
    if len(facts) == 0:
        raise InvalidInputError("there are no facts to save", field="turtle")
    map_subjects = {s for s in map_graph.subjects() if isinstance(s, URIRef)}
    map_things = map_subjects | {o for o in map_graph.objects() if isinstance(o, URIRef)}
    regions = _map_regions(map_graph)
    for s in facts.subjects(RDF.type, OWL.Ontology):
        raise InvalidInputError(
            f"the facts declare an ontology ({s}); send only the facts, the overlay's header is the service's",
            field="turtle",
        )
    for s, p, o in facts:
        where = f"{local_name(s)} {local_name(p)}"
        if p == OWL.imports:
            raise InvalidInputError("the facts may not add owl:imports; the overlay imports its map", field="turtle")
        if isinstance(s, URIRef) and not str(s).startswith(namespace):
            if s not in map_subjects:
                raise InvalidInputError(
                    f"the facts speak of {s}, which the map does not describe; new individuals go in the "
                    f"overlay's namespace {namespace}",
                    field="turtle",
                )
            if p == RDF.type:
                raise InvalidInputError(
                    f"the facts restate the type of {s}, which the map defines; an overlay adds facts about "
                    "the map's individuals without redefining them (two documents defining one IRI make plan "
                    "requests ambiguous)",
                    field="turtle",
                )
        if p in MEASURED_NUMBERS:
            _number(o, where)
            if len(set(facts.objects(s, p))) > 1:
                raise InvalidInputError(f"{where}: give one value, not several", field="turtle")
        elif p in REGION_PROPERTIES and o not in regions:
            known = ", ".join(sorted(local_name(r) for r in regions)) or "none"
            raise InvalidInputError(f"{where}: {o} is not a region of the map (its regions: {known})", field="turtle")
        elif (
            p == KNOWROB.objectActedOn
            and isinstance(o, URIRef)
            and o not in map_things
            and not str(o).startswith(namespace)
        ):
            raise InvalidInputError(f"{where}: {o} is not a thing of the map", field="turtle")
    for s in set(facts.subjects(RDF.type, PLAN.MeasuredDuration)):
        if facts.value(s, PLAN.seconds) is None:
            raise InvalidInputError(f"the measured duration {local_name(s)} has no plan:seconds", field="turtle")
        if facts.value(s, PLAN.operator) is None:
            raise InvalidInputError(f"the measured duration {local_name(s)} has no plan:operator", field="turtle")


# --------------------------------------------------------------------------------------------
# merging


def _drop_orphans(graph: rdflib.Graph, candidates: set[BNode]) -> None:
    """Remove the triples of blank nodes nothing refers to any more (what a replaced value pointed to)."""
    while candidates:
        node = candidates.pop()
        if (None, None, node) in graph:
            continue
        for _, _, o in list(graph.triples((node, None, None))):
            if isinstance(o, BNode):
                candidates.add(o)
        graph.remove((node, None, None))


def _remove_axioms(graph: rdflib.Graph, s: Node, p: Node) -> None:
    for axiom in list(graph.subjects(OWL.annotatedSource, s)):
        if (axiom, OWL.annotatedProperty, p) in graph and (axiom, RDF.type, OWL.Axiom) in graph:
            graph.remove((axiom, None, None))


def merge_facts(current: rdflib.Graph, facts: rdflib.Graph) -> rdflib.Graph:
    """``current`` with ``facts``: a new value of a subject's property replaces the old values of that
    property (and their annotations); types add up; everything else in ``current`` stays. Pure."""
    merged = rdflib.Graph()
    for prefix, ns in current.namespaces():
        merged.bind(prefix, ns, override=False)
    for triple in current:
        merged.add(triple)
    orphans: set[BNode] = set()
    for s, p in {(s, p) for s, p, _ in facts if p != RDF.type and isinstance(s, URIRef)}:
        for o in list(merged.objects(s, p)):
            if isinstance(o, BNode):
                orphans.add(o)
        merged.remove((s, p, None))
        _remove_axioms(merged, s, p)
    _drop_orphans(merged, orphans)
    for triple in facts:
        merged.add(triple)
    return merged


def _provenance(provenance: Mapping[str, Any], user) -> tuple[URIRef, str, str, dt.datetime]:
    if not isinstance(provenance, Mapping):
        raise InvalidInputError("provenance must be a mapping with at least 'run'", field="provenance")
    run = str(provenance.get("run") or "").strip()
    if not run or " " in run or ":" not in run:
        raise InvalidInputError(
            "provenance needs 'run': the IRI of what produced the facts (a simulation run, a report)",
            field="provenance",
        )
    label = str(provenance.get("label") or run).strip()[:300]
    agent = str(provenance.get("agent") or getattr(user, "username", "") or "").strip()[:150]
    when = provenance.get("time") or timezone.now()
    if isinstance(when, str):
        try:
            when = dt.datetime.fromisoformat(when)
        except ValueError:
            raise InvalidInputError(f"provenance time {when!r} is not an ISO 8601 time", field="provenance") from None
    if not isinstance(when, dt.datetime):
        raise InvalidInputError("provenance time must be a datetime or an ISO 8601 text", field="provenance")
    if timezone.is_naive(when):
        when = timezone.make_aware(when, dt.UTC)
    return URIRef(run), label, agent, when


def _stamp(facts: rdflib.Graph, namespace: str, run: URIRef, label: str, agent: str, when: dt.datetime) -> None:
    """Provenance of every fact in ``facts`` (PROV-O), added to ``facts``."""
    time = Literal(when.isoformat(), datatype=XSD.dateTime)
    asserted = list(facts)
    facts.add((run, RDF.type, PROV.Activity))
    facts.add((run, RDFS.label, Literal(label)))
    facts.add((run, PROV.endedAtTime, time))
    if agent:
        agent_node = URIRef(f"{namespace}agent-{_slug(agent)}")
        facts.add((run, PROV.wasAssociatedWith, agent_node))
        facts.add((agent_node, RDF.type, PROV.Agent))
        facts.add((agent_node, RDFS.label, Literal(agent)))
    own = {s for s, _, _ in asserted if isinstance(s, URIRef) and str(s).startswith(namespace)}
    for s in own:
        facts.add((s, PROV.wasGeneratedBy, run))
        facts.add((s, PROV.generatedAtTime, time))
    for s, p, o in asserted:
        if isinstance(s, URIRef) and s not in own and p != RDF.type:
            axiom = URIRef(f"{namespace}{_slug(local_name(s))}-{_slug(local_name(p))}-provenance")
            facts.add((axiom, RDF.type, OWL.Axiom))
            facts.add((axiom, OWL.annotatedSource, s))
            facts.add((axiom, OWL.annotatedProperty, p))
            facts.add((axiom, OWL.annotatedTarget, o))
            facts.add((axiom, PROV.wasGeneratedBy, run))
            facts.add((axiom, PROV.generatedAtTime, time))


def _slug(text: str) -> str:
    out = "".join(c if c.isalnum() or c in "-_." else "-" for c in text.strip())
    return out.strip("-") or "x"


def _header(graph: rdflib.Graph, overlay_iri: str, map_document: Document) -> None:
    node = URIRef(overlay_iri)
    graph.add((node, RDF.type, OWL.Ontology))
    graph.add((node, OWL.imports, URIRef(map_document.ontology_iri)))
    if graph.value(node, RDFS.label) is None:
        graph.add((node, RDFS.label, Literal(f"Measured and derived facts of {map_document.title}")))
    if graph.value(node, RDFS.comment) is None:
        graph.add(
            (
                node,
                RDFS.comment,
                Literal(
                    f"The overlay of the map {map_document.ontology_iri}: facts measured in simulation or by "
                    "robots and facts derived from the map, each with its provenance (PROV-O). Planning with "
                    "the map reads this document too."
                ),
            )
        )


def _serialize(graph: rdflib.Graph, namespace: str, map_document: Document) -> str:
    graph.bind("plan", PLAN, override=True)
    graph.bind("knowrob", KNOWROB, override=True)
    graph.bind("prov", PROV, override=True)
    graph.bind("owl", OWL, override=True)
    graph.bind("xsd", XSD, override=True)
    graph.bind("overlay", rdflib.Namespace(namespace), override=True)
    graph.bind("map", rdflib.Namespace(map_document.ontology_iri.rstrip("#/") + "#"), override=True)
    return graph.serialize(format="turtle")


# --------------------------------------------------------------------------------------------
# saving


def _new_slug(map_document: Document) -> str:
    base = f"{map_document.slug[: 120 - len(OVERLAY_SUFFIX) - 3]}{OVERLAY_SUFFIX}"
    for k in range(1, 10):
        slug = base if k == 1 else f"{base}-{k}"
        if not Document.objects.filter(slug=slug).exists():
            return slug
    raise SlugTakenError(base)


def _create(*, user, map_document: Document, source: str, message: str) -> Revision:
    """The overlay's first revision: a document as private as the map, whose people have on it the
    roles they have on the map (so who may change the map may change its overlay)."""
    document = document_create(
        owner=user,
        kind="environment",
        slug=_new_slug(map_document),
        title=f"{map_document.title} (overlay)"[:300],
        source=source,
        format="turtle",
        description=f"Facts measured and derived for the map {map_document.slug}; it imports the map.",
        message=message,
        is_public=map_document.is_public,
    )
    roles = [("owner", map_document.owner)] + [
        (r.role, r.user) for r in DocumentRole.objects.filter(document=map_document).select_related("user")
    ]
    for role, person in roles:
        if person.pk != user.pk:
            DocumentRole.objects.update_or_create(
                document=document, user=person, defaults={"role": role, "granted_by": user}
            )
    return document.current_revision


def map_overlay_save(*, user, map_document: Document, turtle: str, provenance: dict, message: str) -> Revision:
    """Save ``turtle`` (facts about ``map_document``) as a new revision of its overlay, creating the
    overlay on the first save; returns the new revision.

    ``provenance``: ``{"run": IRI of what produced the facts (required), "label": text, "agent": name
    (default: the user's), "time": datetime or ISO text (default: now)}``. New individuals should be
    in ``map_overlay_namespace(map_document)``. Who may change the map may create its overlay; who may
    change the overlay may save to it (PermissionDenied otherwise). Bad facts, a document that is not a
    map, or facts that change nothing raise InvalidInputError; nothing is stored then."""
    map_graph = _check_is_map(map_document)
    overlay = map_overlay_for(map_document)
    check_can_edit(user, overlay if overlay is not None else map_document)
    overlay_iri = map_overlay_iri(map_document)
    namespace = overlay_iri + "#"
    if not isinstance(turtle, str) or not turtle.strip():
        raise InvalidInputError("there are no facts to save", field="turtle")
    parsed = source_parse(source=turtle, format="turtle", name="facts", slug=f"{map_document.slug}{OVERLAY_SUFFIX}")
    facts = rdflib.Graph()
    for triple in parsed.graph:
        facts.add(triple)
    _check_facts(facts, map_graph, namespace)
    run, label, agent, when = _provenance(provenance, user)
    _stamp(facts, namespace, run, label, agent, when)
    text = (message or "").strip() or "Facts saved"
    full_message = f"{text} (from {label}, {when.strftime('%Y-%m-%d %H:%M:%S %Z')}, by {agent or 'unknown'})"
    for _ in range(_SAVE_ATTEMPTS):
        if overlay is None:
            graph = merge_facts(rdflib.Graph(), facts)
            _header(graph, overlay_iri, map_document)
            try:
                with transaction.atomic():
                    return _create(
                        user=user,
                        map_document=map_document,
                        source=_serialize(graph, namespace, map_document),
                        message=full_message,
                    )
            except SlugTakenError:  # someone created it meanwhile: merge into theirs
                overlay = map_overlay_for(map_document)
                if overlay is None:
                    raise
                check_can_edit(user, overlay)
                continue
        overlay.refresh_from_db()
        current = overlay.current_revision
        graph = merge_facts(revision_graph(current, slug=overlay.slug), facts)
        _header(graph, overlay_iri, map_document)
        try:
            return revision_create(
                document=overlay,
                author=user,
                source=_serialize(graph, namespace, map_document),
                format="turtle",
                message=full_message,
                base_revision_number=current.number,
            )
        except StaleRevisionError:
            continue  # another save landed meanwhile: merge again on top of it
        except UnchangedSourceError:
            raise InvalidInputError(
                f"the overlay {overlay.slug!r} already holds these facts; nothing to save", field="turtle"
            ) from None
    raise InvalidInputError("the overlay kept changing while saving; try again", field="turtle")


__all__ = [
    "KNOWROB",
    "PLAN",
    "PROV",
    "is_map_overlay",
    "map_overlay_for",
    "map_overlay_iri",
    "map_overlay_namespace",
    "map_overlay_save",
    "merge_facts",
]
