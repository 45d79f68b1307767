"""The paper's experiment by IRI, for every test: the recipe, both robots, the map and the parameters
(fixtures/README.md describes them). One home, so a renamed individual is changed once."""

from __future__ import annotations

KB = "http://roboearth-deliberation.org/kb/"
TASK = KB + "transport-drink.owl#TransportADrink"
AMIGO = KB + "amigo.owl#amigo-robot1"
COB = KB + "cob3-4.owl#cob3-4-robot1"
WORLD = KB + "paper-world.owl#paper-world-map"
# objectActedOn is inferred (the map's only drink); toLocation must be given
PARAMS = {"knowrob:objectActedOn": "world:coke1", "knowrob:toLocation": "world:bed1-top"}
