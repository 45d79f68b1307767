"""Robot credentials: one named token per robot or device, stored hashed, listed and revoked by its
owner (API and page), optional expiry; keys issued before keep working."""

from __future__ import annotations

from datetime import timedelta

import pytest
from django.utils import timezone
from rest_framework.authtoken.models import Token
from rest_framework.test import APIClient

from roboearth_web.api.models import RobotToken
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db


def _login(name: str | None = None, **extra) -> dict:
    body = {"username": "cob3-4", "password": "correct horse battery", **extra}
    if name is not None:
        body["name"] = name
    response = APIClient().post("/api/auth/token/", body, format="json")
    assert response.status_code == 200, response.content
    return response.json()


def _as(token: str) -> APIClient:
    client = APIClient()
    client.credentials(HTTP_AUTHORIZATION=f"Token {token}")
    return client


def test_the_token_endpoint_issues_a_named_token_stored_only_as_a_digest(db):
    UserFactory(username="cob3-4")
    issued = _login("cob3-4 in the lab")
    stored = RobotToken.objects.get()
    assert stored.name == issued["name"] == "cob3-4 in the lab" and issued["expiry"] is None
    assert issued["token"] not in stored.digest and len(stored.digest) == 128  # SHA-512, not the token
    assert issued["token"].startswith(stored.token_key) and issued["key"] == stored.token_key
    assert _as(issued["token"]).get("/api/tokens/").json()[0]["name"] == "cob3-4 in the lab"
    assert "token" not in _as(issued["token"]).get("/api/tokens/").json()[0]  # shown once, never listed


def test_one_token_per_device_revoked_by_its_owner(db):
    owner = UserFactory(username="cob3-4")
    first = _login("gripper-cam")["token"]
    second = _login("gripper-cam")["token"]  # the device logs in again: its old token stops working
    laptop = _login("laptop")["token"]
    assert _as(first).get("/api/tokens/").status_code == 401
    names = [t["name"] for t in _as(second).get("/api/tokens/").json()]
    assert names == ["gripper-cam", "laptop"]

    key = RobotToken.objects.get(user=owner, name="laptop").token_key
    stranger = _as(_as_other_user_token())
    assert stranger.delete(f"/api/tokens/{key}/").status_code == 404  # not theirs: as if it did not exist
    assert _as(second).delete(f"/api/tokens/{key}/").status_code == 204
    assert _as(laptop).get("/api/tokens/").status_code == 401
    assert _as(second).get("/api/tokens/").status_code == 200


def _as_other_user_token() -> str:
    UserFactory(username="someone-else")
    response = APIClient().post(
        "/api/auth/token/", {"username": "someone-else", "password": "correct horse battery"}, format="json"
    )
    return response.json()["token"]


def test_an_expired_token_is_refused_and_expiry_is_bounded(db):
    UserFactory(username="cob3-4")
    issued = _login("field-test", expires_in_days=7)
    assert issued["expiry"] is not None
    assert _as(issued["token"]).get("/api/tokens/").status_code == 200
    RobotToken.objects.update(expiry=timezone.now() - timedelta(seconds=1))
    assert _as(issued["token"]).get("/api/tokens/").status_code == 401
    assert not RobotToken.objects.exists()  # knox deletes an expired token when it is used
    bad = APIClient().post(
        "/api/auth/token/",
        {"username": "cob3-4", "password": "correct horse battery", "expires_in_days": 0},
        format="json",
    )
    assert bad.status_code == 400 and "expires_in_days" in bad.json()


def test_tokens_made_over_the_api_and_keys_issued_before_keep_working(db):
    user = UserFactory(username="cob3-4")
    legacy = Token.objects.create(user=user).key  # DRF's key, issued before robot tokens existed
    made = _as(legacy).post("/api/tokens/create/", {"name": "tray-sensor", "expires_in_days": 30}, format="json")
    assert made.status_code == 201 and made.json()["name"] == "tray-sensor"
    assert _as(made.json()["token"]).get("/api/tokens/").status_code == 200
    blank = _as(legacy).post("/api/tokens/create/", {"name": "x" * 101}, format="json")
    assert blank.status_code == 400
    assert _as("not-a-token-at-all").get("/api/tokens/").status_code == 401
    assert APIClient().get("/api/tokens/").status_code == 401


def test_the_token_page_lists_makes_and_revokes(client):
    user = UserFactory(username="ada")
    client.force_login(user)
    page = client.post("/accounts/tokens/", {"name": "cob3-4 in the lab", "expires_in_days": ""})
    assert page.status_code == 200 and page["Cache-Control"] == "no-store"
    text = page.content.decode()
    token = text.split('<pre class="source">', 1)[1].split("</pre>", 1)[0]
    assert _as(token).get("/api/tokens/").json()[0]["name"] == "cob3-4 in the lab"
    listed = client.get("/accounts/tokens/").content.decode()
    assert "cob3-4 in the lab" in listed and token not in listed  # shown once
    bad = client.post("/accounts/tokens/", {"name": "x", "expires_in_days": "soon"})
    assert bad.status_code == 400 and "whole number of days" in bad.content.decode()
    client.post("/accounts/tokens/", {"revoke": RobotToken.objects.get().token_key})
    assert _as(token).get("/api/tokens/").status_code == 401
    client.logout()
    assert client.get("/accounts/tokens/").status_code == 302  # to the login page
