"""Planning over the REST API as a robot does it, with the pages' read rules: request a plan (202 and
the job in Location), follow the job, read the plan run and its CPL and SHOP2 export, check
feasibility, simulate, report its own execution (stored, shown, counted); unknown and private ids are
the same 404; bad reports are a 400 that stores nothing; a dead broker is a 503."""

from __future__ import annotations

import json

import pytest
from rest_framework.test import APIClient

from roboearth_web.api.services import robot_token_create
from roboearth_web.jobs.models import Job
from roboearth_web.knowledge.services import document_update
from roboearth_web.planning.models import ExecutionReport, PlanRun, SimulationRun
from tests.factories import UserFactory
from tests.jobs.broker import dead_broker
from tests.paper import AMIGO, COB, KB, TASK, WORLD

pytestmark = pytest.mark.django_db(transaction=True)  # on_commit runs at once, as in a request
REQUEST = {"task": TASK, "robot": COB, "environment": WORLD, "params": {"toLocation": KB + "paper-world.owl#bed1-top"}}


def _client(user) -> APIClient:
    _, token = robot_token_create(user=user, name="cob3-4 in the lab")
    client = APIClient()
    client.credentials(HTTP_AUTHORIZATION=f"Token {token}")
    return client


@pytest.fixture
def robot(owner):
    return _client(owner)


def _plan(robot, **extra) -> dict:
    response = robot.post("/api/plans/", REQUEST | extra, format="json")
    assert response.status_code == 202, response.content
    assert response["Location"] == response.json()["links"]["self"]
    job = robot.get(response["Location"]).json()
    assert job["status"] == "succeeded", job  # the in-process worker ran it within the request
    return job


def test_a_robot_plans_over_the_api_and_reads_the_plan_run(robot, paper_documents):
    job = _plan(robot)
    assert job["kind"] == "plan" and job["progress"] == 1.0 and job["run_seconds"] is not None
    plan = robot.get(job["links"]["plan"]).json()
    assert plan["executable"] and plan["robot"] == COB and len(plan["plans"]) >= 1
    chosen = plan["plans"][plan["chosen"]]["steps"]
    assert ["!put-on-tray", "cobarm", "coke1", "cobtray"] in chosen
    assert plan["tree"]["roots"]
    run = PlanRun.objects.get(pk=plan["id"])
    assert {(r["slug"], r["number"], r["role"]) for r in plan["revisions"]} == {
        (r["slug"], r["number"], r["role"]) for r in run.revisions
    }
    roles = {r["slug"]: r["role"] for r in plan["revisions"]}
    assert roles["transport-drink"] == "task" and roles["paper-world"] == "environment"

    cpl = robot.get(plan["links"]["cpl"])
    assert cpl.status_code == 200 and cpl["Content-Type"].startswith("text/x-lisp")
    assert cpl.content.decode() == run.cpl and "(def-cram-function" in run.cpl
    domain = robot.get(plan["links"]["shop_domain"])
    assert domain["Content-Type"].startswith("text/plain") and domain.content.decode() == run.domain_text
    problem = robot.get(plan["links"]["shop_problem"])
    assert problem.content.decode() == run.problem_text and "(defproblem" in run.problem_text


def test_documents_to_read_are_passed_on_and_an_unknown_one_is_a_400_that_queues_nothing(robot, paper_documents):
    job = _plan(robot, use={"robot": "cob3-4", "annotation": ["htn-common", "htn-cob3-4"]})
    run = PlanRun.objects.get(pk=job["result"]["plan_run"])
    assert {r["slug"] for r in run.revisions if r["role"] == "annotation"} == {"htn-common", "htn-cob3-4"}

    wrong = robot.post("/api/plans/", REQUEST | {"use": {"robot": "amigo"}}, format="json")
    assert wrong.status_code == 400
    assert "does not define " + COB in wrong.json()["detail"]
    unknown = robot.post("/api/plans/", REQUEST | {"robot": KB + "nobody.owl#nobody"}, format="json")
    assert unknown.status_code == 400 and "no document in the knowledge base defines" in unknown.json()["detail"]
    assert Job.objects.count() == 1  # only the good request became a job


def test_unknown_and_private_ids_are_the_same_404(robot, paper_documents, owner):
    job = _plan(robot)
    run_id = job["result"]["plan_run"]
    document_update(document=paper_documents["cob3-4"], user=owner, is_public=False)
    stranger = _client(UserFactory(username="stranger"))
    for path, what in [
        (f"/api/plans/{run_id}/", f"plan run {run_id}"),
        (f"/api/plans/{run_id}/cpl", f"plan run {run_id}"),
        (f"/api/jobs/{job['id']}/", f"job {job['id']}"),
    ]:
        hidden = stranger.get(path)
        assert hidden.status_code == 404 and hidden.json() == {"detail": f"no {what} that you may see"}
        assert robot.get(path).status_code == 200  # the owner still sees it
    missing = stranger.get("/api/plans/999999/")
    assert missing.status_code == 404 and missing.json() == {"detail": "no plan run 999999 that you may see"}
    assert stranger.post(f"/api/plans/{run_id}/simulations/", {}, format="json").status_code == 404
    assert stranger.post(f"/api/plans/{run_id}/reports/", {"steps": []}, format="json").status_code == 404
    assert not ExecutionReport.objects.exists()


def test_feasibility_says_what_a_robot_misses(robot, paper_documents):
    cob = robot.get("/api/recipes/transport-drink/feasibility/", {"robot": COB}).json()
    assert [(v["robot"], v["executable"]) for v in cob["verdicts"]] == [(COB, True)]
    assert cob["verdicts"][0]["missing_capabilities"] == [] and cob["verdicts"][0]["robot_document"] == "cob3-4"
    everyone = robot.get("/api/recipes/transport-drink/feasibility/").json()["verdicts"]
    assert {v["robot"] for v in everyone} >= {COB, AMIGO}
    unknown = robot.get("/api/recipes/transport-drink/feasibility/", {"robot": KB + "x.owl#x"})
    assert unknown.status_code == 404 and "no robot" in unknown.json()["detail"]
    assert robot.get("/api/recipes/no-such-recipe/feasibility/").status_code == 404


def test_simulate_over_the_api(robot, paper_documents):
    plan = robot.get(_plan(robot)["links"]["plan"]).json()
    response = robot.post(plan["links"]["simulations"], {}, format="json")
    assert response.status_code == 202, response.content
    job = robot.get(response["Location"]).json()
    assert job["status"] == "succeeded" and job["kind"] == "simulate"
    sim = robot.get(job["links"]["simulation"]).json()
    assert sim["success"] and sim["steps"] and all(s["outcome"] == "done" for s in sim["steps"])
    assert sim["checks"] and all(c["ok"] for c in sim["checks"].values())
    replay = robot.get(sim["replay"])
    assert replay.status_code == 200 and b"<html" in replay.content.lower()
    assert robot.get(plan["links"]["self"]).json()["simulations"][0]["id"] == sim["id"]
    bad = robot.post(plan["links"]["simulations"], {"plan_index": 50}, format="json")
    assert bad.status_code == 400 and "not 51" in bad.json()["detail"]


def test_plan_and_verify_simulates_the_chosen_plan_in_the_same_job(robot, paper_documents):
    job = _plan(robot, verify=True)
    verification = job["result"]["verification"]
    assert verification["verified"] is True
    sim = SimulationRun.objects.get(pk=verification["simulation_run"])
    assert sim.plan_run_id == job["result"]["plan_run"] and sim.success
    assert job["links"]["simulation"].endswith(f"/api/simulations/{sim.pk}/")
    assert "verification" not in _plan(robot)["result"]  # verify is off by default


def _report(plan: dict, *, fail_at: int | None = None) -> dict:
    steps = plan["plans"][plan["chosen"]]["steps"]
    return {
        "steps": [
            {"step": n, "outcome": "failed", "duration": 2.5, "failure_reason": "the coke slipped from the gripper"}
            if n == fail_at
            else {"step": n, "outcome": "succeeded", "duration": 1.25}
            for n in range(1, (fail_at or len(steps)) + 1)
        ],
        "observed_facts": [["on", "coke1", "bed1-top"]],
    }


def test_execution_reports_are_stored_shown_and_counted(robot, paper_documents, client, owner):
    plan = robot.get(_plan(robot)["links"]["plan"]).json()
    ok = robot.post(plan["links"]["reports"], _report(plan), format="json")
    assert ok.status_code == 201, ok.content
    assert ok.json()["outcome"] == "succeeded" and ok.json()["executions"] == {"total": 1, "succeeded": 1}
    failed = robot.post(plan["links"]["reports"], _report(plan, fail_at=2), format="json")
    assert failed.status_code == 201 and failed.json()["outcome"] == "failed"
    assert failed.json()["steps"][1]["action"] == plan["plans"][plan["chosen"]]["steps"][1]
    assert failed.json()["executions"] == {"total": 2, "succeeded": 1}
    assert robot.get(plan["links"]["self"]).json()["executions"] == {"total": 2, "succeeded": 1}
    verdict = robot.get("/api/recipes/transport-drink/feasibility/", {"robot": COB}).json()["verdicts"][0]
    assert verdict["executions"] == {"total": 2, "succeeded": 1}

    client.force_login(owner)
    recipe_page = client.get("/plan/recipe/transport-drink/").content.decode()
    cob_row = next(row for row in recipe_page.split("<tr") if "cob3-4-robot1" in row)
    assert "executed 2 times, 1 succeeded" in cob_row
    run_page = client.get(plan["links"]["page"]).content.decode()
    assert "the coke slipped from the gripper" in run_page and "(on coke1 bed1-top)" in run_page


@pytest.mark.parametrize(
    ("change", "status", "says"),
    [
        (lambda r: r.update(steps=[{"step": 99, "outcome": "succeeded", "duration": 1}]), 400, "not 99"),
        (lambda r: r.update(steps=r["steps"][:1] * 2), 400, "reported twice"),
        (lambda r: r["steps"][0].update(outcome="failed"), 400, "say why in failure_reason"),
        (lambda r: r["steps"][0].update(outcome="exploded"), 400, "not a valid choice"),
        (lambda r: r["steps"][0].update(duration=-1), 400, "greater than or equal to 0"),
        (lambda r: r.update(steps=[]), 400, "may not be empty"),
        (lambda r: r.update(observed_facts=[["x" * 501]]), 400, "no more than 500"),
        (
            lambda r: r.update(outcome="succeeded", steps=[dict(r["steps"][0], outcome="failed", failure_reason="x")]),
            400,
            "a step failed",
        ),
        (lambda r: r.update(notes="n" * 300_000), 413, "at most 262,144 bytes"),
    ],
)
def test_a_bad_report_is_refused_with_a_clear_body_and_nothing_is_stored(robot, paper_documents, change, status, says):
    plan = robot.get(_plan(robot)["links"]["plan"]).json()
    report = _report(plan)
    change(report)
    response = robot.post(plan["links"]["reports"], report, format="json")
    assert response.status_code == status, response.content
    assert says in json.dumps(response.json())
    assert not ExecutionReport.objects.exists()


def test_cancel_over_the_api(robot, paper_documents, owner):
    queued = Job.objects.create(kind="plan", documents=["cob3-4"], created_by=owner)
    other = _client(UserFactory(username="colleague"))
    refused = other.delete(f"/api/jobs/{queued.pk}/")
    assert refused.status_code == 403 and "may cancel" in refused.json()["detail"]
    cancelled = robot.delete(f"/api/jobs/{queued.pk}/")
    assert cancelled.status_code == 200 and cancelled.json()["status"] == "cancelled"
    assert APIClient().delete(f"/api/jobs/{queued.pk}/").status_code == 401


def test_a_dead_broker_is_a_503_and_the_job_is_stored_failed(robot, paper_documents):
    with dead_broker():
        response = robot.post("/api/plans/", REQUEST, format="json")
    assert response.status_code == 503 and response["Retry-After"] == "30"
    assert response.json()["detail"].startswith("the job service is unavailable")
    assert list(Job.objects.values_list("status", flat=True)) == ["failed"]
