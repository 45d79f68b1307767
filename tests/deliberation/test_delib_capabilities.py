"""Capability matching as KnowRob's srdl2.pl (action_feasible_on_robot, required_cap_for_action,
cap_available_on_robot, comp_type_available, sub_component): on the paper's fixtures, on the fixtures
together with the real corpus (KnowRob's srdl2-cap/-comp/-action ontologies, PR2 and the RoboEarth Amigo
SRDL, every corpus recipe), and against an owlrl OWL-RL closure of a small real case."""

from __future__ import annotations

import owlrl
import pytest
from deliberation_data import FIXTURES, PIONEER, knowledge_paths
from rdflib import Graph, URIRef
from rdflib.namespace import OWL, RDF, RDFS

from planner.deliberation.capabilities import (
    RobotCapabilities,
    match,
    recipes_in,
    required_cap_for_action,
    robots_in,
)
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.namespaces import KNOWROB, SRDL_CAP, SRDL_COMP
from planner.deliberation.sources import GraphCache, sources_from_paths
from planner.owl.names import local_name
from tests.paper import AMIGO, COB, TASK

CAP4 = {str(SRDL_CAP[c]) for c in ("GraspingCapability", "gripper_action", "move_arm", "move_base")}
_GRAPHS = GraphCache()


@pytest.fixture(scope="module")
def full_kb(corpus_owl) -> Knowledge:
    """The paper's fixtures and the readable corpus in one knowledge base (KnowRob's real capability,
    component and action ontologies included)."""
    sources = [
        s
        for s in sources_from_paths([*knowledge_paths(), corpus_owl])
        if "cabinet_model" not in s.name and "exploration-recipe" not in s.name
    ]
    return Knowledge.merge([_GRAPHS.graph(s) for s in sources], [s.name for s in sources])


def _missing(report) -> tuple[str, ...]:
    return tuple(sorted(local_name(m) for m in report.missing))


def test_recipe_requires_the_four_capabilities_of_the_paper(paper_kb):
    report = match(paper_kb, URIRef(TASK), URIRef(AMIGO))
    assert set(report.required_capabilities) == CAP4
    assert report.executable and report.missing == ()


def test_care_o_bot_can_execute_the_recipe(paper_kb):
    assert match(paper_kb, URIRef(TASK), URIRef(COB)).executable


def test_armless_robot_is_refused_with_the_missing_capabilities_and_components_named(paper_kb):
    report = match(paper_kb, URIRef(TASK), URIRef(PIONEER))
    assert not report.executable
    expected = ["ArmComponent", "ArmMotionController", "GraspingCapability", "ManipulationEntity"]
    assert _missing(report) == (*expected, "gripper_action", "move_arm")
    assert "lacks the capabilities GraspingCapability" in report.explain() and "pioneer-robot1" in report.explain()


def test_a_required_capability_that_is_asserted_needs_none_of_its_own_dependencies(full_kb):
    # move_arm depends (through CollisionFreeArmMotionCapability) on ArmCollisionCheckCapability, which
    # needs a CollisionMap the fixture Amigo does not describe: KnowRob does not require it, because
    # move_arm is asserted for the robot's class (cap_available_on_robot, rule 2).
    rc = RobotCapabilities(full_kb, URIRef(AMIGO))
    assert SRDL_CAP.move_arm in rc.asserted and not rc.has(SRDL_CAP.ArmCollisionCheckCapability)
    assert str(SRDL_CAP.ArmCollisionCheckCapability) not in match(full_kb, URIRef(TASK), URIRef(AMIGO)).missing


def test_a_capability_not_asserted_is_available_when_its_components_are(full_kb):
    # PickingUpAnObjectCapability (required by knowrob:PickingUpAnObject in srdl2-action.owl) is not
    # asserted for the fixture robots; it inherits ObjectManipulationCapability's dependencies, which
    # the robots have through their arms, grippers and software components (rule 3).
    for robot in (AMIGO, COB):
        rc = RobotCapabilities(full_kb, URIRef(robot))
        assert SRDL_CAP.PickingUpAnObjectCapability not in rc.asserted
        assert rc.has(SRDL_CAP.PickingUpAnObjectCapability)
    assert SRDL_CAP.PickingUpAnObjectCapability in required_cap_for_action(full_kb, URIRef(TASK))
    # the same robots with the software components (controllers, perception, navigation) taken out
    graph = Knowledge.merge([_GRAPHS.graph(s) for s in sources_from_paths(knowledge_paths())]).graph
    graph.parse(FIXTURES / "corpus" / "owl" / "knowrob_knowrob__mod_srdl_owl_srdl2-action.owl")
    parts = (SRDL_COMP.ArmComponent, SRDL_COMP.GripperComponent)
    software = [
        o
        for o in graph.objects(URIRef(AMIGO), SRDL_COMP.subComponent)
        if not any((o, RDF.type, t) in graph for t in parts)
    ]
    assert len(software) == 6
    for o in software:
        graph.remove((URIRef(AMIGO), SRDL_COMP.subComponent, o))
    without_software = Knowledge(graph)
    report = match(without_software, URIRef(TASK), URIRef(AMIGO))
    assert _missing(report) == (
        "ArmMotionController",
        "NavigationComponent",
        "PickingUpAnObjectCapability",
        "PuttingDownAnObjectCapability",
    )


def test_sub_components_are_one_subcomponent_step_or_a_kinematic_chain(full_kb):
    pr2 = URIRef("http://ias.cs.tum.edu/kb/PR2.owl#PR2Robot1")
    rc = RobotCapabilities(full_kb, pr2)
    names = {local_name(c) for c in rc.components}
    assert {"pr2_left_arm", "pr2_right_gripper", "LeftArmController", "pr2_object_recognition_model"} <= names
    assert {"pr2_base_footprint", "pr2_l_gripper_l_finger_tip_link"} <= names  # the kinematic chain
    assert rc.has_component(SRDL_COMP.ArmComponent) and not rc.has_component(SRDL_COMP.NavigationComponent)
    # the RoboEarth Amigo links only its arm controller: its PhilippsArm compositions are not its parts
    amigo = RobotCapabilities(full_kb, URIRef("http://www.roboearth.org/kb/amigo.owl#AmigoRobot1"))
    assert "AmigoArmLeft" not in {local_name(c) for c in amigo.components}
    assert not amigo.has_component(SRDL_COMP.ArmComponent)


# Every robot (fixtures and corpus) against every recipe, with KnowRob's real ontologies loaded: the
# names of what is missing (capabilities and component types), "" when the robot can execute it.
VERDICTS = {
    "PR2Robot1": {
        "knowrob.owl#AddingAnEgg": (),
        "knowrob.owl#AddingSth": (),
        "knowrob.owl#ClosingACupboard": (),
        "knowrob.owl#ClosingACupboardDrawer": (),
        "knowrob.owl#Mixing": (),
        "knowrob.owl#OpeningACupboard": (),
        "knowrob.owl#OpeningACupboardDrawer": (),
        "knowrob.owl#PickingUpAnObject": (),
        "knowrob.owl#PuttingDownAnObject": (),
        "knowrob.owl#PuttingSomethingSomewhere": (),
        "pancake-making.owl#MakingPancakes": (),
        "fetch-and-go.owl#FetchADrinkAndGo": ("NavigationComponent",),
        "transport-drink.owl#TransportADrink": ("NavigationComponent",),
        "fetch-cup.owl#FetchACupAndComeBack": ("NavigationComponent",),
        "roboearth.owl#ServeADrink": (),
        "serve_drink.owl#GraspBottle": (),
        "serve_drink.owl#GraspObjectWithRightGripper": (),
        "serve_drink.owl#ServeADrink": (),
    },
    "amigo-robot1": {
        "knowrob.owl#AddingAnEgg": (),
        "knowrob.owl#AddingSth": (),
        "knowrob.owl#ClosingACupboard": (),
        "knowrob.owl#ClosingACupboardDrawer": (),
        "knowrob.owl#Mixing": (),
        "knowrob.owl#OpeningACupboard": (),
        "knowrob.owl#OpeningACupboardDrawer": (),
        "knowrob.owl#PickingUpAnObject": (),
        "knowrob.owl#PuttingDownAnObject": (),
        "knowrob.owl#PuttingSomethingSomewhere": (),
        "pancake-making.owl#MakingPancakes": (),
        "fetch-and-go.owl#FetchADrinkAndGo": (),
        "transport-drink.owl#TransportADrink": (),
        "fetch-cup.owl#FetchACupAndComeBack": (),
        "roboearth.owl#ServeADrink": (),
        "serve_drink.owl#GraspBottle": (),
        "serve_drink.owl#GraspObjectWithRightGripper": (),
        "serve_drink.owl#ServeADrink": (),
    },
    "cob3-4-robot1": {
        "knowrob.owl#AddingAnEgg": (),
        "knowrob.owl#AddingSth": (),
        "knowrob.owl#ClosingACupboard": (),
        "knowrob.owl#ClosingACupboardDrawer": (),
        "knowrob.owl#Mixing": (),
        "knowrob.owl#OpeningACupboard": (),
        "knowrob.owl#OpeningACupboardDrawer": (),
        "knowrob.owl#PickingUpAnObject": (),
        "knowrob.owl#PuttingDownAnObject": (),
        "knowrob.owl#PuttingSomethingSomewhere": (),
        "pancake-making.owl#MakingPancakes": (),
        "fetch-and-go.owl#FetchADrinkAndGo": (),
        "transport-drink.owl#TransportADrink": (),
        "fetch-cup.owl#FetchACupAndComeBack": (),
        "roboearth.owl#ServeADrink": (),
        "serve_drink.owl#GraspBottle": (),
        "serve_drink.owl#GraspObjectWithRightGripper": (),
        "serve_drink.owl#ServeADrink": (),
    },
    "pioneer-robot1": {
        "knowrob.owl#AddingAnEgg": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "PickingUpAnObjectCapability",
            "PouringSomethingCapability",
        ),
        "knowrob.owl#AddingSth": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "PickingUpAnObjectCapability",
        ),
        "knowrob.owl#ClosingACupboard": ("ClosingADoorCapability",),
        "knowrob.owl#ClosingACupboardDrawer": ("ClosingADrawerCapability",),
        "knowrob.owl#Mixing": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "PickingUpAnObjectCapability",
        ),
        "knowrob.owl#OpeningACupboard": ("ArmComponent", "ArmMotionCapability", "ArmMotionController"),
        "knowrob.owl#OpeningACupboardDrawer": ("ArmComponent", "ArmMotionCapability", "ArmMotionController"),
        "knowrob.owl#PickingUpAnObject": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "PickingUpAnObjectCapability",
        ),
        "knowrob.owl#PuttingDownAnObject": ("PuttingDownAnObjectCapability",),
        "knowrob.owl#PuttingSomethingSomewhere": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "PickingUpAnObjectCapability",
            "PuttingDownAnObjectCapability",
        ),
        "pancake-making.owl#MakingPancakes": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "PickingUpAnObjectCapability",
        ),
        "fetch-and-go.owl#FetchADrinkAndGo": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "GraspingCapability",
            "PickingUpAnObjectCapability",
        ),
        "transport-drink.owl#TransportADrink": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "GraspingCapability",
            "ManipulationEntity",
            "PickingUpAnObjectCapability",
            "PuttingDownAnObjectCapability",
            "gripper_action",
            "move_arm",
        ),
        "fetch-cup.owl#FetchACupAndComeBack": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "GraspingCapability",
            "ManipulationEntity",
            "PickingUpAnObjectCapability",
            "PuttingDownAnObjectCapability",
            "gripper_action",
            "move_arm",
        ),
        "roboearth.owl#ServeADrink": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "GripperMotionCapability",
            "ManipulationEntity",
            "PickingUpAnObjectCapability",
        ),
        "serve_drink.owl#GraspBottle": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "GraspingCapability",
            "GripperMotionCapability",
            "ManipulationEntity",
        ),
        "serve_drink.owl#GraspObjectWithRightGripper": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "GraspingCapability",
            "GripperMotionCapability",
            "ManipulationEntity",
        ),
        "serve_drink.owl#ServeADrink": (
            "ArmComponent",
            "ArmMotionCapability",
            "ArmMotionController",
            "GraspingCapability",
            "GripperMotionCapability",
            "ManipulationEntity",
        ),
    },
    "AmigoRobot1": {
        "knowrob.owl#AddingAnEgg": ("ArmComponent", "PickingUpAnObjectCapability", "PouringSomethingCapability"),
        "knowrob.owl#AddingSth": ("ArmComponent", "PickingUpAnObjectCapability"),
        "knowrob.owl#ClosingACupboard": ("ClosingADoorCapability",),
        "knowrob.owl#ClosingACupboardDrawer": ("ClosingADrawerCapability",),
        "knowrob.owl#Mixing": ("ArmComponent", "PickingUpAnObjectCapability"),
        "knowrob.owl#OpeningACupboard": ("ArmComponent",),
        "knowrob.owl#OpeningACupboardDrawer": ("ArmComponent",),
        "knowrob.owl#PickingUpAnObject": ("ArmComponent", "PickingUpAnObjectCapability"),
        "knowrob.owl#PuttingDownAnObject": ("PuttingDownAnObjectCapability",),
        "knowrob.owl#PuttingSomethingSomewhere": (
            "ArmComponent",
            "PickingUpAnObjectCapability",
            "PuttingDownAnObjectCapability",
        ),
        "pancake-making.owl#MakingPancakes": ("ArmComponent", "PickingUpAnObjectCapability"),
        "fetch-and-go.owl#FetchADrinkAndGo": ("ArmComponent", "NavigationComponent", "PickingUpAnObjectCapability"),
        "transport-drink.owl#TransportADrink": (
            "ArmComponent",
            "ManipulationEntity",
            "NavigationComponent",
            "PickingUpAnObjectCapability",
            "PuttingDownAnObjectCapability",
        ),
        "fetch-cup.owl#FetchACupAndComeBack": (
            "ArmComponent",
            "ManipulationEntity",
            "NavigationComponent",
            "PickingUpAnObjectCapability",
            "PuttingDownAnObjectCapability",
        ),
        "roboearth.owl#ServeADrink": ("ArmComponent", "ManipulationEntity", "PickingUpAnObjectCapability"),
        "serve_drink.owl#GraspBottle": ("ArmComponent", "ManipulationEntity"),
        "serve_drink.owl#GraspObjectWithRightGripper": ("ArmComponent", "ManipulationEntity"),
        "serve_drink.owl#ServeADrink": ("ArmComponent", "ManipulationEntity"),
    },
}


def test_every_robot_against_every_recipe_with_knowrobs_ontologies_is_pinned(full_kb):
    robots, recipes = robots_in(full_kb), recipes_in(full_kb)
    got = {
        local_name(str(r)): {str(a).split("/kb/")[1]: _missing(match(full_kb, a, r)) for a in recipes} for r in robots
    }
    assert got == VERDICTS


def test_the_paper_outcome_holds_with_knowrobs_real_ontologies(full_kb):
    for robot in (AMIGO, COB):
        report = match(full_kb, URIRef(TASK), URIRef(robot))
        assert report.executable, report.explain()
        assert CAP4 | {str(SRDL_CAP.PickingUpAnObjectCapability)} <= set(report.required_capabilities)


def test_the_fixture_fragment_of_knowrobs_ontologies_only_copies_real_axioms(corpus_owl):
    fragment = Graph().parse(FIXTURES / "ontology" / "srdl2-fragment.owl", format="turtle")
    real = Graph()
    for name in ("srdl2-cap", "srdl2-comp"):
        real.parse(corpus_owl / f"knowrob_knowrob__mod_srdl_owl_{name}.owl")

    def axioms(g: Graph) -> set[tuple[str, ...]]:
        out: set[tuple[str, ...]] = set()
        for c, d in g.subject_objects(RDFS.subClassOf):
            if isinstance(d, URIRef):
                out.add((str(c), str(d)))
            elif (p := g.value(d, OWL.onProperty)) is not None:
                out.add((str(c), str(p), str(g.value(d, OWL.someValuesFrom))))
        for p, q in g.subject_objects(RDFS.subPropertyOf):
            out.add((str(p), "subPropertyOf", str(q)))
        for p in g.subjects(RDF.type, OWL.TransitiveProperty):
            out.add((str(p), "transitive"))
        return out

    mine = axioms(fragment)
    assert len(mine) > 60 and mine <= axioms(real), sorted(mine - axioms(real))


def test_asserted_capabilities_equal_the_owlrl_closure_on_the_real_amigo_srdl(corpus_owl):
    """cap_available_on_robot's rules 1 and 2 on the RoboEarth Amigo SRDL with KnowRob's srdl2-cap.owl,
    against what an OWL-RL closure of the same two files entails: the robot is an instance of a
    ``hasCapability some X`` restriction with X a subclass of C (C below Capability, not Capability)."""
    graph = Graph()
    graph.parse(corpus_owl / "knowrob_knowrob__mod_srdl_owl_srdl2-cap.owl")
    graph.parse(corpus_owl / "flavoi_roboearth__re_ontology_owl_amigo.owl")
    robot = URIRef("http://www.roboearth.org/kb/amigo.owl#AmigoRobot1")
    ours = {str(c) for c in RobotCapabilities(Knowledge(graph), robot).asserted}
    closed = Graph()
    for t in graph:
        closed.add(t)
    owlrl.DeductiveClosure(owlrl.OWLRL_Semantics).expand(closed)
    assert (robot, RDF.type, KNOWROB.Robot) in closed
    entailed = set()
    for t in closed.objects(robot, RDF.type):
        if (t, OWL.onProperty, SRDL_CAP.hasCapability) in closed:
            x = closed.value(t, OWL.someValuesFrom)
            for c in closed.objects(x, RDFS.subClassOf):
                if c != SRDL_CAP.Capability and (c, RDFS.subClassOf, SRDL_CAP.Capability) in closed:
                    entailed.add(str(c))
    assert ours == entailed
    assert {local_name(c) for c in ours} >= {"move_base", "BaseMotionCapability", "NavigationCapability", "move_arm"}
