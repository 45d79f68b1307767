"""What a person keeps an eye on: a watched document and how far they have looked at it."""

from __future__ import annotations

from django.conf import settings
from django.db import models


class Watch(models.Model):
    user = models.ForeignKey(settings.AUTH_USER_MODEL, on_delete=models.CASCADE, related_name="watches")
    document = models.ForeignKey("knowledge.Document", on_delete=models.CASCADE, related_name="watches")
    # the revision number the user last looked at: later revisions are "changes since"
    seen_number = models.PositiveIntegerField(default=0)
    seen_at = models.DateTimeField(auto_now_add=True)
    created_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        ordering = ["document__slug"]
        constraints = [models.UniqueConstraint(fields=["user", "document"], name="one_watch_per_document")]

    def __str__(self) -> str:
        return f"{self.user} watches {self.document.slug}"
