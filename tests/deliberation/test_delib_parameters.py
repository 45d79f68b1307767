"""Typed recipe parameters (issue 10, item 5): the recipe's own restrictions type its parameters
(``toLocation some core:SymbolicPose`` on the put-down step), a wrong, unknown or missing value is refused
in one error that lists the map's candidates (with their labels), and ``--list-params`` prints them."""

from __future__ import annotations

import json

import pytest
from deliberation_data import PIONEER, knowledge_paths
from generated_worlds import generated_world, write_semantic_map
from rdflib import URIRef
from test_delib_cli import instantiate, planner

from planner.deliberation import Deliberation, ParameterError, Source
from planner.deliberation.parameters import recipe_parameters
from planner.deliberation.world_state import map_members
from tests.paper import AMIGO, COB, PARAMS, TASK
from tests.paper import WORLD as WORLD_MAP

W = "http://roboearth-deliberation.org/kb/paper-world.owl#"
K = "http://ias.cs.tum.edu/kb/knowrob.owl#"
FETCH_AND_GO = "http://roboearth-deliberation.org/kb/fetch-and-go.owl#FetchADrinkAndGo"
REGIONS = ["bed1-reachable-space", "button1-reachable-space", "cabinet1-reachable-space", "door1-east-space"]


def _specs(kb, task):
    return {s.name: s for s in recipe_parameters(kb, URIRef(task), map_members(kb, URIRef(WORLD_MAP)))}


def test_the_recipes_restrictions_type_its_parameters_with_the_maps_candidates(paper_kb):
    specs = _specs(paper_kb, TASK)
    assert set(specs) == {"objectActedOn", "toLocation"}
    assert specs["objectActedOn"].types == (K + "Drink",)
    assert [c.symbol for c in specs["objectActedOn"].candidates] == ["coke1"]
    assert specs["toLocation"].types == ("http://roboearth-deliberation.org/kb/core.owl#SymbolicPose",)
    assert [c.symbol for c in specs["toLocation"].candidates] == ["bed1-top", "coke1-pose"]
    assert [a.rsplit("#", 1)[1] for a in specs["toLocation"].actions] == ["PutDownTheDrink"]
    # the navigation recipe's destination is a region of the topological map, not a pose
    nav = _specs(paper_kb, FETCH_AND_GO)["toLocation"]
    assert [c.symbol for c in nav.candidates] == sorted([*REGIONS, "start-region"])


def _refusal(sources, params, robot=AMIGO):
    with pytest.raises(ParameterError) as err:
        Deliberation().instantiate(TASK, robot, WORLD_MAP, sources, params=params)
    return err.value


def test_a_value_of_the_wrong_type_is_refused_listing_the_candidates(paper_sources):
    err = _refusal(paper_sources, {"objectActedOn": W + "coke1", "toLocation": W + "bed1"})
    assert len(err.problems) == 1
    msg = str(err)
    assert f"toLocation={W}bed1: is not a SymbolicPose as the recipe requires (PutDownTheDrink)" in msg
    assert f"bed1-top <{W}bed1-top>, coke1-pose <{W}coke1-pose>" in msg
    assert "bed1-reachable-space" not in msg  # only what fits is offered
    assert err.report is not None and err.report.executable  # the verdict comes with the refusal


def test_a_value_that_names_nothing_is_refused_listing_the_candidates(paper_sources):
    err = _refusal(paper_sources, {"toLocation": "world:table2"})
    assert f"toLocation={W}table2: names nothing in the loaded knowledge; the recipe wants a SymbolicPose" in str(err)
    assert f"bed1-top <{W}bed1-top>" in str(err)


def test_wrong_unknown_and_missing_values_are_one_error(paper_sources):
    err = _refusal(paper_sources, {"objectActedOn": W + "bed1-top", "toLocaton": W + "bed1-top"})
    assert len(err.problems) == 3, err.problems
    wrong, unknown, missing = err.problems
    assert "objectActedOn" in wrong and "is not a Drink" in wrong and f"coke1 <{W}coke1>" in wrong
    assert "toLocaton" in unknown and "the recipe's parameters: objectActedOn, toLocation" in unknown
    assert missing.startswith(f"toLocation ({K}toLocation) is not given")
    assert "CarryTheDrink, PutDownTheDrink need(s) a SymbolicPose" in missing and "coke1-pose <" in missing
    assert str(err).startswith("3 task parameter problems:")


def test_a_missing_value_lists_the_candidates_with_their_labels(paper_sources):
    labels = (
        "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        f'<{W}bed1-top> rdfs:label "top of the patient\'s bed" .\n'
    )
    sources = [*paper_sources, Source("labels.ttl", labels.encode(), "turtle")]
    err = _refusal(sources, {})
    assert len(err.problems) == 1
    assert f'bed1-top <{W}bed1-top> "top of the patient\'s bed", coke1-pose <{W}coke1-pose>' in str(err)
    assert "pass --param toLocation=IRI" in str(err)


def test_a_pose_of_another_map_is_refused_as_not_in_this_one(paper_sources):
    smap = generated_world(8)
    other = Source("generated-world-8.owl", write_semantic_map(smap).encode(), None)
    err = _refusal([*paper_sources, other], {"toLocation": smap.namespace + "bed1-top"})
    assert "is a SymbolicPose but not in this map" in str(err) and f"bed1-top <{W}bed1-top>" in str(err)


def test_a_robot_that_cannot_still_gets_the_parameter_error_with_its_verdict(paper_sources):
    err = _refusal(paper_sources, {"toLocation": W + "bed1"}, robot=PIONEER)
    assert "is not a SymbolicPose" in str(err)
    assert err.report is not None and not err.report.executable


@pytest.mark.parametrize("robot", [AMIGO, COB])
def test_the_papers_parameters_pass_the_check_and_plan_as_before(paper_sources, robot):
    result = Deliberation().instantiate(TASK, robot, WORLD_MAP, paper_sources, params=PARAMS)
    assert [p.actions for p in result.plans] == ([14, 14] if robot == AMIGO else [17])


def test_cli_list_params_prints_types_and_candidates():
    proc = instantiate(AMIGO, "--list-params")
    assert proc.returncode == 0, proc.stderr
    out = proc.stdout
    assert f"  toLocation <{K}toLocation>: SymbolicPose (for PutDownTheDrink)" in out
    assert f"    bed1-top <{W}bed1-top>\n    coke1-pose <{W}coke1-pose>\n" in out
    assert f"    coke1 <{W}coke1>\n    (the only one: inferred when objectActedOn is not given)" in out
    proc = instantiate(AMIGO, "--list-params", "--json")
    specs = {s["name"]: s for s in json.loads(proc.stdout)}
    assert [c["symbol"] for c in specs["toLocation"]["candidates"]] == ["bed1-top", "coke1-pose"]
    assert specs["objectActedOn"]["types"] == [K + "Drink"]


def test_cli_a_wrong_parameter_is_exit_3_after_the_verdict():
    proc = instantiate(COB, "--param", "toLocation=world:bed1")
    assert proc.returncode == 3
    assert proc.stdout.startswith("cob3-4-robot1 can execute TransportADrink")
    assert "is not a SymbolicPose" in proc.stderr and "candidates in the map: bed1-top" in proc.stderr
    proc = planner(
        "instantiate", "--task", TASK, "--robot", AMIGO, "--kb", *map(str, knowledge_paths()), "--list-params"
    )
    assert proc.returncode == 3 and "--environment is required" in proc.stderr
