"""Optimistic concurrency with HTTP: a document's reads carry its revision's ETag; a write with a stale
If-Match is a 412, a write naming no base is a 428 (nothing stored either way); base_revision keeps
working for clients that use it."""

from __future__ import annotations

import pytest
from rest_framework.authtoken.models import Token
from rest_framework.test import APIClient

from tests.factories import ROBOT_TTL, UserFactory, make_document

pytestmark = pytest.mark.django_db
URL = "/api/documents/tiago/revisions/create/"
ARM = ROBOT_TTL.replace("move_base", "move_arm")


@pytest.fixture
def robot(db):
    user = UserFactory(username="tiago-robot")
    make_document(owner=user)
    client = APIClient()
    client.credentials(HTTP_AUTHORIZATION=f"Token {Token.objects.create(user=user).key}")
    return client


def _numbers(robot) -> list[int]:
    return [r["number"] for r in robot.get("/api/documents/tiago/revisions/").json()]


def test_reads_carry_the_revision_etag(robot):
    detail = robot.get("/api/documents/tiago/")
    revision = detail.json()["current_revision"]
    assert detail["ETag"] == f'"1-{revision["sha256"]}"'
    native = robot.get("/api/documents/tiago/source/")
    assert native["ETag"] == detail["ETag"]  # the uploaded format: the same representation
    other = robot.get("/api/documents/tiago/source/?format=xml")
    assert other["ETag"] == f'"1-{revision["sha256"]}.xml"'


def test_if_match_current_saves_and_stale_is_412_storing_nothing(robot):
    etag = robot.get("/api/documents/tiago/")["ETag"]
    saved = robot.post(URL, {"source": ARM, "message": "arm"}, format="json", HTTP_IF_MATCH=etag)
    assert saved.status_code == 201, saved.content
    assert saved["ETag"] == f'"2-{saved.json()["sha256"]}"'
    late = robot.post(URL, {"source": ROBOT_TTL, "message": "late"}, format="json", HTTP_IF_MATCH=etag)
    assert late.status_code == 412
    assert late.json()["current_revision"] == 2 and "fetch it again" in late.json()["detail"]
    assert late["ETag"] == saved["ETag"]
    assert _numbers(robot) == [2, 1]
    from_source = robot.get("/api/documents/tiago/source/?format=xml")["ETag"]  # any representation's tag
    again = robot.post(URL, {"source": ROBOT_TTL, "message": "back"}, format="json", HTTP_IF_MATCH=from_source)
    assert again.status_code == 201
    forged = '"3-' + "0" * 64 + '"'
    assert robot.post(URL, {"source": ARM, "message": "x"}, format="json", HTTP_IF_MATCH=forged).status_code == 412
    assert robot.post(URL, {"source": ARM, "message": "x"}, format="json", HTTP_IF_MATCH="*").status_code == 201


def test_a_write_naming_no_base_is_428_and_base_revision_keeps_working(robot):
    missing = robot.post(URL, {"source": ARM, "message": "arm"}, format="json")
    assert missing.status_code == 428 and "If-Match" in missing.json()["detail"]
    assert _numbers(robot) == [1]
    assert robot.post(URL, {"source": ARM, "message": "arm", "base_revision": 1}, format="json").status_code == 201
    stale = robot.post(URL, {"source": ROBOT_TTL, "message": "late", "base_revision": 1}, format="json")
    assert stale.status_code == 409 and stale.json()["current_revision"] == 2
    both = robot.post(
        URL,
        {"source": ROBOT_TTL, "message": "m", "base_revision": 1},
        format="json",
        HTTP_IF_MATCH=robot.get("/api/documents/tiago/")["ETag"],
    )
    assert both.status_code == 409  # the two disagree: nothing stored
    assert _numbers(robot) == [2, 1]


def test_a_revert_with_a_stale_if_match_is_412(robot):
    first = robot.get("/api/documents/tiago/")["ETag"]
    robot.post(URL, {"source": ARM, "message": "arm"}, format="json", HTTP_IF_MATCH=first)
    stale = robot.post("/api/documents/tiago/revert/", {"to_revision": 1}, format="json", HTTP_IF_MATCH=first)
    assert stale.status_code == 412 and _numbers(robot) == [2, 1]
    current = robot.get("/api/documents/tiago/")["ETag"]
    back = robot.post("/api/documents/tiago/revert/", {"to_revision": 1}, format="json", HTTP_IF_MATCH=current)
    assert back.status_code == 201 and _numbers(robot) == [3, 2, 1]
