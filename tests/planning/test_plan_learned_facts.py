"""Learned facts back into the knowledge base (issue 11 item 5, issue 13 item 7): a real simulation of
the paper's plan saved from the simulation page as a revision of the map's overlay (with the run's
provenance), planning with the map reading that overlay (the plan run records it) and its simulation
building the world from it; a robot's execution report saving its facts over the API (opt-in); readers
refused; bad facts stored nowhere."""

from __future__ import annotations

import json

import pytest
from django.contrib.auth import get_user_model
from django.core.exceptions import PermissionDenied
from django.urls import reverse
from rdflib import RDF, URIRef
from rest_framework.test import APIClient

from roboearth_web.api.services import robot_token_create
from roboearth_web.knowledge.exceptions import InvalidInputError
from roboearth_web.knowledge.models import Revision
from roboearth_web.knowledge.overlays import PLAN, PROV, map_overlay_for, map_overlay_save
from roboearth_web.knowledge.services import revision_graph, role_grant
from roboearth_web.planning.learned import (
    execution_report_facts_save,
    plan_run_environment_graph,
    run_iri,
    simulation_facts_save,
)
from roboearth_web.planning.models import ExecutionReport, SimulationRun
from roboearth_web.planning.services import plan_run_create, simulation_run_create
from roboearth_web.robot_client import RobotClient
from simulator.semantic_map import semantic_map_from_graph
from tests.paper import AMIGO, COB, KB, TASK, WORLD

pytestmark = pytest.mark.django_db
DROP_OFF = {"toLocation": KB + "paper-world.owl#bed1-top"}
MAP = KB + "paper-world.owl#"


@pytest.fixture
def simulated(paper_documents, owner):
    """The paper's Amigo plan, planned on the knowledge base and simulated (a real PyBullet run)."""
    run = plan_run_create(task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner)
    assert run.executable and "overlay" not in {r["role"] for r in run.revisions}
    sim = simulation_run_create(plan_run=run, user=owner)
    assert sim.success
    return run, sim


def test_a_simulation_saved_to_the_overlay_is_read_by_the_next_plan_and_simulation(
    simulated, paper_documents, owner, client
):
    run, sim = simulated
    world = paper_documents["paper-world"]
    revision = simulation_facts_save(user=owner, simulation_run=sim)
    overlay = map_overlay_for(world)
    assert overlay is not None and overlay.current_revision == revision and revision.number == 1
    assert f"simulation run {sim.pk}" in revision.message and "drive time(s)" in revision.message
    g = revision_graph(revision)
    drives = set(g.subjects(RDF.type, PLAN.MeasuredDuration))
    measured = {
        (str(g.value(d, PLAN.fromRegion)), str(g.value(d, PLAN.toRegion))): float(g.value(d, PLAN.seconds))
        for d in drives
    }
    for step in sim.report["steps"]:
        if step["step"][0] == "!move-to" and step["step"][2] != step["step"][3]:
            key = (MAP + step["step"][2], MAP + step["step"][3])
            assert key in measured  # every drive of the run, averaged per pair of regions
    first = next(s for s in sim.report["steps"] if s["step"][0] == "!move-to")
    assert measured[(MAP + first["step"][2], MAP + first["step"][3])] > 0
    assert all(g.value(d, PROV.wasGeneratedBy) == URIRef(run_iri("simulation", sim.pk)) for d in drives)

    # the next plan for the map reads the overlay, and says so
    second = plan_run_create(task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner)
    roles = {(r["slug"], r["number"]): r["role"] for r in second.revisions}
    assert roles[(overlay.slug, revision.number)] == "overlay"
    assert second.executable and len(second.plans) == len(run.plans)  # the paper's outcome is unchanged
    client.force_login(owner)
    assert "(overlay)" in client.get(reverse("planning:run-detail", args=[second.pk])).content.decode()
    # ... and its world is the map with the overlay: the drink where the run left it
    environment = next(r for r in second.revisions if r["role"] == "environment")
    map_revision = Revision.objects.get(document__slug=environment["slug"], number=environment["number"])
    seen = sim.report["perceived"]["coke1"]["position"]
    after = semantic_map_from_graph(plan_run_environment_graph(second, map_revision))
    assert after.objects["coke1"].pose.position == pytest.approx(tuple(seen), abs=1e-4)
    before = semantic_map_from_graph(plan_run_environment_graph(run, map_revision))
    assert before.objects["coke1"].pose.position != pytest.approx(tuple(seen), abs=1e-2)


def test_the_simulation_page_saves_for_editors_and_refuses_readers(simulated, paper_documents, owner, client):
    _, sim = simulated
    world = paper_documents["paper-world"]
    url = reverse("planning:simulation-facts-save", args=[sim.pk])
    reader = get_user_model().objects.create_user("reader", password="pw-reader-1")
    client.force_login(reader)
    page = client.get(reverse("planning:simulation-detail", args=[sim.pk])).content.decode()
    assert "This run measured" in page and "Save measured facts to the map" not in page
    assert "You may not change this map" in page
    assert client.post(url, {"include": ["durations"]}).status_code == 403
    with pytest.raises(PermissionDenied):
        simulation_facts_save(user=reader, simulation_run=sim)
    assert map_overlay_for(world) is None
    client.logout()
    assert client.post(url).status_code == 302 and map_overlay_for(world) is None  # to the login page

    client.force_login(owner)
    page = client.get(reverse("planning:simulation-detail", args=[sim.pk])).content.decode()
    assert "Save measured facts to the map&#x27;s overlay" in page or "Save measured facts to the map's overlay" in page
    nothing = client.post(url, {"message": "x"})  # no kind of facts chosen
    assert nothing.status_code == 400 and "choose what to save" in nothing.content.decode()
    assert map_overlay_for(world) is None
    response = client.post(url, {"include": ["durations", "doors"], "message": "drives of the paper plan"})
    overlay = map_overlay_for(world)
    assert response.status_code == 302
    assert response["Location"] == reverse("pages:revision-detail", args=[overlay.slug, 1])
    g = revision_graph(overlay.current_revision)
    assert set(g.subjects(RDF.type, PLAN.MeasuredDuration))
    assert not list(g.subjects(PLAN.observedOpenFor, None))  # the door was still open when the run ended
    assert not list(g.objects(None, URIRef("http://ias.cs.tum.edu/kb/knowrob.owl#objectActedOn")))  # poses not chosen
    assert overlay.current_revision.message.startswith("drives of the paper plan")
    # an editor of the map may save to the overlay the owner made; a viewer may not
    editor = get_user_model().objects.create_user("editor", password="pw-editor-1")
    role_grant(document=world, user=editor, role="editor", granted_by=owner)
    role_grant(document=overlay, user=editor, role="editor", granted_by=owner)
    second = simulation_facts_save(user=editor, simulation_run=sim, include=["poses"])
    assert second.number == 2 and second.author == editor
    assert list(revision_graph(second).subjects(RDF.type, PLAN.MeasuredDuration))  # the drives stay


def test_user_corrections_survive_a_new_save(simulated, paper_documents, owner):
    _, sim = simulated
    world = paper_documents["paper-world"]
    first = simulation_facts_save(user=owner, simulation_run=sim, include=["durations"])
    ns = world.ontology_iri.replace(".owl", "-overlay.owl") + "#"
    map_overlay_save(
        user=owner,
        map_document=world,
        turtle=f'<{MAP}door1> <{PLAN}observedOpenFor> "40.5"^^<http://www.w3.org/2001/XMLSchema#decimal> .\n'
        f'<{ns}checked> <http://www.w3.org/2000/01/rdf-schema#label> "door checked by hand" .',
        provenance={"run": "urn:x-person:owner", "label": "a person's correction"},
        message="measured the door by hand",
    )
    third = simulation_facts_save(user=owner, simulation_run=sim, include=["poses"])
    assert (first.number, third.number) == (1, 3)
    g = revision_graph(third)
    assert float(g.value(URIRef(MAP + "door1"), PLAN.observedOpenFor)) == 40.5
    assert str(g.value(URIRef(ns + "checked"), URIRef("http://www.w3.org/2000/01/rdf-schema#label"))) == (
        "door checked by hand"
    )
    assert set(g.subjects(RDF.type, PLAN.MeasuredDuration))


def test_a_robots_report_saves_its_facts_over_the_api_when_asked(paper_documents, owner):
    _, token = robot_token_create(user=owner, name="cob3-4 in the lab")
    robot = APIClient()
    robot.credentials(HTTP_AUTHORIZATION=f"Token {token}")
    run = plan_run_create(task_iri=TASK, robot_iri=COB, environment_iri=WORLD, params=DROP_OFF, user=owner)
    steps = run.plans[run.chosen]["steps"]
    drive = next(k for k, s in enumerate(steps, 1) if s[0] == "!move-to")
    report = {
        "steps": [{"step": k, "outcome": "succeeded", "duration": 6.5 if k == drive else 2.0} for k in range(1, 4)],
        "observed_facts": [["door-open-for", "door1", "43.5"], ["on", "coke1", "bed1-top"]],
    }
    url = f"/api/plans/{run.pk}/reports/"
    plain = robot.post(url, report, format="json")
    assert plain.status_code == 201 and "overlay_revision" not in plain.json()
    assert map_overlay_for(paper_documents["paper-world"]) is None  # not asked: nothing saved
    # the robot client (roboearth_web/robot_client.py) asks for it with save_facts
    client = RobotClient("http://testserver", token)
    sent = []

    def through_the_test_client(method, path, body=None, **_):
        sent.append(body)
        answer = robot.generic(method, path, json.dumps(body), content_type="application/json")
        return answer.status_code, dict(answer.headers), answer

    client.request = through_the_test_client
    saved = client.report(run.pk, **report, save_facts=True)
    assert sent[-1]["save_facts"] is True
    assert saved.status_code == 201, saved.content
    overlay = map_overlay_for(paper_documents["paper-world"])
    assert saved.json()["overlay_revision"] == {"document": overlay.slug, "number": 1}
    g = revision_graph(overlay.current_revision)
    assert float(g.value(URIRef(MAP + "door1"), PLAN.observedOpenFor)) == 43.5
    (duration,) = set(g.subjects(RDF.type, PLAN.MeasuredDuration))
    assert float(g.value(duration, PLAN.seconds)) == 6.5
    assert str(g.value(duration, PLAN.fromRegion)) == MAP + steps[drive - 1][2]
    report_id = saved.json()["id"]
    assert g.value(duration, PROV.wasGeneratedBy) == URIRef(run_iri("execution-report", report_id))
    # bad facts: a 400 naming save_facts, and no report and no revision stored
    count = ExecutionReport.objects.count()
    bad = robot.post(
        url, report | {"save_facts": True, "observed_facts": [["door-open-for", "door1", "-3"]]}, format="json"
    )
    assert bad.status_code == 400 and bad.json()["field"] == "save_facts" and "negative" in bad.json()["detail"]
    unknown = robot.post(
        url, report | {"save_facts": True, "observed_facts": [["door-open-for", "door9", "3"]]}, format="json"
    )
    assert unknown.status_code == 400 and "door9" in unknown.json()["detail"]
    assert ExecutionReport.objects.count() == count and overlay.revisions.count() == 1
    # a reader may report but not save facts
    reader = get_user_model().objects.create_user("reader", password="pw-reader-1")
    _, reader_token = robot_token_create(user=reader, name="visitor")
    visitor = APIClient()
    visitor.credentials(HTTP_AUTHORIZATION=f"Token {reader_token}")
    refused = visitor.post(url, report | {"save_facts": True}, format="json")
    assert refused.status_code == 403 and ExecutionReport.objects.count() == count
    with pytest.raises(PermissionDenied):
        execution_report_facts_save(user=reader, report=ExecutionReport.objects.get(pk=report_id))


def test_a_simulation_that_measured_nothing_saves_nothing(simulated, paper_documents, owner):
    _, sim = simulated
    sim.report = {**sim.report, "steps": [], "door_events": [], "perceived": {}}
    SimulationRun.objects.filter(pk=sim.pk).update(report=sim.report)
    with pytest.raises(InvalidInputError, match="measured nothing to save"):
        simulation_facts_save(user=owner, simulation_run=sim)
    assert map_overlay_for(paper_documents["paper-world"]) is None


def test_the_next_plan_uses_the_measured_drive_times(simulated, paper_documents, owner):
    """End to end with time-aware planning (planner/deliberation/timing.py): the drive times a
    simulation measured, saved to the overlay, are the durations the next plan is scheduled with."""
    _, sim = simulated
    revision = simulation_facts_save(user=owner, simulation_run=sim, include=["durations"])
    g = revision_graph(revision)
    measured = {
        (str(g.value(d, PLAN.fromRegion)).rpartition("#")[2], str(g.value(d, PLAN.toRegion)).rpartition("#")[2]): float(
            g.value(d, PLAN.seconds)
        )
        for d in g.subjects(RDF.type, PLAN.MeasuredDuration)
    }
    second = plan_run_create(task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner)
    timing = second.result.get("timing")
    assert timing, "time-aware planning reports the durations it planned with"
    drives = {(d["from"], d["to"]): d for d in timing["drives"]}
    used = [pair for pair in measured if pair in drives]
    assert used, (measured, drives)
    for pair in used:
        assert drives[pair]["source"].startswith("measured") and drives[pair]["seconds"] == pytest.approx(
            measured[pair], abs=1e-3
        )
    chosen = second.plans[second.chosen]
    scheduled = [
        (tuple(step[2:4]), end - start)
        for step, (start, end) in zip(chosen["steps"], chosen["times"])
        if step[0] == "!move-to"
    ]
    assert scheduled and all(seconds == pytest.approx(measured[pair], abs=2e-3) for pair, seconds in scheduled)
