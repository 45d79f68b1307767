"""Facts derived from a semantic map's geometry, for the map's page and for saving into its overlay.

The derivation itself is the planner's (``planner.deliberation.map_geometry``: regions in front of
furniture and doors, adjacency from free space, supports, symbolic poses, the start region); this
service runs it on a map document's current revision together with its overlay's (what planning
reads, ``overlays.map_overlay_for``), so the page shows exactly what the planner would add, and saves
it as a new revision of the overlay (``overlays.map_overlay_save``), where people correct it. Facts the
map or its overlay already state are kept: after a save nothing more is derived.

New individuals get IRIs in the overlay's namespace (``overlays.map_overlay_namespace``), so the page
shows the IRIs a save would store. Results are cached per map and overlay revision content.
"""

from __future__ import annotations

from dataclasses import dataclass

import rdflib
from rdflib import RDF, URIRef

from planner.deliberation.errors import DeliberationError
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.map_geometry import MapDerivation, derive_map_facts
from planner.deliberation.namespaces import KNOWROB

from . import derived
from .exceptions import InvalidInputError
from .models import Document, Revision
from .overlays import map_overlay_for, map_overlay_namespace, map_overlay_save
from .permissions import can_edit, can_view
from .services import revision_graph


@dataclass(frozen=True)
class MapFacts:
    """What the page shows for one map individual of the document: the derived facts as text and
    Turtle with their warnings, or the one error that says why the map cannot be planned in. Plain
    values, so that they are kept in Django's cache."""

    environment: str
    text: str
    turtle: str
    triples: int
    warnings: tuple[dict[str, str], ...]
    error: str

    @classmethod
    def of(cls, environment: str, derivation: MapDerivation) -> MapFacts:
        return cls(
            environment,
            derivation.to_text(),
            derivation.to_turtle() if not derivation.empty else "",
            len(derivation.graph),
            tuple(w.to_dict() for w in derivation.warnings),
            "",
        )


@dataclass(frozen=True)
class MapFactsPage:
    maps: tuple[MapFacts, ...]
    overlay: Document | None
    can_save: bool

    @property
    def anything_to_save(self) -> bool:
        return any(m.triples for m in self.maps)


def _revisions(document: Document, overlay: Document | None) -> list[Revision]:
    """What the derivation reads: the map's current revision, and its overlay's."""
    return [document.current_revision] + ([overlay.current_revision] if overlay is not None else [])


def _derive(document: Document, overlay: Document | None) -> tuple[MapFacts, ...]:
    graphs = [revision_graph(r, slug=r.document.slug) for r in _revisions(document, overlay)]
    kb = Knowledge.merge(graphs, [document.slug] + ([overlay.slug] if overlay is not None else []))
    try:
        namespace = map_overlay_namespace(document)
    except InvalidInputError:
        namespace = None
    out = []
    maps = sorted({s for s in graphs[0].subjects(RDF.type, KNOWROB.SemanticEnvironmentMap) if isinstance(s, URIRef)})
    for env in maps:
        try:
            out.append(MapFacts.of(str(env), derive_map_facts(kb, env, namespace=namespace)))
        except DeliberationError as exc:
            out.append(MapFacts(str(env), "", "", 0, (), str(exc)))
    return tuple(out)


def map_facts_page(*, document: Document, user) -> MapFactsPage | None:
    """The derived facts of an environment document's maps (None for other documents and for a map's
    overlay, which describes no map of its own). The overlay is read when ``user`` may read it."""
    if document.kind != "environment" or document.current_revision_id is None:
        return None
    overlay = map_overlay_for(document)
    if overlay is not None and not can_view(user, overlay):
        overlay = None
    key = derived.revisions_key(_revisions(document, overlay))
    maps = derived.cached("map-derived-facts", key, lambda: _derive(document, overlay))
    if not maps:
        return None
    target = overlay if overlay is not None else document
    return MapFactsPage(maps, overlay, bool(user.is_authenticated and can_edit(user, target)))


def map_facts_save(*, user, document: Document) -> Revision:
    """Save what is derived for ``document``'s maps as a new revision of its overlay (created on the
    first save). Raises InvalidInputError when nothing is left to derive or the map cannot be planned
    in, PermissionDenied when ``user`` may not change the overlay (or the map, before it has one)."""
    page = map_facts_page(document=document, user=user)
    if page is None:
        raise InvalidInputError(f"{document.slug!r} is not a semantic map: there is nothing to derive", field="map")
    errors = [m.error for m in page.maps if m.error]
    if errors:
        raise InvalidInputError(errors[0], field="map")
    facts = rdflib.Graph()
    for m in page.maps:
        if m.turtle:
            facts.parse(data=m.turtle, format="turtle")
    if len(facts) == 0:
        raise InvalidInputError(
            "nothing to save: the map and its overlay already state every fact the planner needs", field="map"
        )
    revision = document.current_revision
    return map_overlay_save(
        user=user,
        map_document=document,
        turtle=facts.serialize(format="turtle"),
        provenance={
            "run": f"urn:roboearth:map-geometry:{document.slug}:{revision.number}",
            "label": f"derived from the geometry of {document.slug} revision {revision.number}",
        },
        message=f"Facts derived from the geometry of {document.slug} (revision {revision.number})",
    )
