"""Facts learned from real simulations of the paper's plans (simulator/learned_facts.py): drive times
between the map's regions, the door's observed open time, and the poses passive perception saw,
written so that the next world (and plan) built from the map and these facts sees them."""

from __future__ import annotations

import math

import pytest
import rdflib
from rdflib import RDF, URIRef

from simulator.errors import SemanticMapError
from simulator.learned_facts import (
    KNOWROB,
    PLAN,
    LearnedFactsError,
    learned_facts,
    map_symbols,
    resting_sightings,
    robot_report_data,
)
from simulator.owl_files import read_owl_file
from simulator.semantic_map import semantic_map_from_graph

WORLD = "http://roboearth-deliberation.org/kb/paper-world.owl#"
NS = "http://example.org/overlay.owl#"
AMIGO = "http://roboearth-deliberation.org/kb/amigo.owl#amigo-robot1"


@pytest.fixture(scope="module")
def world_graph(paper_world) -> rdflib.Graph:
    return read_owl_file(paper_world, what="semantic map", error=SemanticMapError)


@pytest.fixture(scope="module")
def world_map(world_graph):
    return semantic_map_from_graph(world_graph, "paper-world")


def test_drive_times_are_the_done_drives_of_the_run_averaged_per_pair(plan_runs, world_graph, world_map):
    report = plan_runs.run("amigo", "amigo-paper-plan.json")
    assert report.success
    facts = learned_facts(report, map_symbols(world_graph), robot_iri=AMIGO, semantic_map=world_map)
    expected: dict[tuple[str, str], list[float]] = {}
    for step in report.steps:
        if step.step[0] == "!move-to":
            expected.setdefault((WORLD + step.step[2], WORLD + step.step[3]), []).append(step.sim_time)
    assert len(expected) >= 4  # the paper's plan drives between five regions
    got = {(d.source, d.target): d for d in facts.drives}
    assert set(got) == set(expected)
    for key, samples in expected.items():
        assert got[key].seconds == pytest.approx(sum(samples) / len(samples), abs=1e-3)  # ms, as reports
        assert got[key].samples == len(samples) and got[key].robot == AMIGO
        assert got[key].seconds > 0
    g = facts.graph(NS, observed_at=1_765_900_000.0)
    durations = set(g.subjects(RDF.type, PLAN.MeasuredDuration))
    assert len(durations) == len(expected)
    for node in durations:
        assert str(g.value(node, PLAN.operator)) == "!move-to"
        key = (str(g.value(node, PLAN.fromRegion)), str(g.value(node, PLAN.toRegion)))
        assert float(g.value(node, PLAN.seconds)) == pytest.approx(got[key].seconds, abs=5e-4)
        assert g.value(node, PLAN.seconds).datatype == rdflib.XSD.decimal
        assert g.value(node, PLAN.measuredWith) == URIRef(AMIGO)


def test_the_moved_drink_is_perceived_where_it_ended_and_the_next_world_sees_it(plan_runs, world_graph, world_map):
    report = plan_runs.run("amigo", "amigo-paper-plan.json")
    facts = learned_facts(report, map_symbols(world_graph), robot_iri=AMIGO, semantic_map=world_map)
    by_object = {p.object: p for p in facts.poses}
    # only what moved: the drink (and the symbolic pose in its centre); the furniture was seen in place
    assert set(by_object) == {WORLD + "coke1", WORLD + "coke1-pose"}
    assert any("seen where the map has them" in n for n in facts.notes)
    seen = resting_sightings(report)["coke1"]
    coke = by_object[WORLD + "coke1"]
    assert coke.pose.position == pytest.approx(tuple(seen["position"]))
    bed = world_map.objects["bed1"].pose.position
    assert math.dist(coke.pose.position[:2], bed[:2]) < 1.1  # on the bed, far from the cabinet
    # the last sighting is after the release, not while the hand carried it
    release = next(s for s in report.steps if s.step[0] == "!release")
    assert seen["time"] >= release.started_at + release.sim_time - 1e-6
    # written the map's way: the simulator reading map + facts puts the drink there
    g = facts.graph(NS, observed_at=1_765_900_000.0)
    perception = next(g.subjects(KNOWROB.objectActedOn, URIRef(WORLD + "coke1")))
    assert (perception, RDF.type, KNOWROB.SemanticMapPerception) in g
    assert (g.value(perception, KNOWROB.eventOccursAt), RDF.type, KNOWROB.RotationMatrix3D) in g
    merged = rdflib.Graph()
    for triple in world_graph:
        merged.add(triple)
    for triple in g:
        merged.add(triple)
    after = semantic_map_from_graph(merged, "paper-world + learned")
    assert after.objects["coke1"].pose.position == pytest.approx(coke.pose.position, abs=1e-5)
    assert after.symbolic_poses["coke1-pose"].pose.position[:2] == pytest.approx(coke.pose.position[:2], abs=1e-3)
    assert after.objects["cabinet1"].pose == world_map.objects["cabinet1"].pose


def test_the_doors_open_time_is_measured_when_it_closed_during_the_run(plan_runs, world_graph, world_map):
    open_report = plan_runs.run("amigo", "amigo-paper-plan.json")
    facts = learned_facts(open_report, map_symbols(world_graph), semantic_map=world_map)
    assert facts.door_open_for == ()  # the run ended with the door still open
    assert any("door1 was still open" in n for n in facts.notes)
    closed = plan_runs.run("cob3-4", "cob-waits-too-long.json")  # waits until the door closes again
    events = {e["event"]: e["time"] for e in closed.door_events}
    facts = learned_facts(closed, map_symbols(world_graph), semantic_map=world_map)
    assert facts.door_open_for == ((WORLD + "door1", pytest.approx(events["closed"] - events["open"], abs=1e-3)),)
    # the map says 45 s from the press; the simulator's door stays that long, closing takes as long as opening
    assert facts.door_open_for[0][1] == pytest.approx(world_map.doors["door1"].stays_open_for, abs=0.5)
    g = facts.graph(NS)
    assert float(g.value(URIRef(WORLD + "door1"), PLAN.observedOpenFor)) == pytest.approx(facts.door_open_for[0][1])
    # the failed drive is no measurement; the drives done before it are
    failed = closed.failed_step
    assert failed is not None and failed.step[0] == "!move-to"
    assert (WORLD + failed.step[2], WORLD + failed.step[3]) not in {(d.source, d.target) for d in facts.drives}


def test_the_stored_report_gives_the_same_facts(plan_runs, world_graph, world_map):
    report = plan_runs.run("cob3-4", "cob-paper-plan.shop")
    direct = learned_facts(report, map_symbols(world_graph), semantic_map=world_map)
    stored = report.to_dict() | {"perceived": resting_sightings(report)}
    assert learned_facts(stored, map_symbols(world_graph), semantic_map=world_map) == direct
    # the tray carried the drink: no sighting while it was on the tray counts
    assert {p.object for p in direct.poses} == {WORLD + "coke1", WORLD + "coke1-pose"}


def _report(**step):
    base = {"step": ["!move-to", "amigo-robot1", "start-region", "button1-reachable-space"], "outcome": "done"}
    return {"steps": [base | step]}


@pytest.mark.parametrize(
    "report, message",
    [
        (_report(sim_time="fast"), "not a number of seconds"),
        (_report(sim_time=-2.0), "negative"),
        (_report(sim_time=float("nan")), "finite"),
        (_report(sim_time=None), "not a number"),
        (_report(sim_time=3.0, step=["!move-to", "amigo-robot1", "start-region", "nowhere"]), "not a region"),
        ({"steps": "all of them"}, "no list of steps"),
        ({"steps": [], "door_events": [{"door": "door1", "event": "open", "time": -1}]}, "negative"),
        ({"steps": [], "perceived": {"coke1": {"position": [1, 2]}}}, "position"),
        ({"steps": [], "perceived": {"coke1": {"position": [1, 2, "x"]}}}, "not made of numbers"),
        ({"steps": [], "perceived": {"coke1": {"position": [1, 2, 3], "orientation": [0, 0, 0, 0]}}}, "not a rotation"),
        ({"steps": [], "perceived": {"mystery9": {"position": [1, 2, 3]}}}, "no IRI"),
    ],
)
def test_bad_reports_are_refused_with_a_clear_error(world_graph, world_map, report, message):
    with pytest.raises(LearnedFactsError, match=message):
        learned_facts(report, map_symbols(world_graph), semantic_map=world_map)


def test_a_robots_report_is_read_the_same_way(world_graph, world_map):
    steps = [
        {
            "step": 1,
            "action": ["!move-to", "amigo-robot1", "start-region", "button1-reachable-space"],
            "outcome": "succeeded",
            "duration": 9.5,
        },
        {"step": 2, "action": ["!press-button", "amigo-arm-left", "button1"], "outcome": "succeeded", "duration": 4.0},
        {
            "step": 3,
            "action": ["!move-to", "amigo-robot1", "button1-reachable-space", "door1-east-space"],
            "outcome": "failed",
            "duration": 2.0,
        },
    ]
    observed = [
        ["object-pose", "coke1", "11", "2.4", "0.66", "0", "0", "0", "1"],
        ["door-open-for", "door1", "44"],
        ["on", "coke1", "bed1-top"],
    ]
    data = robot_report_data(steps, observed)
    facts = learned_facts(data, map_symbols(world_graph), semantic_map=world_map)
    assert [(d.source, d.target, d.seconds) for d in facts.drives] == [
        (WORLD + "start-region", WORLD + "button1-reachable-space", 9.5)
    ]
    assert facts.door_open_for == ((WORLD + "door1", 44.0),)
    assert facts.poses[0].object == WORLD + "coke1" and facts.poses[0].pose.position == (11.0, 2.4, 0.66)
    assert any("not measurements" in n for n in facts.notes)
    with pytest.raises(LearnedFactsError, match="negative"):
        robot_report_data([steps[0] | {"duration": -1}], [])
    with pytest.raises(LearnedFactsError, match="object-pose, OBJECT"):
        robot_report_data([], [["object-pose", "coke1", "1"]])
    with pytest.raises(LearnedFactsError, match="not a number"):
        robot_report_data([], [["door-open-for", "door1", "long"]])
