"""A robot's whole conversation with the site, through the stdlib robot client (roboearth_web/robot_client.py)
against a real ASGI server (daphne in its own process), with a real Celery worker on Redis and PostgreSQL:
get a token, check that the Care-O-bot can transport a drink, request the paper's plan, wait for it, fetch
the CPL, request a simulation, wait, report its own execution; the recipe page then counts it."""

from __future__ import annotations

import os

import pytest

from roboearth_web.robot_client import ApiError, RobotClient
from tests.paper import COB, KB, TASK, WORLD

pytestmark = [pytest.mark.worker, pytest.mark.django_db(transaction=True)]


def test_the_care_o_bot_plans_simulates_and_reports_over_the_api(celery_worker, daphne_server, paper_documents, client):
    robot = RobotClient(daphne_server.url)
    with pytest.raises(ApiError) as refused:
        robot.obtain_token("researcher", "wrong password")
    assert refused.value.status == 400
    issued = robot.obtain_token("researcher", "pw-researcher-1", name="cob3-4 in the lab")
    assert issued["name"] == "cob3-4 in the lab" and robot.token == issued["token"]

    verdict = robot.feasibility("transport-drink", robot=COB)["verdicts"]
    assert [(v["robot"], v["executable"], v["missing_capabilities"]) for v in verdict] == [(COB, True, [])]

    job = robot.plan(task=TASK, robot=COB, environment=WORLD, params={"toLocation": KB + "paper-world.owl#bed1-top"})
    assert job["status"] in ("queued", "running", "succeeded")
    done = robot.wait(job, timeout=180)
    assert done["status"] == "succeeded", done["error"]
    assert done["result"]["executable"]

    plan = robot.plan_run(done)
    chosen = plan["plans"][plan["chosen"]]["steps"]
    assert ["!put-on-tray", "cobarm", "coke1", "cobtray"] in chosen
    assert {r["slug"] for r in plan["revisions"]} >= {"transport-drink", "cob3-4", "paper-world"}
    cpl = robot.cpl(done)
    assert "(def-cram-function" in cpl and "(!put-on-tray ,cobarm ,coke1 ,cobtray)" in cpl

    sim_job = robot.wait(robot.simulate(plan), timeout=180)
    assert sim_job["status"] == "succeeded", sim_job["error"]
    sim = robot.simulation(sim_job)
    assert sim["success"] and [s["step"] for s in sim["steps"]] == chosen  # every step, internal ones too
    assert sim["replay"]

    report = robot.report(
        plan,
        steps=[{"step": n, "outcome": "succeeded", "duration": 1.5} for n in range(1, len(chosen) + 1)],
        observed_facts=[["on", "coke1", "bed1-top"]],
    )
    assert report["outcome"] == "succeeded" and report["executions"] == {"total": 1, "succeeded": 1}
    assert robot.feasibility("transport-drink", robot=COB)["verdicts"][0]["executions"] == {"total": 1, "succeeded": 1}
    page = client.get("/plan/recipe/transport-drink/").content.decode()
    assert "executed 1 time, 1 succeeded" in next(row for row in page.split("<tr") if "cob3-4-robot1" in row)

    # the work was done by the worker process, not by this one
    from roboearth_web.jobs.models import Job

    workers = set(Job.objects.values_list("worker", flat=True))
    assert workers and all(int(w.rsplit(":", 1)[1]) != os.getpid() for w in workers)
