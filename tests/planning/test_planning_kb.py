"""Planning on the knowledge base: the paper's experiment stored as documents, planned through the
site's service, the `plan` command and the pages; every run names the revisions it read."""

import json
from pathlib import Path

import pytest
from django.core.management import call_command
from django.urls import reverse

from roboearth_web.jobs.models import Job
from roboearth_web.knowledge.services import document_import, revision_create
from roboearth_web.planning.models import PlanRun
from roboearth_web.planning.services import PlanRequestError, plan_job_create, plan_run_create
from tests.paper import AMIGO, COB, KB, TASK, WORLD

REPO = Path(__file__).resolve().parents[2]
PIONEER = KB + "pioneer.owl#pioneer-robot1"
DROP_OFF = {"toLocation": KB + "paper-world.owl#bed1-top"}  # the recipe leaves the destination open

pytestmark = pytest.mark.django_db


@pytest.fixture
def paper_kb(paper_documents, owner):
    """The paper's fixtures imported as documents, kinds from their folders, plus an armless robot."""
    docs = dict(paper_documents)
    pioneer = REPO / "tests" / "deliberation" / "data" / "pioneer.owl"
    docs["pioneer"] = document_import(
        owner=owner, source=pioneer.read_bytes(), file_name="pioneer.owl", kind="robot"
    ).document
    return docs


def test_amigo_plan_run_records_revisions_and_two_plans(paper_kb):
    run = plan_run_create(task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF)
    assert run.executable
    assert len(run.plans) == 2 and run.chosen == 0
    used = {r["slug"]: r["number"] for r in run.revisions}
    for slug in ("transport-drink", "amigo", "paper-world"):
        assert used[slug] == paper_kb[slug].current_revision.number
    assert all(d.slug in used for d in paper_kb.values() if d.kind == "annotation")
    assert "pioneer" not in used and "cob3-4" not in used  # only what the request names
    assert run.cpl.startswith("(def-cram-function") or "(def-cram-function" in run.cpl
    assert "(defdomain" in run.domain_text and "(defproblem" in run.problem_text


def test_a_new_revision_changes_what_the_next_run_reads(paper_kb, owner):
    first = plan_run_create(task_iri=TASK, robot_iri=COB, environment_iri=WORLD, params=DROP_OFF)
    cob = paper_kb["cob3-4"]
    source = cob.current_revision.source + "\n<!-- reviewed -->\n"
    revision_create(
        document=cob,
        author=owner,
        source=source,
        message="comment only",
        base_revision_number=cob.current_revision.number,
    )
    second = plan_run_create(task_iri=TASK, robot_iri=COB, environment_iri=WORLD, params=DROP_OFF)
    numbers = lambda run: {r["slug"]: r["number"] for r in run.revisions}  # noqa: E731
    assert numbers(second)["cob3-4"] == numbers(first)["cob3-4"] + 1
    assert [p["steps"] for p in second.plans] == [p["steps"] for p in first.plans]
    steps = [s[0] for s in first.plans[first.chosen]["steps"]]
    assert "!put-on-tray" in steps and "!take-from-tray" in steps


def test_armless_robot_is_refused_with_missing_capabilities(paper_kb):
    run = plan_run_create(task_iri=TASK, robot_iri=PIONEER, environment_iri=WORLD, params=DROP_OFF)
    assert not run.executable and not run.plans
    assert any(m.endswith(("GraspingCapability", "move_arm", "gripper_action")) for m in run.missing)


def test_unknown_identifier_is_a_clear_error_and_stores_nothing(paper_kb):
    with pytest.raises(PlanRequestError, match="no document in the knowledge base defines"):
        plan_run_create(task_iri=TASK, robot_iri=KB + "amigo.owl#amigo-robot9", environment_iri=WORLD, params=DROP_OFF)
    assert PlanRun.objects.count() == 0


def test_plan_command_prints_json(paper_kb, capsys):
    call_command(
        "plan",
        "--task",
        TASK,
        "--robot",
        AMIGO,
        "--environment",
        WORLD,
        "--param",
        f"toLocation={DROP_OFF['toLocation']}",
        "--json",
    )
    out = json.loads(capsys.readouterr().out)
    assert out["executable"] is True and out["chosen"] == 0 and len(out["plans"]) == 2
    assert {r["slug"] for r in out["revisions"]} >= {"transport-drink", "amigo", "paper-world"}


def test_recipe_page_lists_robots_and_plans(paper_kb, owner, client):
    page = client.get(reverse("planning:recipe", args=["transport-drink"]))
    assert page.status_code == 200
    rows = page.context["feasibility"][TASK]
    verdict = {row.robot_iri: row.report.executable for row in rows}
    assert verdict[AMIGO] and verdict[COB] and not verdict[PIONEER]

    client.force_login(owner)
    response = client.post(
        reverse("planning:run-create"),
        {"task": TASK, "robot": AMIGO, "environment": WORLD, "params": f"toLocation={DROP_OFF['toLocation']}"},
    )
    assert response.status_code == 302
    run = PlanRun.objects.get()
    detail = client.get(response["Location"])
    assert b"(chosen)" in detail.content and b"def-cram-function" in detail.content
    lisp = client.get(reverse("planning:run-download", args=[run.pk, "plan.lisp"]))
    assert lisp.status_code == 200 and lisp.content.decode() == run.cpl


def test_bad_plan_request_keeps_the_input_and_says_why(paper_kb, owner, client):
    client.force_login(owner)
    response = client.post(
        reverse("planning:run-create"), {"task": TASK, "robot": KB + "nobody.owl#r2d2", "environment": WORLD}
    )
    assert response.status_code == 400
    assert b"no document in the knowledge base defines" in response.content
    assert (KB + "nobody.owl#r2d2").encode() in response.content
    assert PlanRun.objects.count() == 0


def test_plan_as_background_job(paper_kb, owner, django_capture_on_commit_callbacks):
    with django_capture_on_commit_callbacks(execute=True):
        job = plan_job_create(user=owner, task_iri=TASK, robot_iri=COB, environment_iri=WORLD, params=DROP_OFF)
    job.refresh_from_db()
    assert job.status == Job.Status.SUCCEEDED, job.error
    run = PlanRun.objects.get(pk=job.result["plan_run"])
    assert run.executable and job.result["plans"] == len(run.plans)


def test_simulate_the_chosen_plan_as_a_job(paper_kb, owner, client, django_capture_on_commit_callbacks):
    """The Care-O-bot's tray plan, executed in PyBullet on the environment revision it was planned on."""
    from roboearth_web.planning.models import SimulationRun

    run = plan_run_create(task_iri=TASK, robot_iri=COB, environment_iri=WORLD, params=DROP_OFF)
    client.force_login(owner)
    with django_capture_on_commit_callbacks(execute=True):
        response = client.post(reverse("planning:run-simulate", args=[run.pk]))
    assert response.status_code == 302
    job = Job.objects.get(kind="simulate")
    assert job.status == Job.Status.SUCCEEDED, job.error
    sim = SimulationRun.objects.get(pk=job.result["simulation_run"])
    assert sim.success, sim.report
    assert [s["step"] for s in sim.report["steps"]] == [list(map(str, s)) for s in run.plans[run.chosen]["steps"]]
    assert all(c["ok"] for c in sim.report["checks"].values())
    page = client.get(reverse("planning:simulation-detail", args=[sim.pk]))
    assert b"success" in page.content and b"put-on-tray" in page.content
    replay = client.get(reverse("planning:simulation-replay", args=[sim.pk]))
    assert replay.status_code == 200 and b"<html" in replay.content[:2000].lower()
    assert replay["X-Frame-Options"] == "SAMEORIGIN"  # the simulation page frames it
