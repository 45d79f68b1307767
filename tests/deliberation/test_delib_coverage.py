# ruff: noqa: E501  (the pinned capability lists are long)
"""The coverage matrix (planner/deliberation/coverage.py, printed with times by bench/coverage.py) pinned:
every robot (the fixtures' SRDL and KnowRob's/RoboEarth's) x every recipe with annotations (the fixtures'
and the corpus' serve_drink / set_a_table) x the paper's world and two real maps, with KnowRob's real
srdl2-cap/srdl2-comp loaded. A changed verdict, plan count or reason kind fails here; the bench prints
the messages and the times."""

from __future__ import annotations

from pathlib import Path

import pytest

from planner.deliberation.coverage import coverage_cases, coverage_matrix

REPO = Path(__file__).resolve().parents[2]
MAPS = {
    "paper-world.owl",
    "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
    "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
}

PINNED = {
    (
        "FetchADrinkAndGo",
        "fixtures/recipes",
        "paper-world.owl",
        "AmigoRobot1",
    ): "cannot: NavigationComponent, PickingUpAnObjectCapability",
    (
        "FetchADrinkAndGo",
        "fixtures/recipes",
        "paper-world.owl",
        "PR2Robot1",
    ): "cannot: BaseMotionCapability, GraspingCapability, NavigationComponent, PickingUpAnObjectCapability, move_base",
    ("FetchADrinkAndGo", "fixtures/recipes", "paper-world.owl", "amigo-robot1"): "refused: ParameterError",
    ("FetchADrinkAndGo", "fixtures/recipes", "paper-world.owl", "cob3-4-robot1"): "refused: ParameterError",
    (
        "FetchADrinkAndGo",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "AmigoRobot1",
    ): "cannot: NavigationComponent, PickingUpAnObjectCapability",
    (
        "FetchADrinkAndGo",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "PR2Robot1",
    ): "cannot: BaseMotionCapability, GraspingCapability, NavigationComponent, PickingUpAnObjectCapability, move_base",
    (
        "FetchADrinkAndGo",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "FetchADrinkAndGo",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "FetchADrinkAndGo",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "AmigoRobot1",
    ): "cannot: NavigationComponent, PickingUpAnObjectCapability",
    (
        "FetchADrinkAndGo",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "PR2Robot1",
    ): "cannot: BaseMotionCapability, GraspingCapability, NavigationComponent, PickingUpAnObjectCapability, move_base",
    (
        "FetchADrinkAndGo",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "FetchADrinkAndGo",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "FetchACupAndComeBack",
        "fixtures/recipes",
        "paper-world.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability",
    (
        "FetchACupAndComeBack",
        "fixtures/recipes",
        "paper-world.owl",
        "PR2Robot1",
    ): "cannot: BaseMotionCapability, GraspingCapability, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability, gripper_action, move_arm, move_base",
    ("FetchACupAndComeBack", "fixtures/recipes", "paper-world.owl", "amigo-robot1"): "refused: ParameterError",
    ("FetchACupAndComeBack", "fixtures/recipes", "paper-world.owl", "cob3-4-robot1"): "refused: ParameterError",
    (
        "FetchACupAndComeBack",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability",
    (
        "FetchACupAndComeBack",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "PR2Robot1",
    ): "cannot: BaseMotionCapability, GraspingCapability, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability, gripper_action, move_arm, move_base",
    (
        "FetchACupAndComeBack",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "FetchACupAndComeBack",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "FetchACupAndComeBack",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability",
    (
        "FetchACupAndComeBack",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "PR2Robot1",
    ): "cannot: BaseMotionCapability, GraspingCapability, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability, gripper_action, move_arm, move_base",
    (
        "FetchACupAndComeBack",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "FetchACupAndComeBack",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "TransportADrink",
        "fixtures/recipes",
        "paper-world.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability",
    (
        "TransportADrink",
        "fixtures/recipes",
        "paper-world.owl",
        "PR2Robot1",
    ): "cannot: BaseMotionCapability, GraspingCapability, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability, gripper_action, move_arm, move_base",
    ("TransportADrink", "fixtures/recipes", "paper-world.owl", "amigo-robot1"): "plan 2x14",
    ("TransportADrink", "fixtures/recipes", "paper-world.owl", "cob3-4-robot1"): "plan 1x17",
    (
        "TransportADrink",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability",
    (
        "TransportADrink",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "PR2Robot1",
    ): "cannot: BaseMotionCapability, GraspingCapability, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability, gripper_action, move_arm, move_base",
    (
        "TransportADrink",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "TransportADrink",
        "fixtures/recipes",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "TransportADrink",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability",
    (
        "TransportADrink",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "PR2Robot1",
    ): "cannot: BaseMotionCapability, GraspingCapability, NavigationComponent, PickingUpAnObjectCapability, PuttingDownAnObjectCapability, gripper_action, move_arm, move_base",
    (
        "TransportADrink",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "TransportADrink",
        "fixtures/recipes",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "paper-world.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "paper-world.owl",
        "PR2Robot1",
    ): "cannot: ArmMotionCapability, BaseMotionCapability, GraspingCapability, GripperMotionCapability",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "paper-world.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "paper-world.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "PR2Robot1",
    ): "cannot: ArmMotionCapability, BaseMotionCapability, GraspingCapability, GripperMotionCapability",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "amigo-robot1",
    ): "plan 2x11",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "cob3-4-robot1",
    ): "plan 1x11",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "PR2Robot1",
    ): "cannot: ArmMotionCapability, BaseMotionCapability, GraspingCapability, GripperMotionCapability",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "ServeADrink",
        "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "paper-world.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "paper-world.owl",
        "PR2Robot1",
    ): "cannot: ArmMotionCapability, BaseMotionCapability, GripperMotionCapability",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "paper-world.owl",
        "amigo-robot1",
    ): "refused: UnannotatedActionsError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "paper-world.owl",
        "cob3-4-robot1",
    ): "refused: UnannotatedActionsError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "PR2Robot1",
    ): "cannot: ArmMotionCapability, BaseMotionCapability, GripperMotionCapability",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "amigo-robot1",
    ): "refused: UnannotatedActionsError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "cob3-4-robot1",
    ): "refused: UnannotatedActionsError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "PR2Robot1",
    ): "cannot: ArmMotionCapability, BaseMotionCapability, GripperMotionCapability",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "amigo-robot1",
    ): "refused: UnannotatedActionsError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "cob3-4-robot1",
    ): "refused: UnannotatedActionsError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "paper-world.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity, PickingUpAnObjectCapability",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "paper-world.owl",
        "PR2Robot1",
    ): "cannot: ArmMotionCapability, BaseMotionCapability, GripperMotionCapability, PickingUpAnObjectCapability",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "paper-world.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "paper-world.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity, PickingUpAnObjectCapability",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "PR2Robot1",
    ): "cannot: ArmMotionCapability, BaseMotionCapability, GripperMotionCapability, PickingUpAnObjectCapability",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "AmigoRobot1",
    ): "cannot: ArmComponent, ManipulationEntity, PickingUpAnObjectCapability",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "PR2Robot1",
    ): "cannot: ArmMotionCapability, BaseMotionCapability, GripperMotionCapability, PickingUpAnObjectCapability",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "ServeADrink",
        "flavoi_roboearth__re_ontology_owl_serve_drink_new.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "paper-world.owl",
        "AmigoRobot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "paper-world.owl",
        "PR2Robot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "paper-world.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "paper-world.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "AmigoRobot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "PR2Robot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "AmigoRobot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "PR2Robot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "amigo-robot1",
    ): "refused: ParameterError",
    (
        "SetATable",
        "flavoi_roboearth__re_ontology_owl_set_a_table.owl",
        "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
        "cob3-4-robot1",
    ): "refused: ParameterError",
}


@pytest.fixture(scope="module")
def cells(corpus_dir):
    cases = [c for c in coverage_cases(REPO / "fixtures", corpus_dir / "owl") if Path(c.map_file).name in MAPS]
    return coverage_matrix(cases, warm=False, shared_pipeline=True)


def test_the_matrix_is_pinned(cells):
    got = {(c.recipe, c.recipe_file, c.map_file, c.robot): c.short() for c in cells}
    assert got == PINNED


def test_the_papers_outcomes_stand_with_knowrobs_capability_ontology_loaded(cells):
    paper = {c.robot: c for c in cells if c.recipe == "TransportADrink" and c.map_file == "paper-world.owl"}
    assert (paper["amigo-robot1"].plans, paper["amigo-robot1"].actions) == (2, 14)
    assert (paper["cob3-4-robot1"].plans, paper["cob3-4-robot1"].actions) == (1, 17)


def test_every_cell_that_is_not_a_plan_names_its_reason(cells):
    for c in cells:
        if c.verdict != "plan":
            assert c.reason.strip(), c
        if c.verdict == "cannot":
            assert c.executable is False
    # the robots whose capabilities match are refused only with a named input problem, never a bare "no"
    refused = [c for c in cells if c.verdict == "refused"]
    assert refused and all(c.executable for c in refused)


def test_knowrobs_serve_drink_plans_in_the_real_hospital_room_with_derived_facts_only(cells):
    # no hand-written facts: regions, adjacency, bottle1-pose, bed1-top and the start are derived from geometry
    serve = {
        c.robot: c
        for c in cells
        if c.recipe_file == "knowrob_knowrob__knowrob_actions_owl_serve_drink.owl"
        and c.map_file == "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl"
    }
    assert (serve["amigo-robot1"].plans, serve["amigo-robot1"].actions) == (2, 11)  # either arm
    assert (serve["cob3-4-robot1"].plans, serve["cob3-4-robot1"].actions) == (1, 11)


def test_the_ias_kitchen_map_is_read_and_refuses_pick_and_place_for_want_of_an_object(cells):
    # the map itself is accepted (its facts derived); it holds furniture, doors and handles but nothing to carry
    kitchen = [
        c
        for c in cells
        if c.map_file == "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl"
        and c.recipe == "TransportADrink"
        and c.executable
    ]
    assert kitchen and all("the map has no Drink" in c.reason for c in kitchen)
