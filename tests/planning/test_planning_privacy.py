"""Private documents stay private on the planning and job pages: a robot or map described in a private
document is named only to those who may read it, nobody plans with knowledge they may not read, a plan
run (its domain, problem and CRAM plan are made from the documents it read) is shown only to those who
may read all of them (to others it does not exist: 404), jobs follow the same rules as the runs they
belong to, and only who started a job (or staff) may cancel it."""

import pytest
from django.contrib.auth import get_user_model
from django.urls import reverse

from roboearth_web.jobs.models import Job
from roboearth_web.knowledge.models import DocumentRole
from roboearth_web.knowledge.services import document_import
from roboearth_web.planning.models import PlanRun, SimulationRun
from roboearth_web.planning.services import PlanRequestError, plan_run_create
from tests.paper import AMIGO, COB, KB, TASK, WORLD

DROP_OFF = f"toLocation={KB}paper-world.owl#bed1-top"

pytestmark = pytest.mark.django_db


@pytest.fixture
def stranger():
    return get_user_model().objects.create_user("mallory", password="pw-mallory-1")


@pytest.fixture
def paper_kb(paper_documents):
    """The paper's fixtures; the Care-O-bot's SRDL description is private to its owner."""
    docs = paper_documents
    docs["cob3-4"].is_public = False
    docs["cob3-4"].save(update_fields=["is_public"])
    return docs


def _plan(robot: str, user) -> PlanRun:
    return plan_run_create(
        task_iri=TASK,
        robot_iri=robot,
        environment_iri=WORLD,
        params={"toLocation": KB + "paper-world.owl#bed1-top"},
        user=user,
    )


def test_recipe_page_names_private_robots_only_to_their_readers(client, paper_kb, owner, stranger):
    url = reverse("planning:recipe", args=["transport-drink"])
    for who in (None, stranger):
        if who:
            client.force_login(who)
        page = client.get(url)
        assert page.status_code == 200
        robots = {row.robot_iri for row in page.context["feasibility"][TASK]}
        assert AMIGO in robots and COB not in robots
        assert b"cob3-4-robot1" not in page.content  # neither in the table nor in the form's suggestions
    client.force_login(owner)
    page = client.get(url)
    assert COB in {row.robot_iri for row in page.context["feasibility"][TASK]}
    assert COB in page.context["robot_choices"]


def test_plan_form_suggests_only_readable_robots(client, paper_kb, stranger):
    client.force_login(stranger)
    page = client.get(reverse("planning:run-new"))
    assert AMIGO in page.context["robot_choices"] and COB not in page.context["robot_choices"]
    assert b"cob3-4-robot1" not in page.content


def test_nobody_plans_with_a_private_robot_they_may_not_read(client, paper_kb, stranger):
    client.force_login(stranger)
    for extra in ({}, {"background": "1"}):
        response = client.post(
            reverse("planning:run-create"),
            {"task": TASK, "robot": COB, "environment": WORLD, "params": DROP_OFF, **extra},
        )
        assert response.status_code == 400
        # the refusal says why without naming the private document (its slug is not in the text)
        assert response.context["error"] == (
            f"{COB} is defined only in 1 document(s) you may not read; ask their owners for a viewer role"
        )
        assert COB.encode() in response.content  # the input is kept
    assert PlanRun.objects.count() == 0 and Job.objects.count() == 0


def test_a_viewer_of_the_private_robot_may_plan_with_it(client, paper_kb, owner, stranger):
    DocumentRole.objects.create(document=paper_kb["cob3-4"], user=stranger, role="viewer", granted_by=owner)
    client.force_login(stranger)
    response = client.post(
        reverse("planning:run-create"), {"task": TASK, "robot": COB, "environment": WORLD, "params": DROP_OFF}
    )
    assert response.status_code == 302
    assert client.get(response["Location"]).status_code == 200


def test_a_run_made_from_a_private_document_is_shown_only_to_its_readers(client, paper_kb, owner, stranger):
    private_run = _plan(COB, owner)
    public_run = _plan(AMIGO, owner)
    sim = SimulationRun.objects.create(
        plan_run=private_run, success=True, report={"steps": []}, replay_html="<!DOCTYPE html><title>replay</title>"
    )
    pages = [
        reverse("planning:run-detail", args=[private_run.pk]),
        reverse("planning:run-download", args=[private_run.pk, "domain.lisp"]),
        reverse("planning:run-download", args=[private_run.pk, "plan.lisp"]),
        reverse("planning:simulation-detail", args=[sim.pk]),
        reverse("planning:simulation-replay", args=[sim.pk]),
    ]

    missing = PlanRun.objects.order_by("-pk").first().pk + 100
    for url in pages:  # anonymous: as if there were no such run (whether a private one exists is not told)
        assert client.get(url).status_code == 404, url
    listing = client.get(reverse("planning:run-list"))
    assert [run.pk for run in listing.context["runs"]] == [public_run.pk]

    client.force_login(stranger)
    for url in pages:
        response = client.get(url)
        assert response.status_code == 404, url
        assert b"cob3-4" not in response.content, url
    hidden = client.get(reverse("planning:run-detail", args=[private_run.pk]))
    absent = client.get(reverse("planning:run-detail", args=[missing]))
    assert hidden.context["exception"] == f"There is no plan run {private_run.pk} that you may see."
    assert absent.context["exception"] == f"There is no plan run {missing} that you may see."  # the same answer
    assert client.post(reverse("planning:run-simulate", args=[private_run.pk])).status_code == 404
    assert Job.objects.count() == 0
    assert client.get(reverse("planning:run-detail", args=[public_run.pk])).status_code == 200
    assert [run.pk for run in client.get(reverse("planning:run-list")).context["runs"]] == [public_run.pk]

    client.force_login(owner)
    for url in pages:
        assert client.get(url).status_code == 200, url
    assert {run.pk for run in client.get(reverse("planning:run-list")).context["runs"]} == {
        private_run.pk,
        public_run.pk,
    }


def test_anonymous_visitor_of_a_private_recipe_is_sent_to_login(client, paper_kb, stranger):
    recipe = paper_kb["transport-drink"]
    recipe.is_public = False
    recipe.save(update_fields=["is_public"])
    url = reverse("planning:recipe", args=["transport-drink"])
    response = client.get(url)
    assert response.status_code == 302 and response["Location"].startswith(reverse("login"))
    client.force_login(stranger)
    assert client.get(url).status_code == 403


PUBLIC_KNOWLEDGE = ["amigo", "htn-cob3-4", "htn-common", "paper-world", "transport-drink"]


def test_only_who_started_a_job_or_staff_may_cancel_it(client, paper_kb, owner, stranger):
    job = Job.objects.create(kind="plan", params={"task": TASK}, documents=PUBLIC_KNOWLEDGE, created_by=owner)
    client.force_login(stranger)
    page = client.get(reverse("jobs:detail", args=[job.pk]))
    assert page.status_code == 200 and b"Cancel</button>" not in page.content  # a job on public knowledge
    assert client.post(reverse("jobs:cancel", args=[job.pk])).status_code == 403
    job.refresh_from_db()
    assert job.status == Job.Status.QUEUED and not job.cancel_requested

    client.force_login(owner)
    assert b"Cancel</button>" in client.get(reverse("jobs:detail", args=[job.pk])).content
    assert client.post(reverse("jobs:cancel", args=[job.pk])).status_code == 302
    job.refresh_from_db()
    assert job.status == Job.Status.CANCELLED

    other = Job.objects.create(kind="plan", params={}, documents=PUBLIC_KNOWLEDGE, created_by=owner)
    stranger.is_staff = True
    stranger.save(update_fields=["is_staff"])
    client.force_login(stranger)
    assert client.post(reverse("jobs:cancel", args=[other.pk])).status_code == 302
    other.refresh_from_db()
    assert other.status == Job.Status.CANCELLED


def test_jobs_follow_the_read_rules_of_the_runs_they_belong_to(client, paper_kb, owner, stranger):
    """A simulation of a run made from the private Care-O-bot: nobody who may not read the run learns
    that the job exists, who ran it, its progress or its result; host and pid are for staff."""
    private_run = _plan(COB, owner)
    private = Job.objects.create(
        kind="simulate",
        params={"plan_run": private_run.pk},
        documents=sorted(r["slug"] for r in private_run.revisions),
        created_by=owner,
        status=Job.Status.RUNNING,
        worker="worker-7:4242",
        progress_message="step 3 of 14",
    )
    public = Job.objects.create(kind="plan", documents=PUBLIC_KNOWLEDGE, created_by=owner, worker="worker-7:4243")
    own_text = Job.objects.create(kind="owl.validate", params={"source": "..."}, created_by=owner)
    assert "cob3-4" in private.documents

    def seen(who) -> tuple[set[int], int]:
        if who is None:
            client.logout()
        else:
            client.force_login(who)
        listed = {j["id"] for j in client.get(reverse("jobs:dashboard-json")).json()["jobs"]}
        return listed, client.get(reverse("jobs:detail", args=[private.pk])).status_code

    assert seen(None) == ({public.pk}, 404)
    assert seen(stranger) == ({public.pk}, 404)
    assert seen(owner) == ({private.pk, public.pk, own_text.pk}, 200)
    client.logout()
    page = client.get(reverse("jobs:dashboard"))
    assert b"step 3 of 14" not in page.content and b"worker-7" not in page.content
    refusal = client.get(reverse("jobs:detail", args=[private.pk]))
    assert b"cob3-4" not in refusal.content and b"simulate" not in refusal.content
    assert client.get(reverse("jobs:detail", args=[own_text.pk])).status_code == 404  # someone's own OWL text

    client.force_login(owner)  # not staff: no host and pid
    detail = client.get(reverse("jobs:detail", args=[private.pk]), HTTP_ACCEPT="application/json").json()
    assert detail["progress_message"] == "step 3 of 14" and "worker" not in detail
    assert b"worker-7" not in client.get(reverse("jobs:dashboard")).content
    ops = get_user_model().objects.create_user("ops", password="pw-ops-1", is_staff=True)
    DocumentRole.objects.create(document=paper_kb["cob3-4"], user=ops, role="viewer", granted_by=owner)
    client.force_login(ops)
    detail = client.get(reverse("jobs:detail", args=[private.pk]), HTTP_ACCEPT="application/json").json()
    assert detail["worker"] == "worker-7:4242"
    assert b"worker-7:4243" in client.get(reverse("jobs:dashboard")).content


PRIVATE_ANNOTATION = """@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix plan: <http://roboearth-deliberation.org/kb/plan.owl#> .
<http://example.org/kb/lab-notes.owl> a owl:Ontology .
<http://example.org/kb/lab-notes.owl#draft-operator> a plan:Operator .
"""


def test_someone_elses_private_annotations_neither_block_nor_shape_my_plans(paper_kb, owner, stranger):
    """A private HTN annotation document of one researcher is left out of another's plan requests."""
    document_import(
        owner=owner, source=PRIVATE_ANNOTATION.encode(), file_name="lab-notes.ttl", kind="annotation", is_public=False
    )
    mine = plan_run_create(
        task_iri=TASK,
        robot_iri=AMIGO,
        environment_iri=WORLD,
        params={"toLocation": KB + "paper-world.owl#bed1-top"},
        user=stranger,
    )
    assert mine.executable and len(mine.plans) == 2
    assert "lab-notes" not in {r["slug"] for r in mine.revisions}
    assert mine.created_by == stranger
    # the owner's own requests do read the draft (which is unfinished: its operator has no head)
    with pytest.raises(PlanRequestError, match="draft-operator: has no plan:hasHead"):
        plan_run_create(
            task_iri=TASK,
            robot_iri=AMIGO,
            environment_iri=WORLD,
            params={"toLocation": KB + "paper-world.owl#bed1-top"},
            user=owner,
        )


def test_background_plan_runs_belong_to_who_asked(client, paper_kb, owner, django_capture_on_commit_callbacks):
    client.force_login(owner)
    with django_capture_on_commit_callbacks(execute=True):
        response = client.post(
            reverse("planning:run-create"),
            {"task": TASK, "robot": COB, "environment": WORLD, "params": DROP_OFF, "background": "1"},
        )
    job = Job.objects.get(kind="plan")
    assert response["Location"] == reverse("jobs:detail", args=[job.pk])
    assert job.status == Job.Status.SUCCEEDED, job.error
    run = PlanRun.objects.get(pk=job.result["plan_run"])
    assert run.created_by == owner
    assert sorted(job.documents) == sorted(r["slug"] for r in run.revisions)  # the job reads what the run names
    assert [[r["slug"], r["role"]] for r in run.revisions[:3]] == [
        ["transport-drink", "task"],
        ["cob3-4", "robot"],
        ["paper-world", "environment"],
    ]


def test_a_bugs_traceback_is_shown_to_staff_only(client, paper_kb, owner, stranger):
    job = Job.objects.create(
        kind="plan",
        status=Job.Status.FAILED,
        created_by=owner,
        documents=PUBLIC_KNOWLEDGE,
        error='internal error:\nTraceback (most recent call last):\n  File "/srv/app/x.py"',
    )
    client.force_login(stranger)
    page = client.get(reverse("jobs:detail", args=[job.pk]))
    assert b"Traceback" not in page.content and b"internal error" in page.content
    listing = client.get(reverse("jobs:dashboard-json")).json()
    assert [j["id"] for j in listing["jobs"]] == [job.pk]
    assert all("Traceback" not in j["error"] for j in listing["jobs"])
    staff = get_user_model().objects.create_user("ops", password="pw-ops-1", is_staff=True)
    client.force_login(staff)
    assert b"Traceback" in client.get(reverse("jobs:detail", args=[job.pk])).content
