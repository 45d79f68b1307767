"""Password guessing and write floods end in 429 with Retry-After, with the limits of the default
settings (the test settings change none of them): the login page and the token endpoint lock a
username out for an address after AXES_FAILURE_LIMIT wrong passwords (django-axes), the token endpoint
is rate limited per address and API writes per user (DRF throttles)."""

from __future__ import annotations

import pytest
from rest_framework.test import APIClient

from roboearth_web.api.throttling import WriteThrottle
from roboearth_web.settings import base as default_settings
from tests.factories import ROBOT_TTL, UserFactory

pytestmark = pytest.mark.django_db

ATTEMPTS = 500  # what the attack tried


def test_the_test_settings_keep_the_default_limits(settings):
    assert settings.AXES_ENABLED is not False
    assert settings.AXES_FAILURE_LIMIT == default_settings.AXES_FAILURE_LIMIT == 5
    assert "axes.middleware.AxesMiddleware" in settings.MIDDLEWARE
    assert settings.AUTHENTICATION_BACKENDS[0] == "axes.backends.AxesStandaloneBackend"
    rates = settings.REST_FRAMEWORK["DEFAULT_THROTTLE_RATES"]
    assert rates == default_settings.REST_FRAMEWORK["DEFAULT_THROTTLE_RATES"]


def test_500_wrong_passwords_on_the_login_page_are_not_possible(client):
    UserFactory(username="ada")
    answers = []
    for attempt in range(ATTEMPTS):
        response = client.post("/accounts/login/", {"username": "ada", "password": f"guess-{attempt}"})
        answers.append(response.status_code)
        if response.status_code == 429:
            break
    assert answers == [200] * (default_settings.AXES_FAILURE_LIMIT - 1) + [429]
    assert int(response["Retry-After"]) == 15 * 60
    assert "Too many failed logins" in response.content.decode()
    # locked out: even the right password is refused until the cool-off ends, and no session is made
    right = client.post("/accounts/login/", {"username": "ada", "password": "correct horse battery"})
    assert right.status_code == 429 and "sessionid" not in right.cookies
    # another account from the same address is not locked out by ada's guesses
    UserFactory(username="grace")
    other = client.post("/accounts/login/", {"username": "grace", "password": "correct horse battery"})
    assert other.status_code == 302


def test_500_wrong_passwords_on_the_token_endpoint_are_not_possible():
    UserFactory(username="cob3-4")
    client = APIClient()
    answers = []
    for attempt in range(ATTEMPTS):
        response = client.post(
            "/api/auth/token/", {"username": "cob3-4", "password": f"guess-{attempt}"}, format="json"
        )
        answers.append(response.status_code)
        if response.status_code == 429:
            break
    assert answers == [400] * (default_settings.AXES_FAILURE_LIMIT - 1) + [429]
    assert int(response["Retry-After"]) > 0
    assert "too many failed logins" in response.json()["detail"]
    right = client.post("/api/auth/token/", {"username": "cob3-4", "password": "correct horse battery"}, format="json")
    assert right.status_code == 429 and "token" not in right.json()


def test_token_requests_are_rate_limited_per_address_whatever_the_username():
    client = APIClient()
    rate, _ = default_settings.REST_FRAMEWORK["DEFAULT_THROTTLE_RATES"]["auth-token"].split("/")
    answers = [
        client.post("/api/auth/token/", {"username": f"robot{i}", "password": "x"}, format="json")
        for i in range(int(rate) + 1)
    ]
    assert [a.status_code for a in answers] == [400] * int(rate) + [429]
    assert int(answers[-1]["Retry-After"]) > 0
    assert "throttled" in answers[-1].json()["detail"]
    # another address is not affected
    other = APIClient(REMOTE_ADDR="10.0.0.9")
    assert other.post("/api/auth/token/", {"username": "robot", "password": "x"}, format="json").status_code == 400


def test_writes_are_rate_limited_per_user_and_reads_are_not(monkeypatch):
    monkeypatch.setattr(WriteThrottle, "THROTTLE_RATES", {"writes": "3/minute"})
    client = APIClient()
    client.force_authenticate(UserFactory(username="tiago-robot"))
    answers = [
        client.post("/api/documents/create/", {"slug": f"tiago{i}", "title": "T", "source": ROBOT_TTL}, format="json")
        for i in range(4)
    ]
    assert [a.status_code for a in answers] == [201, 201, 201, 429]
    assert int(answers[-1]["Retry-After"]) > 0
    assert client.get("/api/documents/").status_code == 200
    assert client.get("/api/documents/tiago0/").status_code == 200
    someone_else = APIClient()
    someone_else.force_authenticate(UserFactory(username="amigo-robot"))
    created = someone_else.post(
        "/api/documents/create/", {"slug": "amigo", "title": "A", "source": ROBOT_TTL}, format="json"
    )
    assert created.status_code == 201
