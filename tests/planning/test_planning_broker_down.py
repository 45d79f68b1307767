"""A wrong REDIS_URL on the web process: a background plan or a simulation answers 503 "the job service
is unavailable" (page or JSON) at once, the job row is stored as failed with that reason, and the
knowledge base and planning at once keep working."""

from __future__ import annotations

import pytest
from django.urls import reverse

from roboearth_web.jobs.models import Job
from roboearth_web.planning.models import PlanRun
from tests.jobs.broker import dead_broker
from tests.paper import KB

pytestmark = pytest.mark.django_db(transaction=True)  # on_commit runs at once, as in a request
FORM = {
    "task": KB + "transport-drink.owl#TransportADrink",
    "robot": KB + "amigo.owl#amigo-robot1",
    "environment": KB + "paper-world.owl#paper-world-map",
    "params": f"toLocation={KB}paper-world.owl#bed1-top",
}


def test_background_requests_answer_503_and_the_knowledge_base_keeps_serving(client, paper_documents, owner):
    client.force_login(owner)
    with dead_broker():
        page = client.post(reverse("planning:run-create"), FORM | {"background": "1"})
        assert page.status_code == 503 and page["Retry-After"] == "30"
        assert b"the job service is unavailable" in page.content
        as_json = client.post(
            reverse("planning:run-create"), FORM | {"background": "1"}, HTTP_ACCEPT="application/json"
        )
        assert as_json.status_code == 503
        assert as_json.json()["error"].startswith("the job service is unavailable")

        # what needs no worker still works: documents, the API, planning at once, the dashboard
        assert client.get(reverse("pages:document-detail", args=["amigo"])).status_code == 200
        assert client.get("/api/documents/?kind=robot").status_code == 200
        planned = client.post(reverse("planning:run-create"), FORM)
        assert planned.status_code == 302
        run = PlanRun.objects.get()
        simulate = client.post(reverse("planning:run-simulate", args=[run.pk]))
        assert simulate.status_code == 503
        assert client.get(reverse("jobs:dashboard")).status_code == 200

    jobs = list(Job.objects.order_by("pk").values_list("kind", "status"))
    assert jobs == [("plan", "failed"), ("plan", "failed"), ("simulate", "failed")]  # none left "queued"
    assert all(e.startswith("the job service is unavailable") for e in Job.objects.values_list("error", flat=True))
