"""OWL used by the page tests: names of real corpus files (fixtures/corpus/owl) and a small
hand-written SRDL-style robot."""

KNOWROB = "knowrob_knowrob__ias_knowledge_base_owl_knowrob.owl"
SRDL2_CAP = "knowrob_knowrob__mod_srdl_owl_srdl2-cap.owl"
SERVE_DRINK = "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl"
AMIGO = "flavoi_roboearth__re_ontology_owl_amigo.owl"


TEST_BOT_TTL = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix srdl2-cap: <http://ias.cs.tum.edu/kb/srdl2-cap.owl#> .
@prefix bot: <http://example.org/kb/test-bot.owl#> .

<http://example.org/kb/test-bot.owl> a owl:Ontology ;
    owl:imports <http://ias.cs.tum.edu/kb/srdl2-cap.owl>, <http://example.org/kb/not-uploaded.owl> .

bot:TestBot a owl:Class ;
    rdfs:label "Test bot"@en ;
    rdfs:subClassOf [ a owl:Restriction ;
        owl:onProperty srdl2-cap:hasCapability ;
        owl:someValuesFrom srdl2-cap:move_base ] .

bot:testbot1 a owl:NamedIndividual, bot:TestBot ;
    rdfs:label "test bot one" .
"""
