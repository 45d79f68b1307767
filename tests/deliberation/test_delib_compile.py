"""Semantic map + SRDL -> initial state; plan-ontology annotations -> SHOP2 domain text."""

from __future__ import annotations

import pytest
from deliberation_data import AMIGO, COB, WORLD_MAP
from rdflib import Graph, URIRef

from planner.deliberation.annotations import compile_domain
from planner.deliberation.errors import AnnotationError
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.world_state import build_initial_state, name_symbol, robot_model


def facts(kb, robot):
    return {f.text() for f in build_initial_state(kb, URIRef(robot), URIRef(WORLD_MAP)).facts}


def test_state_holds_the_topological_map_doors_and_symbolic_poses(paper_kb):
    state = facts(paper_kb, AMIGO)
    assert {
        "(adjacent-to start-region cabinet1-reachable-space)",
        "(adjacent-to cabinet1-reachable-space start-region)",
        "(in-reach-of button1-reachable-space button1)",
        "(in-center-of coke1-pose coke1)",
        "(on-top-of bed1-top bed1)",
        "(on-physical coke1 cabinet1)",
        "(opened-by door1 button1)",
        "(door-state door1 object-state-closed)",
        "(stays-open-for door1 45.0)",
        "(passage-from door1-passage-we button1-reachable-space)",
        "(through-door door1-passage-we door1)",
        "(region start-region)",
        "(drink coke1)",
        "(door door1)",
    } <= state
    # the door is no plain edge of the map: only its passage joins the two sides
    assert "(adjacent-to button1-reachable-space door1-east-space)" not in state
    # geometry stays out of the symbolic state
    assert not any(f.startswith(("(width-of-object", "(m03")) for f in state)


def test_state_holds_the_robot_its_arms_and_where_it_starts(paper_kb):
    amigo = facts(paper_kb, AMIGO)
    assert {
        "(robot amigo-robot1)",
        "(robot-at amigo-robot1 start-region)",
        "(arm amigo-arm-left)",
        "(arm-of amigo-arm-left amigo-robot1)",
        "(arm-of amigo-arm-right amigo-robot1)",
        "(arm-parked amigo-arm-right)",
        "(gripper-state amigo-arm-left object-state-closed)",
    } <= amigo
    assert not any(f.startswith("(tray") for f in amigo)
    cob = facts(paper_kb, COB)
    assert {
        "(arm-of cobarm cob3-4-robot1)",
        "(tray-of cobtray cob3-4-robot1)",
        "(tray-config cobtray tray-down)",
    } <= cob
    model = robot_model(paper_kb, URIRef(COB))
    assert [str(a).rsplit("#")[1] for a in model.arms] == ["cobarm"] and len(model.trays) == 1


def test_names_follow_the_readme_rule():
    assert name_symbol("http://x#inReachOf") == "in-reach-of"
    assert name_symbol("http://x#Bed-PieceOfFurniture") == "bed-piece-of-furniture"
    assert name_symbol("http://x#on-Physical") == "on-physical"


def test_cob_domain_has_the_tray_and_amigo_domain_has_not(paper_kb):
    amigo = compile_domain(paper_kb, URIRef(AMIGO)).spec.text()
    cob = compile_domain(paper_kb, URIRef(COB)).spec.text()
    assert "(:operator (!put-on-tray ?arm ?object ?tray)" in cob and "!put-on-tray" not in amigo
    # the platform method replaces the common one: one free-arm-for-grasping method each
    assert cob.count("(:method (free-arm-for-grasping ?robot)") == 1
    assert "put-held-object-on-tray" in cob and "put-held-object-on-tray" not in amigo
    # axioms, :first, or, not all reach the text
    assert "(:- (reachable-from ?region ?thing)" in amigo
    assert "(:first (arm-of ?arm ?robot) (hand-empty ?arm))" in amigo
    assert "(or (adjacent-to ?a ?b) (door-between ?a ?b ?door))" in amigo
    assert "(not (visited ?mid))" in amigo


def test_only_readme_operators_are_used(paper_kb):
    allowed = {
        "!move-to",
        "!move-arm-to",
        "!change-gripper-state",
        "!grasp",
        "!release",
        "!press-button",
        "!park-arm",
        "!move-tray",
        "!put-on-tray",
        "!take-from-tray",
    }
    for robot in (AMIGO, COB):
        spec = compile_domain(paper_kb, URIRef(robot)).spec
        primitive = {o.head.name for o in spec.operators if not o.head.name.startswith("!!")}
        assert primitive <= allowed
        heads = {o.head.name: len(o.head.args) for o in spec.operators}
        assert heads["!move-to"] == 3 and heads["!release"] == 3 and heads["!press-button"] == 2


ANNOTATION = """
@prefix : <http://example.org/a#> .
@prefix plan: <http://roboearth-deliberation.org/kb/plan.owl#> .
:v a plan:Variable ; plan:variableName "x" .
:M a plan:Method ; plan:hasHead [ plan:predicateName "do-it" ; plan:hasArguments ( :v ) ] ;
   plan:hasBranches ( [ plan:branchName "only" ; plan:hasSubtasks ( [ plan:predicateName "!fly" ; plan:hasArguments ( :v ) ] ) ] ) .
"""


def test_a_subtask_without_operator_is_named_with_its_method():
    kb = Knowledge(Graph().parse(data=ANNOTATION, format="turtle"))
    with pytest.raises(
        AnnotationError, match=r"http://example.org/a#M branch only: subtask \(!fly \.\.\.\) has no operator"
    ):
        compile_domain(kb, URIRef("http://example.org/a#robot"))


def test_a_method_without_head_is_named():
    kb = Knowledge(
        Graph().parse(
            data=ANNOTATION.replace('plan:hasHead [ plan:predicateName "do-it" ; plan:hasArguments ( :v ) ] ;', ""),
            format="turtle",
        )
    )
    with pytest.raises(AnnotationError, match=r"a#M: has no plan:hasHead"):
        compile_domain(kb, URIRef("http://example.org/a#robot"))


def test_an_operator_cost_that_is_not_a_number_is_named(paper_sources):
    # a hand-edited annotation with plan:hasCost "cheap" used to crash compile_domain with a bare
    # ValueError (a traceback from python -m planner instantiate, a 500 on the site)
    common = next(s for s in paper_sources if s.name.endswith("htn-common.owl"))
    text = common.data.decode()
    edited = text.replace(
        "htn:MoveTo a plan:Operator ; plan:implementsAction core:MovingTheBase ; plan:hasCost 1.0 ;",
        'htn:MoveTo a plan:Operator ; plan:implementsAction core:MovingTheBase ; plan:hasCost "cheap" ;',
    )
    assert edited != text
    graphs = [Graph().parse(data=edited, format="turtle")]
    graphs += [
        Graph().parse(data=s.data, format="xml" if s.data.lstrip().startswith(b"<") else "turtle")
        for s in paper_sources
        if s is not common
    ]
    kb = Knowledge.merge(graphs)
    with pytest.raises(AnnotationError, match=r"htn-common.owl#MoveTo: plan:hasCost 'cheap' is not a number"):
        compile_domain(kb, URIRef(AMIGO))
