"""Robot token reads: a user's own tokens, never anyone else's."""

from __future__ import annotations

from django.db.models import Q
from django.utils import timezone

from .models import RobotToken


def robot_token_list(*, user) -> list[RobotToken]:
    """``user``'s tokens that have not expired, by name."""
    return list(
        RobotToken.objects.filter(Q(expiry__isnull=True) | Q(expiry__gt=timezone.now()), user=user).order_by("name")
    )
