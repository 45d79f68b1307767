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


def direct_client() -> BulletClient:
    """A new physics server in DIRECT mode (no GUI), its start-up banners kept off stdout."""
    with native_stdout_to_stderr():
        return bullet_client.BulletClient(connection_mode=bullet_client.pybullet.DIRECT)
