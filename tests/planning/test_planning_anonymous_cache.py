"""The recipe page (capability verdicts and execution counts) is rendered once for anonymous visitors
until the knowledge base changes or a robot reports an execution."""

from __future__ import annotations

import pytest

from roboearth_web.planning import services
from roboearth_web.planning.models import ExecutionReport
from tests.paper import COB, TASK, WORLD

pytestmark = pytest.mark.django_db
URL = "/plan/recipe/transport-drink/"


def test_the_recipe_page_is_kept_for_anonymous_visitors_until_a_robot_reports(client, paper_documents):
    first = client.get(URL)
    assert first.status_code == 200 and first.templates
    assert client.get(URL).templates == []
    run = services.plan_run_create(
        task_iri=TASK, robot_iri=COB, environment_iri=WORLD, params={"toLocation": "world:bed1-top"}
    )
    assert client.get(URL).templates == []  # a plan run changes no verdict and no count
    ExecutionReport.objects.create(
        plan_run=run,
        task_iri=run.task_iri,
        robot_iri=run.robot_iri,
        outcome=ExecutionReport.Outcome.SUCCEEDED,
        duration=60.0,
    )
    assert client.get(URL).templates  # the counts shown change
