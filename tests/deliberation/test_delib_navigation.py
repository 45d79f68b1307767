"""A recipe with a knowrob:Translation-LocationChange step (fixtures/recipes/fetch-and-go.owl) plans with
the common annotations' NavigateMethod, whose knowrob:toLocation mapping binds its head's ?to; a mapping to
a variable the head does not have is refused when the annotations are read."""

from __future__ import annotations

import pytest
from deliberation_data import FIXTURES
from rdflib import Graph, Namespace

from planner.deliberation import AnnotationError, Deliberation, Source
from planner.deliberation.namespaces import PLAN
from tests.paper import AMIGO, COB
from tests.paper import WORLD as WORLD_MAP

FETCH_AND_GO = "http://roboearth-deliberation.org/kb/fetch-and-go.owl#FetchADrinkAndGo"
PARAMS = {"knowrob:objectActedOn": "world:coke1", "knowrob:toLocation": "world:bed1-reachable-space"}
HTN = Namespace("http://roboearth-deliberation.org/kb/htn-common.owl#")


@pytest.fixture(scope="module")
def deliberation():
    return Deliberation()


def _moves(plan, robot):
    return [s[2:] for s in plan.steps if s[0] == "!move-to" and s[1] == robot]


@pytest.mark.parametrize(("robot", "plans"), [(AMIGO, 2), (COB, 1)])
def test_a_recipe_with_a_navigation_step_plans_through_the_door(deliberation, paper_sources, robot, plans):
    result = deliberation.instantiate(FETCH_AND_GO, robot, WORLD_MAP, paper_sources, params=PARAMS)
    assert result.executable and len(result.plans) == plans
    symbol = robot.rsplit("#", 1)[1]
    for plan in result.plans:
        names = [s[0] for s in plan.steps]
        moves = _moves(plan, symbol)
        assert moves[0] == ("start-region", "cabinet1-reachable-space")  # to the drink first
        assert moves[-1][1] == "bed1-reachable-space"  # the navigation step's toLocation
        assert ("button1-reachable-space", "door1-east-space") in moves
        assert names.index("!grasp") < names.index("!press-button") < len(names)
        assert "!release" not in names  # the recipe does not put the drink down


def test_a_navigation_step_to_where_the_robot_is_needs_no_move(deliberation, paper_sources):
    params = {"knowrob:objectActedOn": "world:coke1", "knowrob:toLocation": "world:cabinet1-reachable-space"}
    result = deliberation.instantiate(FETCH_AND_GO, AMIGO, WORLD_MAP, paper_sources, params=params)
    assert result.executable
    assert all(_moves(p, "amigo-robot1") == [("start-region", "cabinet1-reachable-space")] for p in result.plans)


def test_a_mapping_to_a_variable_the_head_lacks_is_refused_with_both_named(deliberation, paper_sources):
    g = Graph().parse(FIXTURES / "annotations" / "htn-common.owl", format="turtle")
    g.remove((HTN.NavigateMethod, PLAN.hasVariableMapping, HTN.DestinationMapping))
    g.add((HTN.NavigateMethod, PLAN.hasVariableMapping, HTN.TargetMapping))  # the bug of issue 10
    broken = Source("htn-common-broken.ttl", g.serialize(format="turtle").encode(), "turtle")
    sources = [s for s in paper_sources if not s.name.endswith("htn-common.owl")] + [broken]
    with pytest.raises(AnnotationError) as err:
        deliberation.instantiate(FETCH_AND_GO, AMIGO, WORLD_MAP, sources, params=PARAMS)
    msg = str(err.value)
    assert "NavigateMethod" in msg and "?target" in msg and "(navigate ?robot ?to)" in msg and "toLocation" in msg
