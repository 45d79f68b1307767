"""The paper's outcomes, end to end through `instantiate`: OWL files -> capability check -> SHOP2
domain and problem -> all plans -> the shortest chosen -> CPL."""

from __future__ import annotations

import pytest
from cpl_checks import defined_before_use, sbcl_run_plan
from deliberation_data import FIXTURES, PIONEER
from rdflib import Graph
from rdflib.namespace import RDF

from planner.deliberation import Deliberation, KnowledgeSourceError, Source, UnknownIdentifierError, as_sources
from planner.deliberation.namespaces import CORE, expand
from planner.deliberation.pipeline import resolve_params
from planner.shop import find_plans, parse_domain, parse_problems
from tests.paper import AMIGO, COB, PARAMS, TASK
from tests.paper import WORLD as WORLD_MAP


@pytest.fixture(scope="module")
def deliberation():
    return Deliberation()


def actions(plan):
    return [s for s in plan.steps if not s[0].startswith("!!")]


def test_amigo_gets_exactly_two_plans_differing_only_in_the_arms(deliberation, paper_sources):
    result = deliberation.instantiate(TASK, AMIGO, WORLD_MAP, paper_sources, params=PARAMS)
    assert result.executable and len(result.plans) == 2 and result.chosen == 0
    first, second = (actions(p) for p in result.plans)
    swap = {"amigo-arm-left": "amigo-arm-right", "amigo-arm-right": "amigo-arm-left"}
    assert first != second
    assert [tuple(swap.get(a, a) for a in step) for step in first] == second
    # the paper's narrative: to the drink, pick it up with one arm, to the door, press the button
    # with the other arm, through the door to the drop-off, put the drink down
    names = [s[0] for s in first]
    grasp = next(s for s in first if s[0] == "!grasp")
    press = next(s for s in first if s[0] == "!press-button")
    release = next(s for s in first if s[0] == "!release")
    assert first[0] == ("!move-to", "amigo-robot1", "start-region", "cabinet1-reachable-space")
    assert grasp[1] != press[1] and release[1] == grasp[1] and release[2:] == ("coke1", "bed1-top")
    assert names.index("!grasp") < names.index("!press-button") < names.index("!release")
    at_button = first.index(("!move-to", "amigo-robot1", "start-region", "button1-reachable-space"))
    through = first.index(("!move-to", "amigo-robot1", "button1-reachable-space", "door1-east-space"))
    assert at_button < names.index("!press-button") < through
    assert "!put-on-tray" not in names


def test_care_o_bot_frees_its_only_arm_with_the_tray_for_the_button(deliberation, paper_sources):
    result = deliberation.instantiate(TASK, COB, WORLD_MAP, paper_sources, params=PARAMS)
    assert result.executable and result.chosen == 0
    steps = actions(result.chosen_plan)
    names = [s[0] for s in steps]
    assert {s[1] for s in steps if s[0] in ("!grasp", "!press-button", "!release")} == {"cobarm"}
    assert names.index("!grasp") < names.index("!put-on-tray") < names.index("!press-button")
    assert names.index("!press-button") < names.index("!take-from-tray") < names.index("!release")
    assert ("!move-tray", "cobtray", "tray-up") in steps
    assert ("!put-on-tray", "cobarm", "coke1", "cobtray") in steps
    # the tray rides through the door with the drink on it
    through = steps.index(("!move-to", "cob3-4-robot1", "button1-reachable-space", "door1-east-space"))
    assert names.index("!put-on-tray") < through < names.index("!take-from-tray")


def test_the_shortest_plan_is_chosen_by_actions_not_internal_steps(deliberation, paper_sources):
    result = deliberation.instantiate(TASK, AMIGO, WORLD_MAP, paper_sources, params=PARAMS)
    plan = result.chosen_plan
    assert plan.actions == len(actions(plan)) == 14 < len(plan.steps)
    assert plan.cost == 14.0  # internal operators cost nothing


def test_an_armless_robot_is_refused_with_the_missing_capabilities(deliberation, paper_sources):
    result = deliberation.instantiate(TASK, PIONEER, WORLD_MAP, paper_sources, params=PARAMS)
    out = result.to_dict()
    assert out["executable"] is False and out["plans"] == [] and out["chosen"] is None and out["cpl"] == ""
    assert sorted(m.rsplit("#")[1] for m in out["missing"]) == [
        "ArmComponent",
        "ArmMotionController",
        "GraspingCapability",
        "ManipulationEntity",
        "gripper_action",
        "move_arm",
    ]
    assert "lacks the capabilities GraspingCapability, gripper_action, move_arm" in result.explanation_text


def _world_without_the_door_passage() -> Source:
    g = Graph().parse(FIXTURES / "environment" / "paper-world.owl")
    for passage in list(g.subjects(RDF.type, CORE.DoorPassage)):
        g.remove((passage, None, None))
        g.remove((None, None, passage))
    return Source("paper-world-no-passage.ttl", g.serialize(format="turtle").encode(), "turtle")


def test_a_map_without_a_path_gives_no_plan_with_the_planners_explanation(deliberation, paper_sources):
    sources = [s for s in paper_sources if not s.name.endswith("paper-world.owl")] + [_world_without_the_door_passage()]
    result = deliberation.instantiate(TASK, AMIGO, WORLD_MAP, sources, params=PARAMS)
    assert result.report.executable  # the robot could, the map does not let it
    assert result.plans == () and result.chosen is None and not result.executable
    assert result.explanation is not None
    # picking the drink up is still possible; carrying it to the other area is what the map blocks
    assert result.explanation["failing_task"] == "(carry-while-moving amigo-robot1 coke1 bed1-top)"
    assert result.explanation_text.startswith("no plan: after (pick-up-object amigo-robot1 coke1)")
    assert "reach-free-arm-grasp" in result.explanation_text  # and the planner's own explanation follows
    assert result.to_dict()["explanation_text"] == result.explanation_text


def test_a_second_request_on_unchanged_knowledge_skips_parsing_and_compiling(paper_sources):
    d = Deliberation()
    cold = d.instantiate(TASK, COB, WORLD_MAP, paper_sources, params=PARAMS)
    warm = d.instantiate(TASK, COB, WORLD_MAP, paper_sources, params=PARAMS)
    assert not cold.cached and warm.cached
    assert "parse" in cold.timings and "compile" in cold.timings
    assert "parse" not in warm.timings and "compile" not in warm.timings
    assert warm.plans == cold.plans and warm.cpl == cold.cpl
    # a changed document is a different revision: compiled again
    edited = [
        Source(s.name, s.data + b"\n", s.format) if s.name.endswith("transport-drink.owl") else s for s in paper_sources
    ]
    assert not d.instantiate(TASK, COB, WORLD_MAP, edited, params=PARAMS).cached


def test_a_refused_request_is_refused_again_from_the_cache_with_the_same_message(paper_sources, monkeypatch):
    import planner.deliberation.pipeline as pipeline
    from planner.deliberation.errors import ParameterError

    calls = []
    real = pipeline.with_map_facts
    monkeypatch.setattr(pipeline, "with_map_facts", lambda *a, **k: calls.append(1) or real(*a, **k))
    d = Deliberation()
    wrong = {"knowrob:toLocation": "http://roboearth-deliberation.org/kb/paper-world.owl#coke1"}  # not a place
    with pytest.raises(ParameterError) as first:
        d.instantiate(TASK, COB, WORLD_MAP, paper_sources, params=wrong)
    with pytest.raises(ParameterError) as again:
        d.instantiate(TASK, COB, WORLD_MAP, paper_sources, params=wrong)
    assert str(again.value) == str(first.value) and again.value.report is not None
    assert len(calls) == 1  # the second refusal did none of the work
    d.clear()
    with pytest.raises(ParameterError):
        d.instantiate(TASK, COB, WORLD_MAP, paper_sources, params=wrong)
    assert len(calls) == 2


def test_sources_can_be_name_bytes_format_triples(deliberation, paper_sources):
    triples = [(s.name, s.data, None) for s in paper_sources]
    result = deliberation.instantiate(TASK, COB, WORLD_MAP, triples, params=PARAMS)
    assert result.executable


def test_progress_reports_each_stage(paper_sources):
    seen = []
    Deliberation().instantiate(
        TASK, AMIGO, WORLD_MAP, paper_sources, params=PARAMS, progress=lambda stage, _info: seen.append(stage)
    )
    assert [s for s in dict.fromkeys(seen)] == ["parse", "match", "compile", "plan", "cpl"]


def test_unknown_robot_iri_is_named(deliberation, paper_sources):
    with pytest.raises(
        UnknownIdentifierError, match=r"robot http://roboearth-deliberation.org/kb/amigo.owl#amigo-robot2"
    ):
        deliberation.instantiate(TASK, AMIGO[:-1] + "2", WORLD_MAP, paper_sources, params=PARAMS)


def test_malformed_owl_is_refused_with_its_line(deliberation, paper_sources, corpus_owl):
    bad = corpus_owl / "flavoi_roboearth__re_ontology_owl_cabinet_model.owl"
    with pytest.raises(KnowledgeSourceError, match=r"cabinet_model.owl:38"):
        deliberation.instantiate(
            TASK, AMIGO, WORLD_MAP, [*paper_sources, Source(str(bad), bad.read_bytes())], params=PARAMS
        )


@pytest.mark.parametrize("robot", [AMIGO, COB])
def test_the_cpl_of_both_robots_runs_in_sbcl_with_every_designator_bound(deliberation, paper_sources, robot):
    result = deliberation.instantiate(TASK, robot, WORLD_MAP, paper_sources, params=PARAMS)
    assert defined_before_use(result.cpl) == []
    run = sbcl_run_plan(result.cpl)
    assert run.returncode == 0, run.stdout + run.stderr
    assert len([line for line in run.stdout.splitlines() if line.startswith("STEP ")]) == result.chosen_plan.actions


def test_the_decomposition_tree_starts_from_the_recipes_three_tasks(deliberation, paper_sources):
    result = deliberation.instantiate(TASK, COB, WORLD_MAP, paper_sources, params=PARAMS)
    roots = result.tree["roots"]
    assert [r["task"][0] for r in roots] == ["pick-up-object", "carry-while-moving", "put-down-object"]
    assert roots[2]["branch"] == "from-tray"  # Care-O-bot's own put-down method, tray branch
    assert result.to_dict()["tasks"] == [
        "(pick-up-object cob3-4-robot1 coke1)",
        "(carry-while-moving cob3-4-robot1 coke1 bed1-top)",
        "(put-down-object cob3-4-robot1 coke1 bed1-top)",
    ]


@pytest.mark.parametrize("robot", [AMIGO, COB])
def test_the_shop2_text_is_an_export_the_planners_reader_reads_back_to_the_same_plans(
    deliberation, paper_sources, robot
):
    """The pipeline plans with planner.shop objects built from the OWL; the SHOP2 text it hands out
    (download, --shop-out) reads back, with planner.shop's reader, to the same domain and problem and
    the same plans."""
    result = deliberation.instantiate(TASK, robot, WORLD_MAP, paper_sources, params=PARAMS)
    planning = deliberation.compile(
        expand(TASK), expand(robot), expand(WORLD_MAP), as_sources(paper_sources), resolve_params(PARAMS), {}, _quiet
    )[0].planning
    assert planning is not None and result.domain_text == planning.domain_text
    domain = parse_domain(result.domain_text, "domain.lisp")
    (problem,) = parse_problems(result.problem_text, "problem.lisp")
    assert domain == planning.domain.domain and problem == planning.problem
    again = find_plans(domain, problem, which="all")
    assert [tuple(s.call() for s in p.steps) for p in again.plans] == [p.steps for p in result.plans]


def _quiet(stage, info):
    return None


def test_every_search_of_a_request_shares_one_deadline(paper_sources, monkeypatch):
    """On no plan, the search for the failing recipe task used to run once per prefix of the task
    list, each with the whole time limit.  Now the plan search, the explanation and the prefix
    searches of one request get the same deadline (the request's start plus its limit), and the
    prefixes are bisected: here 3 tasks, 2 prefix searches. Planning with time adds one search without
    time (the first plan, to say which door window, if any, it would miss), under the same deadline."""
    import planner.deliberation.pipeline as pipeline

    calls = []

    def recording(domain, problem, **options):
        calls.append((len(problem.tasks.items), options.get("deadline"), options.get("explain", True)))
        return find_plans(domain, problem, **options)

    monkeypatch.setattr(pipeline, "find_plans", recording)
    sources = [s for s in paper_sources if not s.name.endswith("paper-world.owl")] + [_world_without_the_door_passage()]
    result = Deliberation().instantiate(TASK, AMIGO, WORLD_MAP, sources, params=PARAMS, time_limit=60)
    assert result.explanation["failing_task"] == "(carry-while-moving amigo-robot1 coke1 bed1-top)"
    assert [(n, explain) for n, _, explain in calls] == [(3, True), (3, False), (1, False), (2, False)]
    deadlines = {deadline for _, deadline, _ in calls}
    assert len(deadlines) == 1 and None not in deadlines


def test_a_request_with_no_time_left_stops_at_the_limit_and_says_so(deliberation, paper_sources):
    """The limit covers the whole request: with none left when the search starts, the search stops at
    once, no failing task is searched for, and the text says that the limit, not the map, ended it."""
    result = deliberation.instantiate(TASK, COB, WORLD_MAP, paper_sources, params=PARAMS, time_limit=0)
    assert result.limit == "time" and result.plans == () and result.chosen is None
    assert "failing_task" not in result.explanation
    assert result.explanation_text.startswith("search stopped by its time limit before a plan was found.")
