"""The site's side of monitored execution and verified plans (issue 11, items 3 and 4): a simulation
recovers from a failed step by replanning and its page shows the original plan, the failure, the new
plan and the outcome in order; a "plan-and-verify" job marks its plan verified in simulation with the
simulated duration, tries the next plan when the chosen one fails, or says why none could be verified,
every attempt stored; ``manage.py plan --verify`` and ``python -m planner instantiate --verify`` do the
same from the command line; bad replan limits are refused and store nothing."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from io import StringIO
from pathlib import Path

import pytest
from django.core.management import CommandError, call_command

import simulator.monitoring as monitoring
from roboearth_web.jobs.models import Job
from roboearth_web.planning.management.commands.plan import verification_text
from roboearth_web.planning.models import PlanRun, SimulationRun
from roboearth_web.planning.services import (
    PlanRequestError,
    plan_job_create,
    plan_run_create,
    simulation_job_create,
    simulation_run_create,
)
from simulator.execution import Disturbance
from tests.paper import AMIGO, KB, TASK, WORLD

pytestmark = pytest.mark.django_db(transaction=True)  # on_commit runs at once, as in a request
DROP_OFF = {"toLocation": KB + "paper-world.owl#bed1-top"}
# the drink is taken from the cabinet to the bed while Amigo drives to the cabinet
TAKEN_AWAY = Disturbance(2, "coke1", "bed1-top")
REPO = Path(__file__).resolve().parents[2]


@pytest.fixture
def disturb(monkeypatch):
    """Disturb the simulations the site runs: ``disturb(attempts)`` moves the drink away in the first
    ``attempts`` monitored runs (None: in every one), through the executor's test hook."""
    real = monitoring.execute_monitored

    def install(attempts: int | None = None) -> list[int]:
        calls: list[int] = []

        def disturbed(*args, options=None, **kwargs):
            calls.append(1)
            if attempts is None or len(calls) <= attempts:
                options = dataclasses.replace(options or monitoring.RunOptions(), disturbances=(TAKEN_AWAY,))
            return real(*args, options=options, **kwargs)

        monkeypatch.setattr(monitoring, "execute_monitored", disturbed)
        return calls

    return install


def _amigo_run(owner) -> PlanRun:
    run = plan_run_create(task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner)
    assert run.executable and len(run.plans) == 2
    return run


def test_a_failed_step_is_recovered_by_replanning_and_the_page_shows_it_in_order(
    client, owner, paper_documents, disturb
):
    disturb()
    run = _amigo_run(owner)
    sim = simulation_run_create(plan_run=run, user=owner, max_replans=3)
    assert sim.success, sim.report["monitoring"]
    monitoring_data = sim.report["monitoring"]
    replans = monitoring_data["replans"]
    kinds = [e["kind"] for e in monitoring_data["events"]]
    assert replans >= 1 and kinds == ["plan"] + ["failure", "replan", "plan"] * replans + ["outcome"]
    assert len(sim.report["recovered"]) == replans and sim.report["failed_step"] is None
    assert sim.replay_html  # the recording of the whole run, both plans
    client.force_login(owner)
    page = client.get(f"/plan/simulations/{sim.pk}/")
    assert page.status_code == 200
    html = page.content.decode()
    marks = ["Original plan", "<strong>Failure</strong> at step 5", "Replan 1", "New plan", "Outcome: succeeded"]
    positions = [html.index(m) for m in marks]
    assert positions == sorted(positions), positions
    assert "coke1 is not where the plan expects it" in html and "(on-physical coke1 bed1)" in html
    assert "(replanned)" in html  # the failed step in the table of steps


def test_with_no_replanning_the_failed_run_is_kept_whole(client, owner, paper_documents, disturb):
    disturb()
    run = _amigo_run(owner)
    sim = simulation_run_create(plan_run=run, user=owner, max_replans=0)
    assert not sim.success
    assert sim.report["steps"][-1]["outcome"] == "failed" and sim.report["failed_step"]["step"][0] == "!move-arm-to"
    assert sim.report["observed"]["objects"]["coke1"]["on"] == "bed1"
    assert "replanning is off" in sim.report["monitoring"]["reason"]
    assert sim.replay_html  # the recording up to the failure
    client.force_login(owner)
    html = client.get(f"/plan/simulations/{sim.pk}/").content.decode()
    assert "Outcome: failed" in html and "replanning is off" in html


def test_a_plan_and_verify_job_marks_the_plan_verified_in_simulation(client, owner, paper_documents):
    job = plan_job_create(
        task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner, verify=True
    )
    job.refresh_from_db()
    assert job.status == Job.Status.SUCCEEDED, job.error
    assert job.kind == "plan-and-verify"
    verification = job.result["verification"]
    assert verification["verified"] is True and verification["mark"] == "verified in simulation"
    assert 40 < verification["sim_time"] < 120
    sim = SimulationRun.objects.get(pk=verification["simulation_run"])
    assert sim.success and sim.plan_index == PlanRun.objects.get(pk=job.result["plan_run"]).chosen
    assert sim.report["sim_time"] == pytest.approx(verification["sim_time"], abs=1e-3)
    client.force_login(owner)
    html = client.get(f"/plan/simulations/{sim.pk}/").content.decode()
    assert "Verified in simulation" in html and f"{verification['sim_time']} s simulated" in html
    dashboard = client.get("/jobs/").content.decode()
    assert "plan-and-verify" in dashboard


def test_plan_and_verify_tries_the_next_plan_when_the_chosen_one_fails(owner, paper_documents, disturb):
    disturb(attempts=1)  # only the first attempt is disturbed; no replanning: the next plan is tried
    job = plan_job_create(
        task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner, verify=True, max_replans=0
    )
    job.refresh_from_db()
    assert job.status == Job.Status.SUCCEEDED, job.error
    verification = job.result["verification"]
    run = PlanRun.objects.get(pk=job.result["plan_run"])
    first, second = verification["attempts"]
    assert [first["plan_index"], second["plan_index"]] == [run.chosen, 1 - run.chosen]
    assert first["outcome"] == "failed" and "coke1 is not where the plan expects it" in first["reason"]
    # the verdict is the next plan's own outcome in the simulator (the paper: both of Amigo's plans succeed)
    assert verification["verified"] == (second["outcome"] == "succeeded"), verification["reason"]
    if verification["verified"]:
        assert (
            verification["plan_index"] == 1 - run.chosen and verification["simulation_run"] == second["simulation_run"]
        )
    sims = {s.pk: s for s in SimulationRun.objects.filter(plan_run=run)}
    assert set(sims) == {first["simulation_run"], second["simulation_run"]}  # every attempt is kept
    assert not sims[first["simulation_run"]].success and sims[first["simulation_run"]].replay_html


def test_when_no_plan_can_be_verified_the_job_says_why(client, owner, paper_documents, disturb):
    disturb()  # every attempt disturbed, no replanning
    job = plan_job_create(
        task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner, verify=True, max_replans=0
    )
    job.refresh_from_db()
    assert job.status == Job.Status.SUCCEEDED, job.error  # the planning worked; the verdict is a result
    verification = job.result["verification"]
    assert verification["verified"] is False and verification["mark"] == "not verified"
    assert verification["reason"].startswith("no plan could be verified in simulation: plan ")
    assert len(verification["attempts"]) == 2 and SimulationRun.objects.count() == 2
    client.force_login(owner)
    html = client.get(f"/plan/simulations/{verification['simulation_run']}/").content.decode()
    assert "Not verified" in html and "no plan could be verified in simulation" in html


def test_bad_replan_limits_are_refused_and_store_nothing(owner, paper_documents):
    for bad in (-1, "many", 1.5):
        with pytest.raises(PlanRequestError, match="replan limit"):
            plan_job_create(
                task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=owner, max_replans=bad
            )
    assert not Job.objects.exists()
    run = _amigo_run(owner)
    with pytest.raises(PlanRequestError, match="0 \\(no replanning\\) or more, not -2"):
        simulation_job_create(plan_run=run, user=owner, max_replans=-2)
    with pytest.raises(PlanRequestError, match="replan limit"):
        simulation_run_create(plan_run=run, user=owner, max_replans=-1)
    assert not Job.objects.exists() and not SimulationRun.objects.exists()


def test_manage_plan_verify(owner, paper_documents):
    args = ["--task", TASK, "--robot", AMIGO, "--environment", WORLD, "--param", "toLocation=world:bed1-top"]
    with pytest.raises(CommandError, match="replan limit"):
        call_command("plan", *args, "--verify", "--replans", "-1", stdout=StringIO())
    assert not PlanRun.objects.exists()  # refused before anything was planned
    out = StringIO()
    call_command("plan", *args, "--verify", "--json", stdout=out)
    data = json.loads(out.getvalue())
    verification = data["verification"]
    assert verification["verified"] is True and verification["attempts"][0]["outcome"] == "succeeded"
    sim = SimulationRun.objects.get(pk=verification["simulation_run"])
    assert sim.plan_run_id == data["plan_run"] and sim.success
    text = verification_text(verification)
    assert text.startswith(f"verified in simulation: plan {verification['plan_index'] + 1}, ")
    assert f"(simulation run {sim.pk})" in text


def test_planner_instantiate_verify():
    repo = REPO
    fixtures = repo / "fixtures"
    kb = [str(fixtures / d) for d in ("ontology", "environment", "recipes", "annotations", "robots")]
    base = [sys.executable, "-m", "planner", "instantiate", "--kb", *kb, "--task", TASK, "--robot", AMIGO]
    base += ["--environment", WORLD, "--param", "toLocation=world:bed1-top", "--verify"]
    done = subprocess.run([*base, "--json"], cwd=repo, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    verification = json.loads(done.stdout)["verification"]
    assert verification["verified"] and verification["text"].startswith("verified in simulation: plan 1 succeeded")
    assert verification["runs"][0]["events"][0]["kind"] == "plan"
    bad = subprocess.run([*base, "--replans", "-1"], cwd=repo, capture_output=True, text=True, timeout=300)
    assert bad.returncode == 3 and "replan limit" in bad.stderr
