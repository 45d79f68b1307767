"""The example queries the SPARQL page offers (and its tests run on the demo knowledge)."""

from __future__ import annotations

from dataclasses import dataclass

PREFIXES = """PREFIX rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#>
PREFIX rdfs: <http://www.w3.org/2000/01/rdf-schema#>
PREFIX owl: <http://www.w3.org/2002/07/owl#>
PREFIX knowrob: <http://ias.cs.tum.edu/kb/knowrob.owl#>
PREFIX srdl2-cap: <http://ias.cs.tum.edu/kb/srdl2-cap.owl#>
"""


@dataclass(frozen=True)
class Example:
    key: str
    title: str
    query: str


EXAMPLES = [
    Example(
        "grasping-robots",
        "Robots with GraspingCapability (SRDL)",
        PREFIXES
        + """
# A robot class has a capability when it is a subclass of (an intersection holding) the restriction
# "hasCapability some C"; its individuals are the robots. ?g is the document that says so.
SELECT DISTINCT ?robot ?robotClass ?g WHERE {
  GRAPH ?g {
    ?robotClass rdfs:subClassOf/(owl:intersectionOf/rdf:rest*/rdf:first)? ?restriction .
    ?restriction owl:onProperty srdl2-cap:hasCapability ;
                 owl:someValuesFrom srdl2-cap:GraspingCapability .
  }
  OPTIONAL { ?robot rdf:type ?robotClass }
}
ORDER BY ?robotClass ?robot
""",
    ),
    Example(
        "move-base-recipes",
        "Recipes with a step that needs move_base",
        PREFIXES
        + """
# A recipe's steps are the "subAction some S" restrictions of its class; a step needs a capability when
# S (or a class it specialises, e.g. KnowRob's actions in srdl2-action) "dependsOnCapability some C".
SELECT DISTINCT ?recipe ?step WHERE {
  ?recipe rdfs:subClassOf/(owl:intersectionOf/rdf:rest*/rdf:first)? ?sub .
  ?sub owl:onProperty knowrob:subAction ;
       owl:someValuesFrom ?step .
  ?step rdfs:subClassOf* ?needing .
  ?needing rdfs:subClassOf ?dependency .
  ?dependency owl:onProperty srdl2-cap:dependsOnCapability ;
              owl:someValuesFrom srdl2-cap:move_base .
}
ORDER BY ?recipe ?step
""",
    ),
    Example(
        "documents",
        "Triples per document",
        """SELECT ?g (COUNT(*) AS ?triples) WHERE { GRAPH ?g { ?s ?p ?o } }
GROUP BY ?g
ORDER BY DESC(?triples)
""",
    ),
]
EXAMPLES_BY_KEY = {e.key: e for e in EXAMPLES}
