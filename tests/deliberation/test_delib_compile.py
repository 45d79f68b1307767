"""Semantic map + SRDL -> initial state; plan-ontology annotations -> the planner's SHOP2 domain."""

from __future__ import annotations

import pytest
from rdflib import Graph, URIRef

from planner.deliberation.annotations import compile_domain
from planner.deliberation.errors import AnnotationError
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.world_state import build_initial_state, name_symbol, robot_model
from planner.shop import Operator, Problem, TaskAtom, TaskList, UnboundVariableError, prepare, write_domain
from planner.shop.terms import Var, format_term
from tests.paper import AMIGO, COB
from tests.paper import WORLD as WORLD_MAP


def facts(kb, robot):
    return {format_term(f) for f in build_initial_state(kb, URIRef(robot), URIRef(WORLD_MAP)).facts}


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
    amigo = write_domain(compile_domain(paper_kb, URIRef(AMIGO)).domain)
    cob = write_domain(compile_domain(paper_kb, URIRef(COB)).domain)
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
        domain = compile_domain(paper_kb, URIRef(robot)).domain
        primitive = {o.name for o in domain.operators if not o.internal}
        assert primitive <= allowed
        arity = {o.name: len(o.head) - 1 for o in domain.operators}
        assert arity["!move-to"] == 3 and arity["!release"] == 3 and arity["!press-button"] == 2


def test_annotations_become_the_planners_own_model(paper_kb):
    """Built directly as planner.shop objects: heads and atoms are tuples, variables are ?-named Vars,
    and every element names the annotation it came from."""
    domain = compile_domain(paper_kb, URIRef(AMIGO)).domain
    move = domain.operator("!move-to")
    assert isinstance(move, Operator) and move.head == ("!move-to", Var("?robot"), Var("?from"), Var("?to"))
    assert move.precondition == (("robot-at", Var("?robot"), Var("?from")), ("passable", Var("?from"), Var("?to")))
    assert move.delete == (("robot-at", Var("?robot"), Var("?from")),) and move.cost == 1.0
    assert move.origin and move.origin.endswith("htn-common.owl#MoveTo")
    assert all(m.origin for m in domain.methods) and all(a.origin for a in domain.axioms)


ANNOTATION = """
@prefix : <http://example.org/a#> .
@prefix plan: <http://roboearth-deliberation.org/kb/plan.owl#> .
:v a plan:Variable ; plan:variableName "x" .
:M a plan:Method ; plan:hasHead [ plan:predicateName "do-it" ; plan:hasArguments ( :v ) ] ;
   plan:hasBranches ( [ plan:branchName "only" ;
                        plan:hasSubtasks ( [ plan:predicateName "!fly" ; plan:hasArguments ( :v ) ] ) ] ) .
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


def test_what_the_planner_refuses_is_named_by_the_annotations_iri():
    """The domain is never written out and read back, so there is no line to point at: the planner's
    own checks name the annotation instead (here an add effect with a variable nothing binds)."""
    flying = ANNOTATION + (
        ':w a plan:Variable ; plan:variableName "where" .\n'
        ':Fly a plan:Operator ; plan:hasHead [ plan:predicateName "!fly" ; plan:hasArguments ( :v ) ] ;\n'
        '   plan:hasAddEffects ( [ plan:predicateName "at" ; plan:hasArguments ( :v :w ) ] ) .\n'
    )
    domain = compile_domain(Knowledge(Graph().parse(data=flying, format="turtle")), URIRef(AMIGO)).domain
    problem = Problem("p", domain.name, (), TaskList(True, (TaskAtom("do-it", ("me",)),)))
    with pytest.raises(UnboundVariableError, match=r"\?where .* in operator !fly \(http://example.org/a#Fly\)"):
        prepare(domain, problem)
