"""The API's throttle counters live in Django's cache (local memory per process): each test starts
with none, as a client would after the throttle window."""

from __future__ import annotations

import pytest
from django.core.cache import cache


@pytest.fixture(autouse=True)
def fresh_throttle_counters():
    cache.clear()
    yield
    cache.clear()
