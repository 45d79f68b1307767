"""Real recipes as KnowRob states them (fixtures/corpus/owl): sub-actions in the order the recipe lists
them, sorted by the ordering constraints between them (KnowRob's plan_subevents), nested recipes
expanded, ehow-style ``subEvents`` read, designators (``toLocation some robotPose-grasping1``) read as
values anchored in the map, and the generic annotations (fixtures/annotations/htn-knowrob.owl) cover
every KnowRob action class the corpus' serve_drink and set_a_table use."""

from __future__ import annotations

import pytest
from deliberation_data import knowledge_paths
from rdflib import URIRef

from planner.deliberation.annotations import compile_domain
from planner.deliberation.errors import ParameterError, UnannotatedActionsError
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.pipeline import Deliberation, task_text
from planner.deliberation.recipes import ordered_sub_actions, task_network
from planner.deliberation.sources import Source, sources_from_paths
from tests.paper import AMIGO, WORLD

SERVE = "http://www.roboearth.org/kb/serve_drink.owl#"
NEW = "http://www.roboearth.org/kb/roboearth.owl#"
TABLE = "http://www.roboearth.org/kb/set_a_table.owl#"
KNOWROB_SERVE = "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl"
FLAVOI_SERVE = "flavoi_roboearth__re_ontology_owl_serve_drink.owl"
SERVE_NEW = "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl"
SET_A_TABLE = "flavoi_roboearth__re_ontology_owl_set_a_table.owl"
ROBOEARTH = "flavoi_roboearth__re_ontology_owl_roboearth.owl"
HOSPITAL = "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl"
HOSPITAL_MAP = "http://www.roboearth.org/kb/map_hospital_room.owl#MapHospitalRoom"


def _kb(corpus_owl, *files) -> Knowledge:
    sources = sources_from_paths([*knowledge_paths(), *(corpus_owl / f for f in (ROBOEARTH, *files))])
    from planner.deliberation.sources import GraphCache

    cache = GraphCache()
    return Knowledge.merge([cache.graph(s) for s in sources], [s.name for s in sources])


def _names(nodes) -> list[str]:
    return [str(n).rsplit("#", 1)[1] for n in nodes]


def _network(kb, task, params=None):
    domain = compile_domain(kb, URIRef(AMIGO))
    return task_network(kb, URIRef(task), domain.links, robot=URIRef(AMIGO), params=params or {})


def test_knowrobs_serve_drink_is_ordered_by_its_constraints_and_the_grasp_recipe_is_expanded(corpus_owl):
    kb = _kb(corpus_owl, KNOWROB_SERVE)
    assert _names(ordered_sub_actions(kb, URIRef(SERVE + "ServeADrink"))) == [
        "MoveBaseToGraspPose",
        "GraspObjectWithRightGripper",
        "MoveBaseToHandoverPose",
        "HandoverObject",
        "OpenGripperForHandover",
    ]
    assert _names(ordered_sub_actions(kb, URIRef(SERVE + "GraspObjectWithRightGripper"))) == [
        "ReachToApproachPose",
        "OpenGripperForGrasping",
        "ReachForObjectPose",
        "CloseGripperForGrasping",
        "LiftObjectToApproachPose",
        "ReachToParkingPose",
    ]


def test_every_step_of_knowrobs_serve_drink_is_annotated_and_its_designators_are_named(corpus_owl):
    # no UnannotatedActionsError: only the paper's world lacks what the designators are relative to
    kb = _kb(corpus_owl, KNOWROB_SERVE)
    with pytest.raises(ParameterError) as err:
        _network(kb, SERVE + "ServeADrink")
    text = str(err.value)
    assert "designator robotPose-grasping1" in text and "relates it to bottle1, none in this map" in text
    assert "designator parkingpose" not in text  # relative to nothing: a pose of the robot's own, bound as itself


def test_knowrobs_serve_drink_plans_in_the_hospital_room_it_was_written_for(corpus_owl):
    sources = sources_from_paths([*knowledge_paths(), *(corpus_owl / f for f in (ROBOEARTH, KNOWROB_SERVE, HOSPITAL))])
    result = Deliberation().instantiate(SERVE + "ServeADrink", AMIGO, HOSPITAL_MAP, sources)
    assert result.chosen_plan is not None, result.explanation_text
    tasks = [task_text(a) for a in result.network]
    assert tasks[0] == "(navigate amigo-robot1 bottle1)" and "(reach-to amigo-robot1 parkingpose)" in tasks
    steps = [s for s in result.chosen_plan.steps if not str(s[0]).startswith("!!")]
    names = [s[0] for s in steps]
    assert names.index("!grasp") < names.index("!park-arm") < names.index("!release")
    grasp = steps[names.index("!grasp")]
    assert grasp[2] == "bottle1" and steps[-1] == ("!release", grasp[1], "bottle1", "bed1-top")


def test_an_ehow_recipe_lists_its_steps_as_sub_events_in_the_order_it_states_them(corpus_owl):
    kb = _kb(corpus_owl, SET_A_TABLE)
    assert _names(ordered_sub_actions(kb, URIRef(TABLE + "SetATable"))) == [
        f"PuttingSomethingSomewhere{i}" for i in range(1, 8)
    ]
    with pytest.raises(ParameterError, match=r"objectActedOn .* PuttingSomethingSomewhere1"):
        _network(kb, TABLE + "SetATable")  # annotated (PuttingSomethingSomewhere); the paper world has no PlaceMat


def test_without_ordering_constraints_the_stated_order_is_kept(corpus_owl):
    kb = _kb(corpus_owl, SERVE_NEW)
    assert _names(ordered_sub_actions(kb, URIRef(NEW + "ServeADrink"))) == [
        "PickUpBottle",
        "MoveBaseToHandoverPose",
        "ReachToHandoverPose",
        "OpenGripperForHandover",
    ]


def test_a_constraint_naming_a_class_that_is_no_sub_action_orders_nothing_and_the_undefined_step_is_named(
    corpus_owl,
):
    # flavoi's serve_drink orders GraspBottle, while its sub-action is GraspObjectWithRightGripper, which the
    # file never defines: KnowRob's compare_actions_partial_order ignores the constraint; the step is unannotated
    kb = _kb(corpus_owl, FLAVOI_SERVE)
    order = _names(ordered_sub_actions(kb, URIRef(SERVE + "ServeADrink")))
    assert order.index("MoveBaseToGraspPose") < order.index("MoveBaseToHandoverPose") < order.index("HandoverObject")
    with pytest.raises(UnannotatedActionsError) as err:
        _network(kb, SERVE + "ServeADrink")
    assert [a.rsplit("#", 1)[1] for a in err.value.actions] == ["GraspObjectWithRightGripper"]


RECIPE = """<?xml version="1.0"?>
<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#"
  xmlns:owl="http://www.w3.org/2002/07/owl#" xmlns:knowrob="http://ias.cs.tum.edu/kb/knowrob.owl#"
  xml:base="http://example.org/serve.owl">
  <knowrob:Point2D rdf:about="#base-at-drink"><knowrob:inReachOf rdf:resource="{w}coke1"/></knowrob:Point2D>
  <knowrob:Point3D rdf:about="#hand-at-drink"><knowrob:inCenterOf rdf:resource="{w}coke1"/></knowrob:Point3D>
  <knowrob:Point2D rdf:about="#base-at-bed"><knowrob:inReachOf rdf:resource="{w}bed1"/></knowrob:Point2D>
  <knowrob:Point3D rdf:about="#hand-over-bed"><knowrob:aboveOf rdf:resource="{w}bed1"/></knowrob:Point3D>
  <owl:Class rdf:about="#Serve"><rdfs:subClassOf><owl:Class><owl:intersectionOf rdf:parseType="Collection">
    {steps}
  </owl:intersectionOf></owl:Class></rdfs:subClassOf></owl:Class>
  {classes}
</rdf:RDF>"""
STEPS = [
    ("GoToDrink", "Translation-LocationChange", "base-at-drink"),
    ("ReachDrink", "Reaching", "hand-at-drink"),
    ("Close", "ClosingAGripper", None),
    ("GoToBed", "Translation-LocationChange", "base-at-bed"),
    ("ReachOverBed", "Reaching", "hand-over-bed"),
    ("Open", "OpeningAGripper", None),
]


def _serve_recipe() -> Source:
    w = "http://roboearth-deliberation.org/kb/paper-world.owl#"
    steps = "".join(
        f'<owl:Restriction><owl:onProperty rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl#subAction"/>'
        f'<owl:someValuesFrom rdf:resource="#{name}"/></owl:Restriction>'
        for name, _, _ in STEPS
    )
    classes = "".join(
        f'<owl:Class rdf:about="#{name}"><rdfs:subClassOf rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl#{sup}"/>'
        + (
            f'<rdfs:subClassOf><owl:Restriction><owl:onProperty rdf:resource="http://ias.cs.tum.edu/kb/knowrob.owl#toLocation"/>'
            f'<owl:someValuesFrom rdf:resource="#{to}"/></owl:Restriction></rdfs:subClassOf>'
            if to
            else ""
        )
        + "</owl:Class>"
        for name, sup, to in STEPS
    )
    return Source("serve.owl", RECIPE.format(w=w, steps=steps, classes=classes).encode(), "xml")


def test_a_knowrob_style_recipe_of_navigation_reaching_and_gripper_steps_plans_in_the_paper_world():
    sources = (*sources_from_paths(knowledge_paths()), _serve_recipe())
    result = Deliberation().instantiate("http://example.org/serve.owl#Serve", AMIGO, WORLD, sources)
    assert result.report.executable and result.chosen_plan is not None, result.explanation_text
    tasks = [task_text(a) for a in result.network]
    assert tasks[0] == "(navigate amigo-robot1 coke1)" and tasks[3] == "(navigate amigo-robot1 bed1)"
    ops = [s[0] for s in result.chosen_plan.steps if not str(s[0]).startswith("!!")]
    assert ops.count("!grasp") == 1 and ops.count("!release") == 1 and "!press-button" in ops
    grasp = next(s for s in result.chosen_plan.steps if s[0] == "!grasp")
    release = next(s for s in result.chosen_plan.steps if s[0] == "!release")
    assert grasp[2] == "coke1" and release[1:3] == (grasp[1], "coke1") and release[3] == "bed1-top"
