"""Borrowed IRIs: someone uploads a copy of the paper's amigo.owl under another slug. Another user's plan
never silently reads the copy: it is refused with the candidates listed (those the user may read; the
others only counted), or reads exactly the document the user chose, and the run names those revisions."""

from __future__ import annotations

import pytest
from django.contrib.auth import get_user_model
from django.core.management import call_command
from django.urls import reverse

from roboearth_web.knowledge.corpus import fixture_files
from roboearth_web.knowledge.services import document_import
from roboearth_web.planning.models import PlanRun
from roboearth_web.planning.services import PlanRequestError, plan_run_create
from tests.paper import AMIGO, KB, TASK, WORLD

pytestmark = pytest.mark.django_db
DROP_OFF = {"toLocation": KB + "paper-world.owl#bed1-top"}


def _upload_copy(owner, file_name: str, slug: str, kind: str, *, public: bool = True):
    """One of the paper's fixture files, byte for byte, uploaded by ``owner`` under another slug."""
    source = next(p for p in fixture_files() if p.name == file_name).read_bytes()
    return document_import(
        owner=owner, source=source, file_name=file_name, kind=kind, slug=slug, is_public=public
    ).document


@pytest.fixture
def mallory():
    return get_user_model().objects.create_user("mallory", password="pw-mallory-1")


@pytest.fixture
def bob():
    return get_user_model().objects.create_user("bob", password="pw-bob-1")


@pytest.fixture
def amigo_copy(paper_documents, mallory):
    """amigo.owl, byte for byte, uploaded by someone else as a public document "my-amigo"."""
    return _upload_copy(mallory, "amigo.owl", "my-amigo", "robot")


def _plan(user, **use):
    return plan_run_create(
        task_iri=TASK, robot_iri=AMIGO, environment_iri=WORLD, params=DROP_OFF, user=user, use=use or None
    )


def test_a_copy_of_a_robot_makes_the_request_ambiguous_not_silently_different(amigo_copy, bob):
    with pytest.raises(PlanRequestError) as refused:
        _plan(bob)
    assert str(refused.value) == (
        f"2 documents define the robot {AMIGO}: amigo, my-amigo; "
        "say which one to read (the robot document, e.g. robot=amigo)"
    )
    assert PlanRun.objects.count() == 0


def test_the_chosen_document_is_read_and_named_exactly(amigo_copy, paper_documents, bob):
    run = _plan(bob, robot="amigo")
    assert run.executable and len(run.plans) == 2
    robot = [r for r in run.revisions if r["role"] == "robot"]
    assert robot == [
        {
            "slug": "amigo",
            "number": paper_documents["amigo"].current_revision.number,
            "sha256": paper_documents["amigo"].current_revision.sha256,
            "role": "robot",
        }
    ]
    assert "my-amigo" not in {r["slug"] for r in run.revisions}
    copy = _plan(bob, robot="my-amigo")  # the copy, when that is what one asks for
    assert [r["slug"] for r in copy.revisions if r["role"] == "robot"] == ["my-amigo"]
    assert "amigo" not in {r["slug"] for r in copy.revisions}


def test_a_choice_that_does_not_define_the_iri_is_refused(amigo_copy, bob):
    with pytest.raises(PlanRequestError, match="the robot document 'cob3-4' you chose does not define"):
        _plan(bob, robot="cob3-4")


def test_private_copies_are_counted_never_named(amigo_copy, mallory, bob):
    _upload_copy(mallory, "amigo.owl", "secret-amigo", "robot", public=False)
    with pytest.raises(PlanRequestError) as refused:
        _plan(bob)
    assert "amigo, my-amigo (and 1 document(s) you may not read)" in str(refused.value)
    assert "secret-amigo" not in str(refused.value)
    with pytest.raises(PlanRequestError, match="amigo, my-amigo, secret-amigo;"):
        _plan(mallory)  # the owner of the private copy sees all three


def test_a_private_copy_does_not_disturb_anyone_else(paper_documents, mallory, bob):
    _upload_copy(mallory, "amigo.owl", "secret-amigo", "robot", public=False)
    run = _plan(bob)  # bob cannot read the copy: it is no candidate for him
    assert [r["slug"] for r in run.revisions if r["role"] == "robot"] == ["amigo"]


def test_a_copy_of_an_annotation_document_is_an_ambiguity_too(paper_documents, mallory, bob):
    _upload_copy(mallory, "htn-common.owl", "htn-common-copy", "annotation")
    with pytest.raises(PlanRequestError, match="the HTN annotation documents htn-common, htn-common-copy define"):
        _plan(bob)
    run = _plan(bob, annotation=["htn-common", "htn-cob3-4"])
    assert sorted(r["slug"] for r in run.revisions if r["role"] == "annotation") == ["htn-cob3-4", "htn-common"]
    assert run.executable


def test_the_plan_form_lists_the_candidates_and_takes_a_choice(client, amigo_copy, bob):
    client.force_login(bob)
    form = {"task": TASK, "robot": AMIGO, "environment": WORLD, "params": f"toLocation={DROP_OFF['toLocation']}"}
    refused = client.post(reverse("planning:run-create"), form)
    assert refused.status_code == 400
    assert "amigo, my-amigo" in refused.context["error"]
    chosen = client.post(reverse("planning:run-create"), form | {"use": "robot=amigo"})
    assert chosen.status_code == 302
    run = PlanRun.objects.get()
    assert [r["slug"] for r in run.revisions if r["role"] == "robot"] == ["amigo"]
    bad = client.post(reverse("planning:run-create"), form | {"use": "robut=amigo"})
    assert bad.status_code == 400 and "expected ROLE=SLUG" in bad.context["form"].errors["use"][0]


def test_the_plan_command_takes_a_choice(amigo_copy, capsys):
    from django.core.management.base import CommandError

    args = [
        "plan",
        *f"--task {TASK} --robot {AMIGO} --environment {WORLD} --param toLocation={DROP_OFF['toLocation']}".split(),
    ]
    with pytest.raises(CommandError, match="amigo, my-amigo"):
        call_command(*args)
    call_command(*args, "--use", "robot=amigo")
    assert "plan run" in capsys.readouterr().out
    assert [r["slug"] for r in PlanRun.objects.get().revisions if r["role"] == "robot"] == ["amigo"]
