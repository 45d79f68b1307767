"""The Django admin works for every model the site registers: its list, its add form, and the change
page of a stored object (every registered model gets one here, so a newly registered model without an
object fails this test until it is added)."""

import pytest
from django.contrib import admin
from django.contrib.auth import get_user_model
from django.contrib.auth.models import Group
from django.urls import reverse
from rest_framework.authtoken.models import Token

from roboearth_web.accounts.models import Watch
from roboearth_web.jobs.models import Job
from roboearth_web.knowledge import services
from roboearth_web.planning.models import PlanRun, SimulationRun
from tests.factories import make_document

pytestmark = pytest.mark.django_db


def _one_of_everything(client, root) -> None:
    Group.objects.create(name="robots")
    Token.objects.create(user=root)
    document = make_document(owner=root)  # a document, its revision, entities, imports and owner role
    services.thread_create(document=document, author=root, title="t", body="b")  # a thread and a comment
    Watch.objects.create(user=root, document=document)
    Job.objects.create(kind="plan", params={"task": "t"}, created_by=root)
    run = PlanRun.objects.create(
        task_iri="http://x#T", robot_iri="http://x#R", environment_iri="http://x#E", result={"plans": []}
    )
    SimulationRun.objects.create(plan_run=run, report={"steps": []})
    from axes.models import AccessFailureLog

    client.post("/accounts/login/", {"username": "nobody", "password": "wrong"})  # an access attempt
    AccessFailureLog.objects.create(username="root", ip_address="127.0.0.1", user_agent="test", path_info="/")
    assert client.post("/accounts/login/", {"username": "root", "password": "root-pass-123"}).status_code == 302


def test_every_registered_model_has_working_admin_pages(client):
    root = get_user_model().objects.create_superuser("root", "root@example.org", "root-pass-123")
    _one_of_everything(client, root)  # ends logged in as root (an access log)
    models = list(admin.site._registry)
    without_objects = [m._meta.label for m in models if not m._default_manager.exists()]
    assert without_objects == []
    for model in models:
        meta, model_admin = model._meta, admin.site._registry[model]
        prefix = f"admin:{meta.app_label}_{meta.model_name}"
        assert client.get(reverse(f"{prefix}_changelist")).status_code == 200, meta.label
        if model_admin.has_add_permission(_request_of(root)):
            assert client.get(reverse(f"{prefix}_add")).status_code == 200, meta.label
        obj = model._default_manager.first()
        assert client.get(reverse(f"{prefix}_change", args=[obj.pk])).status_code == 200, meta.label


def _request_of(user):
    from django.test import RequestFactory

    request = RequestFactory().get("/admin/")
    request.user = user
    return request
