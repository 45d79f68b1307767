"""The websockets of the live pages. Both only send: whatever a client sends is ignored (text or bytes,
any size the server admits), never an error.

- ``/ws/jobs/``: the dashboard. Every job event names a job; the socket sends the job's row only if its
  user may see the job (``knowledge.permissions``), read anew from the database at each event.
- ``/ws/jobs/<id>/``: one job's page: its status, and while it simulates the scene and frames for the
  live viewer. Closed with 4404 when there is no such job, 4403 when the user may not see it (after
  the handshake, so the page can tell why).
"""

from __future__ import annotations

import asyncio
import logging
from typing import Any

from channels.db import database_sync_to_async
from channels.generic.websocket import AsyncJsonWebsocketConsumer

from . import publish

logger = logging.getLogger(__name__)

CLOSE_NOT_FOUND = 4404
CLOSE_FORBIDDEN = 4403


def _visible_summary(user: Any, job_id: int) -> dict[str, Any] | None | str:
    """The job's summary for ``user``; "missing" or "forbidden" when there is none to show."""
    from roboearth_web.jobs import selectors
    from roboearth_web.jobs.models import Job
    from roboearth_web.knowledge.permissions import can_view_job

    try:
        job = selectors.job_get(job_id)
    except Job.DoesNotExist:
        return "missing"
    if not can_view_job(user, job):
        return "forbidden"
    return selectors.job_summary(job, user)


class _Base(AsyncJsonWebsocketConsumer):
    groups_joined: list[str]

    async def join(self, group: str) -> None:
        await self.channel_layer.group_add(group, self.channel_name)
        self.groups_joined.append(group)

    async def disconnect(self, code: int) -> None:
        for group in getattr(self, "groups_joined", []):
            await self.channel_layer.group_discard(group, self.channel_name)

    async def receive(self, text_data: str | None = None, bytes_data: bytes | None = None, **kwargs: Any) -> None:
        return  # the live pages only listen; anything a client sends is ignored

    @classmethod
    async def encode_json(cls, content: Any) -> str:
        import json

        return json.dumps(content, separators=(",", ":"), default=str)


class DashboardConsumer(_Base):
    async def connect(self) -> None:
        publish.note_server_loop(asyncio.get_running_loop())
        self.groups_joined = []
        self.user = self.scope.get("user")
        await self.accept()
        await self.join(publish.JOBS_GROUP)
        await self.send_json({"type": "hello", "what": "jobs"})

    async def live_message(self, event: dict[str, Any]) -> None:
        payload = event.get("payload") or {}
        if payload.get("type") != "job":
            return
        summary = await database_sync_to_async(_visible_summary)(self.user, int(payload["id"]))
        if isinstance(summary, dict):
            await self.send_json({"type": "job", "job": summary})


class JobConsumer(_Base):
    async def connect(self) -> None:
        publish.note_server_loop(asyncio.get_running_loop())
        self.groups_joined = []
        self.user = self.scope.get("user")
        await self.accept()
        try:
            self.job_id = int(self.scope["url_route"]["kwargs"]["job_id"])
        except (KeyError, TypeError, ValueError):
            await self.close(code=CLOSE_NOT_FOUND)
            return
        summary = await database_sync_to_async(_visible_summary)(self.user, self.job_id)
        if summary == "missing":
            await self.close(code=CLOSE_NOT_FOUND)
            return
        if not isinstance(summary, dict):
            await self.close(code=CLOSE_FORBIDDEN)
            return
        await self.join(publish.job_group(self.job_id))
        await self.send_json({"type": "job", "job": summary})
        if not summary["finished"]:  # a simulation under way: start from the scene and the robot as it is now
            scene = await asyncio.to_thread(publish.store.get, self.job_id, "scene")
            if scene:
                await self.send_json(publish.scene_message(self.job_id, len(scene)))
                poses = await asyncio.to_thread(publish.store.get, self.job_id, "poses")
                if poses and poses.get("poses"):
                    await self.send_json({"type": "frames", "frames": [dict(poses, type="frame", catch_up=True)]})

    async def live_message(self, event: dict[str, Any]) -> None:
        payload = event.get("payload") or {}
        if payload.get("type") == "job":
            # read in the background (a database read must not hold up the frames queued behind it);
            # events that come meanwhile make one more read, never one each
            self._job_dirty = True
            if getattr(self, "_job_reader", None) is None or self._job_reader.done():
                self._job_reader = asyncio.create_task(self._send_job())
            return
        await self.send_json(payload)

    async def _send_job(self) -> None:
        while getattr(self, "_job_dirty", False):
            self._job_dirty = False
            summary = await database_sync_to_async(_visible_summary)(self.user, self.job_id)
            if isinstance(summary, dict):
                await self.send_json({"type": "job", "job": summary})

    async def disconnect(self, code: int) -> None:
        reader = getattr(self, "_job_reader", None)
        if reader is not None:
            reader.cancel()
        await super().disconnect(code)


class NotFoundConsumer(_Base):
    """Any other websocket path: accepted, then closed with 4404 (never an error in the server)."""

    async def connect(self) -> None:
        self.groups_joined = []
        await self.accept()
        await self.close(code=CLOSE_NOT_FOUND)
