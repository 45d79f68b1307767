"""The vocabularies the deliberation layer reads, in one place, so that an IRI is spelled once.

The project's own namespaces are the ones `fixtures/README.md` fixes; KnowRob and SRDL keep the
``ias.cs.tum.edu`` IRIs the real corpus files use, so the fixtures and the corpus share one vocabulary.
The names people and SHOP see for an IRI (``local_name``, ``symbol``) are :mod:`planner.owl.names`'.
"""

from __future__ import annotations

from rdflib import Namespace, URIRef
from rdflib.namespace import OWL, RDF, RDFS, XSD, DefinedNamespace

CORE = Namespace("http://roboearth-deliberation.org/kb/core.owl#")
PLAN = Namespace("http://roboearth-deliberation.org/kb/plan.owl#")
WORLD = Namespace("http://roboearth-deliberation.org/kb/paper-world.owl#")
AMIGO = Namespace("http://roboearth-deliberation.org/kb/amigo.owl#")
COB = Namespace("http://roboearth-deliberation.org/kb/cob3-4.owl#")
RECIPE = Namespace("http://roboearth-deliberation.org/kb/transport-drink.owl#")
KNOWROB = Namespace("http://ias.cs.tum.edu/kb/knowrob.owl#")
SRDL2 = Namespace("http://ias.cs.tum.edu/kb/srdl2.owl#")
SRDL_COMP = Namespace("http://ias.cs.tum.edu/kb/srdl2-comp.owl#")
SRDL_CAP = Namespace("http://ias.cs.tum.edu/kb/srdl2-cap.owl#")

PREFIXES: dict[str, Namespace | type[DefinedNamespace]] = {
    "core": CORE,
    "plan": PLAN,
    "world": WORLD,
    "amigo": AMIGO,
    "cob": COB,
    "recipe": RECIPE,
    "knowrob": KNOWROB,
    "srdl2": SRDL2,
    "srdl2-comp": SRDL_COMP,
    "srdl2-cap": SRDL_CAP,
    "owl": OWL,
    "rdf": RDF,
    "rdfs": RDFS,
    "xsd": XSD,
}


def expand(name: str) -> URIRef:
    """``"world:coke1"`` -> the full IRI; a full IRI is returned unchanged (as an rdflib URIRef)."""
    if "://" in name or name.startswith("urn:"):
        return URIRef(name)
    prefix, _, rest = name.partition(":")
    if rest and prefix in PREFIXES:
        return URIRef(str(PREFIXES[prefix]) + rest)  # not PREFIXES[prefix][rest]: owl:/rdf: refuse unknown names
    return URIRef(name)
