"""Robot tokens: made (shown once), listed and revoked by their owner. Writes here, reads in selectors."""

from __future__ import annotations

from datetime import timedelta

from django.db import transaction
from django.utils import timezone

from .models import RobotToken

MAX_TOKENS_PER_USER = 100
MAX_EXPIRY_DAYS = 3650


class TokenInputError(ValueError):
    """A token request a person must fix (blank or overlong name, bad expiry, too many tokens)."""

    def __init__(self, message: str, *, field: str) -> None:
        super().__init__(message)
        self.field = field


def _default_name() -> str:
    return f"token of {timezone.now():%Y-%m-%d %H:%M:%S.%f}"


def robot_token_create(*, user, name: str | None = None, expires_in_days: int | None = None) -> tuple[RobotToken, str]:
    """A new token for ``user``'s robot or device ``name``; returns the stored row and the token text, which
    is not stored and cannot be shown again. A device that gets a token under a name it already had
    replaces its old token (which stops working): one token per robot or device. ``expires_in_days``:
    None for a token valid until revoked."""
    name = (name or "").strip() or _default_name()
    if len(name) > 100:
        raise TokenInputError(f"a token name is at most 100 characters, not {len(name)}", field="name")
    if "\x00" in name:
        raise TokenInputError("the token name contains a NUL character; remove it", field="name")
    expiry = None
    if expires_in_days is not None:
        if not 1 <= int(expires_in_days) <= MAX_EXPIRY_DAYS:
            raise TokenInputError(
                f"expires_in_days must be between 1 and {MAX_EXPIRY_DAYS} (or left out for no expiry)",
                field="expires_in_days",
            )
        expiry = timedelta(days=int(expires_in_days))
    with transaction.atomic():
        RobotToken.objects.filter(user=user, name=name).delete()
        if RobotToken.objects.filter(user=user).count() >= MAX_TOKENS_PER_USER:
            raise TokenInputError(
                f"you have {MAX_TOKENS_PER_USER} tokens already; revoke the ones no robot uses", field="name"
            )
        return RobotToken.objects.create(user=user, expiry=expiry, name=name)


def robot_token_revoke(*, user, token_key: str) -> int:
    """Revoke ``user``'s token whose listed key is ``token_key``; the number revoked (0: none of theirs)."""
    deleted, _ = RobotToken.objects.filter(user=user, token_key=token_key).delete()
    return deleted
