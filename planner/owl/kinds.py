"""Which of the five kinds of knowledge a document holds, judged from its content.

The paper keeps recipes, semantic maps, robot (SRDL) descriptions, HTN annotations and supporting
ontologies apart; files do not say which they are, so ``import_owl`` guesses:

- annotation: individuals typed with the plan ontology's classes (operators, methods, ...);
- robot: SRDL component individuals (``srdl2-comp:*``) or ``hasCapability`` restrictions;
- environment: a ``SemanticEnvironmentMap`` or ``SemanticMapPerception`` individual;
- ontology: a document that declares properties in its own namespace is a vocabulary, even if it
  also describes actions (KnowRob itself);
- recipe: action classes built from ``subAction``, ``orderingConstraints``, ``objectActedOn``,
  ``toLocation``/``fromLocation`` restrictions;
- anything else: ontology.
"""

from __future__ import annotations

import rdflib
from rdflib import OWL, RDF, URIRef

from .summary import PROPERTY_TYPES, ontology_iri

KINDS = ("recipe", "environment", "robot", "annotation", "ontology")

PLAN_NS = "http://roboearth-deliberation.org/kb/plan.owl#"
SRDL_COMP_NS = "http://ias.cs.tum.edu/kb/srdl2-comp.owl#"
_MAP_TYPES = ("#SemanticEnvironmentMap", "#SemanticMapPerception")
_CAPABILITY = "#hasCapability"
_RECIPE_PROPERTIES = ("#subAction", "#orderingConstraints", "#objectActedOn", "#toLocation", "#fromLocation")


def guess_kind(graph: rdflib.Graph) -> str:
    """One of KINDS for ``graph`` (see the module docstring for the rules, applied in order)."""
    own = ontology_iri(graph).rstrip("#/")
    types = [(s, o) for s, o in graph.subject_objects(RDF.type) if isinstance(o, URIRef)]
    if own != PLAN_NS.rstrip("#") and any(str(o).startswith(PLAN_NS) for _, o in types):
        return "annotation"
    restricted = [str(p) for p in graph.objects(None, OWL.onProperty)]
    describes_a_robot = any(p.endswith(_CAPABILITY) for p in restricted) or any(
        str(o).startswith(SRDL_COMP_NS) for _, o in types
    )
    if describes_a_robot and own != SRDL_COMP_NS.rstrip("#"):
        return "robot"
    if any(str(o).endswith(_MAP_TYPES) for _, o in types):
        return "environment"
    if own and any(o in PROPERTY_TYPES and str(s).startswith(own) for s, o in types):
        return "ontology"
    if any(p.endswith(_RECIPE_PROPERTIES) for p in restricted):
        return "recipe"
    return "ontology"
