"""A bounded schemathesis run over the OpenAPI schema at /api/schema/: every operation, with generated
valid and invalid input (a few hundred requests in all), answers without a server error and as its
schema says (status codes, content types, bodies, headers), as a robot and anonymously."""

from __future__ import annotations

import pytest
import schemathesis
from django.core.signals import request_finished, request_started
from django.db import close_old_connections
from hypothesis import HealthCheck, settings
from rest_framework.authtoken.models import Token
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (
    content_type_conformance,
    response_headers_conformance,
    response_schema_conformance,
    status_code_conformance,
)

from roboearth_web.wsgi import application
from tests.factories import ROBOT_TTL, UserFactory, make_document

pytestmark = [pytest.mark.slow, pytest.mark.django_db]

schema = schemathesis.openapi.from_wsgi("/api/schema/", application)
CHECKS = [
    not_a_server_error,
    status_code_conformance,
    content_type_conformance,
    response_schema_conformance,
    response_headers_conformance,
]
EXAMPLES_PER_OPERATION = 15  # x 13 operations x 2 clients: about 400 requests


@pytest.fixture(autouse=True)
def keep_the_test_transaction():
    """Requests go straight to the WSGI application; like Django's test client, keep it from closing
    the database connection at the end of each request (the test's transaction lives on it)."""
    request_started.disconnect(close_old_connections)
    request_finished.disconnect(close_old_connections)
    yield
    request_started.connect(close_old_connections)
    request_finished.connect(close_old_connections)


@pytest.fixture
def robot_token(db) -> str:
    user = UserFactory(username="tiago-robot")
    document = make_document(owner=user)  # "tiago": so that some generated slugs and numbers exist
    from roboearth_web.knowledge import services

    services.revision_create(
        document=document,
        author=user,
        source=ROBOT_TTL.replace("move_base", "move_arm"),
        message="arm",
        base_revision_number=1,
    )
    return Token.objects.create(user=user).key


@schema.parametrize()
@settings(
    max_examples=EXAMPLES_PER_OPERATION,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@pytest.mark.parametrize("who", ["robot", "anonymous"])
def test_the_api_answers_as_its_schema_says(case, who, robot_token):
    # the in-process WSGI transport does not decompress: ask for plain bodies (GZipMiddleware is on)
    headers = {"Accept-Encoding": "identity"}
    if who == "robot":
        headers["Authorization"] = f"Token {robot_token}"
    case.call_and_validate(headers=headers, checks=CHECKS)
