"""Capability matching like KnowRob's action_feasible_on_robot, on the fixtures and the real corpus,
and equal to what an owlrl OWL-RL closure concludes."""

from __future__ import annotations

import owlrl
from deliberation_data import AMIGO, COB, PIONEER, TASK
from rdflib import Graph, URIRef
from rdflib.namespace import OWL, RDF, RDFS

from planner.deliberation.capabilities import RobotCapabilities, match, recipes_in, robots_in
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.namespaces import SRDL_CAP

CAP4 = {str(SRDL_CAP[c]) for c in ("GraspingCapability", "gripper_action", "move_arm", "move_base")}


def test_recipe_requires_the_four_capabilities_of_the_paper(paper_kb):
    report = match(paper_kb, URIRef(TASK), URIRef(AMIGO))
    assert set(report.required_capabilities) == CAP4
    assert report.executable and report.missing == ()


def test_care_o_bot_can_execute_the_recipe(paper_kb):
    assert match(paper_kb, URIRef(TASK), URIRef(COB)).executable


def test_armless_robot_is_refused_with_the_missing_capabilities_named(paper_kb):
    report = match(paper_kb, URIRef(TASK), URIRef(PIONEER))
    assert not report.executable
    assert set(report.missing_capabilities) == CAP4 - {str(SRDL_CAP.move_base)}
    assert "GraspingCapability" in report.explain() and "pioneer-robot1" in report.explain()


def test_real_amigo_srdl_has_its_capabilities_through_the_intersection_axiom(corpus_kb):
    amigo = URIRef("http://www.roboearth.org/kb/amigo.owl#AmigoRobot1")
    rc = RobotCapabilities(corpus_kb, amigo)
    assert {str(SRDL_CAP.GraspingCapability), str(SRDL_CAP.move_base)} <= {str(c) for c in rc.asserted}
    # and, through the SRDL capability hierarchy, not the ones it does not describe
    assert not rc.has(SRDL_CAP.ObjectRecognitionCapability)


def test_real_pr2_serves_a_drink_but_amigo_lacks_object_recognition(corpus_kb):
    robots = {str(r) for r in robots_in(corpus_kb)}
    pr2 = next(r for r in robots if r.endswith("PR2Robot1"))
    amigo = next(r for r in robots if r.endswith("AmigoRobot1"))
    serve = [r for r in recipes_in(corpus_kb) if str(r).endswith("#ServeADrink")]
    assert len(serve) == 2  # the RoboEarth and the KnowRob versions
    for recipe in serve:
        assert match(corpus_kb, recipe, URIRef(pr2)).executable
        report = match(corpus_kb, recipe, URIRef(amigo))
        assert not report.executable
        assert str(SRDL_CAP.ObjectRecognitionCapability) in report.missing_capabilities


def test_every_corpus_robot_against_every_corpus_recipe_is_answered(corpus_kb):
    robots, recipes = robots_in(corpus_kb), recipes_in(corpus_kb)
    assert len(robots) >= 2 and len(recipes) >= 10
    answers = {(str(r), str(a)): match(corpus_kb, a, r).executable for r in robots for a in recipes}
    assert any(answers.values()) and not all(answers.values())


SMALL_CASE = """
@prefix : <http://example.org/robots#> .
@prefix knowrob: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
@prefix srdl2-cap: <http://ias.cs.tum.edu/kb/srdl2-cap.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
srdl2-cap:hasCapability a owl:ObjectProperty .
srdl2-cap:GraspingCapability a owl:Class . srdl2-cap:TwoHandedGrasping a owl:Class .
srdl2-cap:ObjectManipulationCapability a owl:Class . srdl2-cap:move_base a owl:Class .
srdl2-cap:BaseMotionCapability a owl:Class . srdl2-cap:move_arm a owl:Class . srdl2-cap:Capability a owl:Class .
srdl2-cap:GraspingCapability rdfs:subClassOf srdl2-cap:ObjectManipulationCapability .
srdl2-cap:TwoHandedGrasping rdfs:subClassOf srdl2-cap:GraspingCapability .
srdl2-cap:ObjectManipulationCapability rdfs:subClassOf srdl2-cap:Capability .
srdl2-cap:move_base rdfs:subClassOf srdl2-cap:BaseMotionCapability .
srdl2-cap:BaseMotionCapability rdfs:subClassOf srdl2-cap:Capability .
srdl2-cap:move_arm rdfs:subClassOf srdl2-cap:Capability .
:MobileRobot rdfs:subClassOf knowrob:Robot,
    [ a owl:Restriction ; owl:onProperty srdl2-cap:hasCapability ; owl:someValuesFrom srdl2-cap:move_base ] .
:Manipulator rdfs:subClassOf :MobileRobot,
    [ owl:intersectionOf (
        [ a owl:Restriction ; owl:onProperty srdl2-cap:hasCapability ; owl:someValuesFrom srdl2-cap:TwoHandedGrasping ]
        [ a owl:Restriction ; owl:onProperty srdl2-cap:hasCapability ; owl:someValuesFrom srdl2-cap:move_arm ] ) ] .
:robot1 a :Manipulator .
:robot2 a :MobileRobot .
:robot3 a knowrob:Robot ; srdl2-cap:hasCapability :grasp1 .
:grasp1 a srdl2-cap:TwoHandedGrasping .
"""

CAPABILITIES = [
    "GraspingCapability",
    "TwoHandedGrasping",
    "ObjectManipulationCapability",
    "move_base",
    "BaseMotionCapability",
    "move_arm",
]


def _closure_answer(graph: Graph, robot: URIRef) -> set[str]:
    """What the OWL-RL closure says the robot has: it is an instance of a `hasCapability some X`
    restriction (or has a hasCapability value of type X) and X is, in the closure, a subclass of C."""
    have = set()
    for cap in CAPABILITIES:
        c = SRDL_CAP[cap]
        for t in graph.objects(robot, RDF.type):
            if (t, OWL.onProperty, SRDL_CAP.hasCapability) in graph:
                x = graph.value(t, OWL.someValuesFrom)
                if x is not None and (x, RDFS.subClassOf, c) in graph:
                    have.add(cap)
        for v in graph.objects(robot, SRDL_CAP.hasCapability):
            if (v, RDF.type, c) in graph:
                have.add(cap)
    return have


def test_matching_equals_the_owlrl_closure_on_a_small_case():
    graph = Graph().parse(data=SMALL_CASE, format="turtle")
    kb = Knowledge(graph)
    ours = {}
    for name in ("robot1", "robot2", "robot3"):
        rc = RobotCapabilities(kb, URIRef(f"http://example.org/robots#{name}"))
        ours[name] = {cap for cap in CAPABILITIES if SRDL_CAP[cap] in rc.asserted}
    closed = Graph()
    for t in graph:
        closed.add(t)
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(closed)
    for name in ("robot1", "robot2", "robot3"):
        assert ours[name] == _closure_answer(closed, URIRef(f"http://example.org/robots#{name}")), name
    # the case is not trivial: the three robots differ
    assert ours["robot1"] == set(CAPABILITIES)
    assert ours["robot2"] == {"move_base", "BaseMotionCapability"}
    assert ours["robot3"] == {"GraspingCapability", "TwoHandedGrasping", "ObjectManipulationCapability"}
