"""Recipe -> task network: sub-actions ordered by their PartialOrdering-Strict constraints, clear
errors for cycles and dangling references, parameters bound through the variable mappings."""

from __future__ import annotations

import pytest
from rdflib import Graph, URIRef

from planner.deliberation.annotations import compile_domain
from planner.deliberation.errors import AnnotationError, ParameterError, RecipeStructureError, UnannotatedActionsError
from planner.deliberation.knowledge import Knowledge
from planner.deliberation.pipeline import resolve_params, task_text
from planner.deliberation.recipes import ordered_sub_actions, task_network
from planner.deliberation.world_state import build_initial_state
from tests.paper import AMIGO, COB, PARAMS, TASK
from tests.paper import WORLD as WORLD_MAP

HEADER = """
@prefix : <http://example.org/r#> .
@prefix knowrob: <http://ias.cs.tum.edu/kb/knowrob.owl#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
"""


def recipe(orderings: str, subs=("A", "B", "C")) -> Knowledge:
    restr = " ,\n".join(
        f"[ a owl:Restriction ; owl:onProperty knowrob:subAction ; owl:someValuesFrom :{s} ]" for s in subs
    )
    names = [o.split()[0] for o in orderings.strip().splitlines() if o.strip()]
    order_restr = "".join(
        f" ,\n [ a owl:Restriction ; owl:onProperty knowrob:orderingConstraints ; owl:hasValue {n} ]" for n in names
    )
    text = HEADER + f":R rdfs:subClassOf {restr}{order_restr} .\n" + orderings
    return Knowledge(Graph().parse(data=text, format="turtle"))


def test_sub_actions_follow_the_ordering_constraints_not_the_document_order():
    kb = recipe("""
:o1 a knowrob:PartialOrdering-Strict ; knowrob:occursBeforeInOrdering :C ; knowrob:occursAfterInOrdering :A .
:o2 a knowrob:PartialOrdering-Strict ; knowrob:occursBeforeInOrdering :A ; knowrob:occursAfterInOrdering :B .
""")
    assert [str(s).rsplit("#")[1] for s in ordered_sub_actions(kb, URIRef("http://example.org/r#R"))] == ["C", "A", "B"]


def test_a_cycle_in_the_ordering_is_a_clear_error_naming_the_actions():
    kb = recipe("""
:o1 a knowrob:PartialOrdering-Strict ; knowrob:occursBeforeInOrdering :A ; knowrob:occursAfterInOrdering :B .
:o2 a knowrob:PartialOrdering-Strict ; knowrob:occursBeforeInOrdering :B ; knowrob:occursAfterInOrdering :A .
""")
    with pytest.raises(RecipeStructureError, match=r"cycle among A, B"):
        ordered_sub_actions(kb, URIRef("http://example.org/r#R"))


def test_an_ordering_that_names_no_sub_action_is_a_clear_error():
    kb = recipe("""
:o1 a knowrob:PartialOrdering-Strict ; knowrob:occursBeforeInOrdering :A ; knowrob:occursAfterInOrdering :Z .
""")
    with pytest.raises(
        RecipeStructureError, match=r"o1 refers to http://example.org/r#Z, which is not one of its sub-actions"
    ):
        ordered_sub_actions(kb, URIRef("http://example.org/r#R"))


def test_paper_recipe_orders_pick_carry_put(paper_kb):
    order = [str(s).rsplit("#")[1] for s in ordered_sub_actions(paper_kb, URIRef(TASK))]
    assert order == ["PickUpTheDrink", "CarryTheDrink", "PutDownTheDrink"]


def _network(kb, robot, params):
    state = build_initial_state(kb, URIRef(robot), URIRef(WORLD_MAP))
    domain = compile_domain(kb, URIRef(robot))
    members = [URIRef(i.iri) for i in state.symbols.values() if i.kind in ("object", "location")]
    return task_network(
        kb, URIRef(TASK), domain.links, robot=URIRef(robot), params=resolve_params(params), environment_members=members
    )


def test_parameters_reach_the_tasks_through_the_variable_mappings(paper_kb):
    tasks = [task_text(a) for a in _network(paper_kb, AMIGO, PARAMS)]
    assert tasks == [
        "(pick-up-object amigo-robot1 coke1)",
        "(carry-while-moving amigo-robot1 coke1 bed1-top)",
        "(put-down-object amigo-robot1 coke1 bed1-top)",
    ]


def test_the_only_drink_in_the_map_is_inferred_but_the_drop_off_must_be_given(paper_kb):
    tasks = [task_text(a) for a in _network(paper_kb, AMIGO, {"toLocation": "world:bed1-top"})]
    assert tasks[0] == "(pick-up-object amigo-robot1 coke1)"
    with pytest.raises(ParameterError, match=r"--param toLocation=IRI"):
        _network(paper_kb, AMIGO, {"objectActedOn": "world:coke1"})


def test_platform_methods_replace_common_ones_but_the_recipe_stays(paper_kb):
    amigo = _network(paper_kb, AMIGO, PARAMS)
    cob = _network(paper_kb, COB, PARAMS)
    assert [a.action for a in amigo] == [a.action for a in cob]
    assert amigo[2].method.endswith("htn-common.owl#PutDownMethod")
    assert cob[2].method.endswith("htn-cob3-4.owl#PutDownMethod")


def test_every_sub_action_nobody_annotated_is_named_in_one_error(paper_kb):
    text = (
        HEADER
        + """
:R rdfs:subClassOf [ a owl:Restriction ; owl:onProperty knowrob:subAction ; owl:someValuesFrom :Juggling ] ,
    [ a owl:Restriction ; owl:onProperty knowrob:subAction ; owl:someValuesFrom :Inner ] .
:Inner rdfs:subClassOf [ a owl:Restriction ; owl:onProperty knowrob:subAction ; owl:someValuesFrom :Whistling ] .
"""
    )
    kb = Knowledge(Graph().parse(data=text, format="turtle"))
    with pytest.raises(UnannotatedActionsError, match=r"2 action class\(es\) have no HTN method") as err:
        task_network(kb, URIRef("http://example.org/r#R"), (), robot=URIRef(AMIGO), params={})
    assert sorted(a.rsplit("#")[1] for a in err.value.actions) == ["Juggling", "Whistling"]  # the nested one too
    assert "Juggling" in str(err.value) and "Whistling" in str(err.value)
    assert isinstance(err.value, AnnotationError)
