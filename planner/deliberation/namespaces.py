"""The vocabularies the deliberation layer reads, in one place, so that an IRI is spelled once.

The project's own namespaces are the ones `fixtures/README.md` fixes; KnowRob and SRDL keep the
``ias.cs.tum.edu`` IRIs the real corpus files use, so the fixtures and the corpus share one vocabulary.
"""

from __future__ import annotations

from rdflib import Namespace
from rdflib.namespace import OWL, RDF, RDFS, XSD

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

PREFIXES = {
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


def local_name(iri) -> str:
    """The part of an IRI after ``#`` (or the last ``/``): the name a person and SHOP see."""
    text = str(iri)
    for sep in ("#", "/"):
        if sep in text:
            tail = text.rsplit(sep, 1)[1]
            if tail:
                return tail
    return text


def symbol(iri) -> str:
    """The SHOP symbol of an individual: its local name, lower-cased (SHOP is case-insensitive)."""
    return local_name(iri).lower()


def expand(name: str):
    """``"world:coke1"`` -> the full IRI; a full IRI is returned unchanged (as an rdflib URIRef)."""
    from rdflib import URIRef

    if "://" in name or name.startswith("urn:"):
        return URIRef(name)
    prefix, _, rest = name.partition(":")
    if rest and prefix in PREFIXES:
        return PREFIXES[prefix][rest]
    return URIRef(name)
