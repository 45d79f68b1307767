"""Robot credentials: one token per robot or device, with a name, stored as a digest (django-rest-knox)."""

from __future__ import annotations

from django.db import models
from knox.models import AbstractAuthToken


class RobotToken(AbstractAuthToken):
    """A token its owner named after the robot or device that uses it ("cob3-4 in the lab"). Only the
    SHA-512 digest and the first characters (``token_key``, which identify it in lists) are stored; the
    token itself is shown once, when it is made. ``expiry`` null: valid until revoked."""

    name = models.CharField(max_length=100)

    class Meta:
        ordering = ["user_id", "name"]
        constraints = [models.UniqueConstraint(fields=["user", "name"], name="robot_token_unique_name")]

    def __str__(self) -> str:
        return f"{self.name} ({self.token_key}...) of {self.user}"
