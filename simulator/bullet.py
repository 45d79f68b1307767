"""The PyBullet client every part of the simulator talks to. PyBullet ships no type information, so a
client is typed here, once, as ``Any``; everything the simulator builds on top of it is typed."""

from __future__ import annotations

from typing import Any

from pybullet_utils import bullet_client

from .native_output import native_stdout_to_stderr

BulletClient = Any
"""A ``pybullet_utils.bullet_client.BulletClient`` (untyped: PyBullet has no stubs)."""

BulletError: type[Exception] = bullet_client.pybullet.error
"""What PyBullet raises for every failure (``pybullet.error``: a URDF it cannot load, a lost server)."""


class _CachingClient(bullet_client.BulletClient):  # type: ignore[misc]  # PyBullet is untyped
    """``BulletClient`` builds a new ``functools.partial`` on every attribute access (``inspect`` included),
    about 2 us each, millions of times in a run; this one keeps each bound function after its first use."""

    def __getattr__(self, name: str) -> Any:
        attribute = super().__getattr__(name)
        if name != "disconnect":  # disconnect marks the client closed when it is looked up: never cache it
            self.__dict__[name] = attribute
        return attribute


def direct_client() -> BulletClient:
    """A new physics server in DIRECT mode (no GUI), its start-up banners kept off stdout."""
    with native_stdout_to_stderr():
        return _CachingClient(connection_mode=bullet_client.pybullet.DIRECT)
