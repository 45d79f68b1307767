"""Publishing to live pages: ``live_publish(group, message)`` from any thread or process (a Celery worker,
an in-process job thread, a request), never blocking the caller and never raising.

Messages travel over the channel layer (``CHANNEL_LAYERS``): Redis (channels-redis) when ``REDIS_URL`` is
set, so a worker process reaches the sockets every ASGI server holds; in the embedded default the
in-memory layer of the one process that runs both the jobs (threads) and the sockets.

A pump per process takes what callers hand it and sends it in order from an event loop: the in-memory
layer's queues belong to the loop the sockets are served on (the ASGI server's, recorded when a socket
connects: ``note_server_loop``); for Redis the pump runs its own loop in a daemon thread (one connection
pool for every message, not one per call). Frames queued while a send is under way go out as one batch
(``{"type": "frames", "frames": [...]}``), so a fast simulation never floods the layer or the socket.

Late joiners: the scene of a running simulation and the latest pose of every node are also kept
(``LiveStore``: Redis keys with an expiry, or this process's memory), so a viewer that connects
mid-run starts from the robot as it is now.
"""

from __future__ import annotations

import asyncio
import base64
import json
import logging
import os
import threading
import time
from collections import deque
from collections.abc import Iterable
from typing import Any

from django.conf import settings

logger = logging.getLogger(__name__)

JOBS_GROUP = "jobs"  # every dashboard; messages name a job, each socket checks whether its user may see it
MESSAGE_TYPE = "live.message"  # the consumers' handler (live_message)
MAX_BATCH = 200  # frames per batched message
MAX_QUEUED = 5000  # messages waiting in the pump; past it new frames are dropped (never scenes or status)
STORE_SECONDS = 3600  # how long a run's scene and latest poses are kept for late joiners


def job_group(job_id: int) -> str:
    return f"job-{int(job_id)}"


def uses_redis() -> bool:
    backend = settings.CHANNEL_LAYERS.get("default", {}).get("BACKEND", "")
    return "channels_redis" in backend


# --------------------------------------------------------------------------------------------
# the pump

_server_loop: asyncio.AbstractEventLoop | None = None


def note_server_loop(loop: asyncio.AbstractEventLoop) -> None:
    """Called by every consumer on connect: the loop its sockets (and the in-memory layer's queues) live on."""
    global _server_loop
    _server_loop = loop


class _Pump:
    def __init__(self) -> None:
        self._items: deque[tuple[str, dict[str, Any]]] = deque()
        self._lock = threading.Lock()
        self._scheduled = False
        self._idle = threading.Event()
        self._idle.set()
        self._own_loop: asyncio.AbstractEventLoop | None = None
        self._pid = os.getpid()

    # -- which loop sends
    def _target_loop(self) -> asyncio.AbstractEventLoop | None:
        if not uses_redis():
            loop = _server_loop
            return loop if loop is not None and not loop.is_closed() else None
        if self._own_loop is None or self._pid != os.getpid():  # first use, or a forked worker process
            self._pid = os.getpid()
            loop = asyncio.new_event_loop()
            threading.Thread(target=loop.run_forever, name="live-publish", daemon=True).start()
            self._own_loop = loop
        return self._own_loop

    def put(self, group: str, message: dict[str, Any]) -> None:
        loop = self._target_loop()
        if loop is None:
            return  # in-memory layer and no socket was ever served in this process: nobody listens
        with self._lock:
            if len(self._items) >= MAX_QUEUED and message.get("type") == "frame":
                return
            self._items.append((group, message))
            self._idle.clear()
            if self._scheduled:
                return
            self._scheduled = True
        try:
            asyncio.run_coroutine_threadsafe(self._drain(), loop)
        except RuntimeError:  # the loop closed meanwhile (a test's loop, a server shutting down)
            with self._lock:
                self._items.clear()
                self._scheduled = False
                self._idle.set()

    async def _drain(self) -> None:
        from channels.layers import get_channel_layer

        layer = get_channel_layer()
        while True:
            with self._lock:
                items = list(self._items)
                self._items.clear()
                if not items:
                    self._scheduled = False
                    self._idle.set()
                    return
            for group, payload in _batched(items):
                try:
                    await layer.group_send(group, {"type": MESSAGE_TYPE, "payload": payload})
                except Exception as exc:  # noqa: BLE001 - the layer is down: live pages miss this, the job goes on
                    logger.warning("live: cannot publish to %s: %r", group, exc)

    def flush(self, timeout: float) -> bool:
        """Wait until everything handed over has been sent (not from the sending loop's own thread)."""
        loop = self._own_loop if uses_redis() else _server_loop
        try:
            running = asyncio.get_running_loop()
        except RuntimeError:
            running = None
        if running is not None and running is loop:
            return self._idle.is_set()
        return self._idle.wait(timeout)


def _batched(items: Iterable[tuple[str, dict[str, Any]]]) -> list[tuple[str, dict[str, Any]]]:
    """Consecutive frames to one group become one ``frames`` message; everything else goes as it is."""
    out: list[tuple[str, dict[str, Any]]] = []
    for group, message in items:
        if message.get("type") == "frame":
            last = out[-1] if out else None
            batch = last[1] if last is not None and last[0] == group and last[1]["type"] == "frames" else None
            if batch is not None and len(batch["frames"]) < MAX_BATCH:
                batch["frames"].append(message)
            else:
                out.append((group, {"type": "frames", "frames": [message]}))
        else:
            out.append((group, message))
    return out


_pump = _Pump()


def live_publish(group: str, message: dict[str, Any]) -> None:
    """Send ``message`` (JSON-able, with a ``type``) to every live page listening on ``group``. Returns at
    once; a channel layer that cannot be reached costs the live pages this message, never the caller."""
    try:
        _pump.put(group, message)
    except Exception as exc:  # noqa: BLE001 - publishing is best effort by design
        logger.warning("live: cannot publish to %s: %r", group, exc)


def live_flush(timeout: float = 2.0) -> bool:
    """Wait (at most ``timeout`` s) until what was published has left this process; True when it has."""
    return _pump.flush(timeout)


# --------------------------------------------------------------------------------------------
# what late joiners start from


class LiveStore:
    """A running simulation's scene and latest poses, per job."""

    def __init__(self) -> None:
        self._memory: dict[str, tuple[float, str]] = {}
        self._lock = threading.Lock()
        self._redis: Any = None
        self._pid = os.getpid()

    def _client(self) -> Any:
        if not uses_redis():
            return None
        if self._redis is None or self._pid != os.getpid():
            import redis

            self._pid = os.getpid()
            host = settings.CHANNEL_LAYERS["default"]["CONFIG"]["hosts"][0]
            url = host if isinstance(host, str) else host.get("address", settings.REDIS_URL)
            self._redis = redis.Redis.from_url(url, socket_connect_timeout=0.75, socket_timeout=2.0)
        return self._redis

    @staticmethod
    def _key(job_id: int, what: str) -> str:
        return f"roboearth:live:job:{int(job_id)}:{what}"

    def put(self, job_id: int, what: str, value: Any) -> None:
        key, text = self._key(job_id, what), json.dumps(value, separators=(",", ":"))
        try:
            client = self._client()
            if client is not None:
                client.set(key, text, ex=STORE_SECONDS)
                return
        except Exception as exc:  # noqa: BLE001
            logger.warning("live: cannot store %s: %r", key, exc)
            return
        with self._lock:
            now = time.monotonic()
            for k in [k for k, (at, _) in self._memory.items() if now - at > STORE_SECONDS]:
                del self._memory[k]
            self._memory[key] = (now, text)

    def get(self, job_id: int, what: str) -> Any:
        key = self._key(job_id, what)
        try:
            client = self._client()
            if client is not None:
                text = client.get(key)
                return json.loads(text) if text else None
        except Exception as exc:  # noqa: BLE001
            logger.warning("live: cannot read %s: %r", key, exc)
            return None
        with self._lock:
            kept = self._memory.get(key)
        return json.loads(kept[1]) if kept else None


store = LiveStore()


# --------------------------------------------------------------------------------------------
# jobs and simulations


def job_changed(job_id: int) -> None:
    """A job was created or its status or progress changed: its page and every dashboard are told (the
    message names the job only; each socket reads what its user may see)."""
    message = {"type": "job", "id": int(job_id)}
    live_publish(job_group(job_id), message)
    live_publish(JOBS_GROUP, message)


def scene_message(job_id: int, commands: int) -> dict[str, Any]:
    """What tells a live page that a simulation's scene is ready: where to fetch it (``live:scene``,
    the stored meshcat commands as JSON) and how many commands it holds."""
    from django.urls import reverse

    return {"type": "scene", "job": int(job_id), "url": reverse("live:scene", args=[int(job_id)]), "commands": commands}


class LiveSimulation:
    """What a simulation job hands the simulator (``simulator.execution.run_plan``'s scene and frame
    callbacks): the scene once, as meshcat commands, then at ``rate`` frames per simulated second the
    poses that changed since the frame before. Each frame carries ``sent`` (wall clock, for the latency
    the page and ``bench/api.py`` measure)."""

    STORE_EVERY = 0.5  # wall seconds between updates of the poses a late joiner starts from

    def __init__(self, job_id: int, rate: float | None = None) -> None:
        self.job_id = int(job_id)
        self.group = job_group(job_id)
        self.rate = float(rate or getattr(settings, "LIVE_FRAME_RATE", 12.0))
        self.poses: dict[str, list[float]] = {}
        self.time = 0.0
        self._stored_at = 0.0

    def callbacks(self) -> dict[str, Any]:
        return {"scene_callback": self.scene, "frame_callback": self.frame, "frame_rate": self.rate}

    def scene(self, commands: list[bytes]) -> None:
        """The scene is kept in the store and fetched by the page over HTTP (``scene_message``): a real
        robot's meshes make it megabytes, more than a websocket message may carry."""
        encoded = [base64.b64encode(c).decode("ascii") for c in commands]
        self.poses = {}
        store.put(self.job_id, "scene", encoded)
        store.put(self.job_id, "poses", {"time": 0.0, "poses": {}})
        live_publish(self.group, scene_message(self.job_id, len(encoded)))

    def frame(self, frame: Any) -> None:
        poses = frame.get("poses", {})
        changed = {name: pose for name, pose in poses.items() if self.poses.get(name) != pose}
        self.poses.update(changed)
        self.time = float(frame.get("time", 0.0))
        message = {"type": "frame", "time": self.time, "poses": changed, "sent": time.time()}
        for key in ("doors", "contacts"):  # the doors' states and the grippers' contacts (simulator/recording.py)
            if key in frame:
                message[key] = frame[key]
        live_publish(self.group, message)
        now = time.monotonic()
        if now - self._stored_at >= self.STORE_EVERY:
            self._stored_at = now
            store.put(self.job_id, "poses", {"time": self.time, "poses": self.poses})

    def close(self) -> None:
        store.put(self.job_id, "poses", {"time": self.time, "poses": self.poses})
        live_publish(self.group, {"type": "simulation-end", "time": self.time})
        live_flush(2.0)


def live_simulation(job: Any) -> LiveSimulation | None:
    """The live stream of a job's simulation (None when ``LIVE_ENABLED`` is off)."""
    if job is None or not getattr(settings, "LIVE_ENABLED", True):
        return None
    return LiveSimulation(job.pk)
