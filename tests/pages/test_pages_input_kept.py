"""A refused upload keeps what the user gave: an uploaded file cannot be refilled by the browser, so its
text moves into the paste box whatever the reason for the refusal (not only after a parse error)."""

from __future__ import annotations

import pytest
from django.core.files.uploadedfile import SimpleUploadedFile
from django.urls import reverse
from pages_sources import TEST_BOT_TTL
from test_pages_editing import revision_count, textarea_text

pytestmark = pytest.mark.django_db


def test_upload_of_a_file_whose_identifier_is_taken_keeps_the_file_text(client, owner, test_bot):
    client.force_login(owner)
    second = TEST_BOT_TTL.replace("move_base", "move_arm")
    response = client.post(
        reverse("pages:document-upload"),
        {
            "kind": "robot",
            "is_public": "on",
            "message": "Second bot",
            "file": SimpleUploadedFile("test-bot.ttl", second.encode()),
        },
    )
    assert response.status_code == 400
    page = response.content.decode()
    assert "already exists" in page
    assert textarea_text(page) == second  # not lost: the user changes the identifier and saves again
    assert 'name="slug" value="test-bot"' in page  # the identifier that was refused, ready to change
    assert revision_count("test-bot") == 1

    retry = client.post(
        reverse("pages:document-upload"),
        {
            "kind": "robot",
            "is_public": "on",
            "message": "Second bot",
            "title": "test-bot",
            "slug": "test-bot-2",
            "format": "turtle",
            "source": textarea_text(page),
        },
    )
    assert retry.status_code == 302, retry.content.decode()[:2000]
    assert retry["Location"] == reverse("pages:document-detail", args=["test-bot-2"])
