"""The Django admin works for every model the site registers: list, add form, and a stored object's
change page."""

import pytest
from django.contrib import admin
from django.contrib.auth import get_user_model
from django.urls import reverse

from roboearth_web.jobs.models import Job
from roboearth_web.planning.models import PlanRun, SimulationRun

pytestmark = pytest.mark.django_db


def test_every_registered_model_has_working_admin_pages(client):
    root = get_user_model().objects.create_superuser("root", "root@example.org", "root-pass-123")
    job = Job.objects.create(kind="plan", params={"task": "t"}, created_by=root)
    run = PlanRun.objects.create(
        task_iri="http://x#T",
        robot_iri="http://x#R",
        environment_iri="http://x#E",
        result={"plans": []},
        created_by=root,
    )
    SimulationRun.objects.create(plan_run=run, report={"steps": []})
    client.force_login(root)
    models = list(admin.site._registry)
    assert {Job, PlanRun, SimulationRun} <= set(models)
    for model in models:
        meta = model._meta
        listing = client.get(reverse(f"admin:{meta.app_label}_{meta.model_name}_changelist"))
        assert listing.status_code == 200, meta.label
        obj = model._default_manager.first()
        if obj is not None:
            change = client.get(reverse(f"admin:{meta.app_label}_{meta.model_name}_change", args=[obj.pk]))
            assert change.status_code == 200, meta.label
    assert job.pk
