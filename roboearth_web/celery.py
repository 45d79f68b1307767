"""The Celery application.

With ``REDIS_URL`` set, tasks go to Redis and real workers run them
(``celery -A roboearth_web worker``). Without it, the site runs jobs in-process: tasks execute eagerly
at ``delay()`` with their results kept in memory, so job status and progress still work with no
broker. Job state the dashboard shows lives in our own database rows either way.

A worker that starts fails the jobs left "running" by workers that are gone (``jobs_reap``), and goes
on doing so every half heartbeat timeout: a restart clears what a killed worker left behind.
"""

from __future__ import annotations

import logging
import os
import threading
import time

from celery import Celery
from celery.signals import worker_ready

os.environ.setdefault("DJANGO_SETTINGS_MODULE", "roboearth_web.settings.local")

app = Celery("roboearth_web")
app.config_from_object("django.conf:settings", namespace="CELERY")
app.autodiscover_tasks()
logger = logging.getLogger(__name__)


@worker_ready.connect
def _reap_lost_jobs(**_kwargs) -> None:
    """At start, fail the jobs whose process on this host is gone (a worker killed before this one
    started); then, every half heartbeat timeout, those of every lost worker, even while this one idles."""
    from roboearth_web.jobs.services import heartbeat_timeout

    _reap(grace=0.0)
    threading.Thread(target=_reap_every, args=(heartbeat_timeout() / 2,), name="jobs-reaper", daemon=True).start()


def _reap_every(seconds: float) -> None:
    while True:
        time.sleep(seconds)
        _reap()


def _reap(*, grace: float | None = None) -> None:
    from django.db import DatabaseError, connections

    from roboearth_web.jobs.services import jobs_reap

    try:
        reaped = jobs_reap(grace=grace)
    except DatabaseError as exc:  # the worker goes on; the next round (or a dashboard read) reaps
        logger.warning("could not look for lost jobs: %s", exc)
        return
    finally:
        connections.close_all()
    if reaped:
        logger.warning("failed %d job(s) left running by a lost worker: %s", len(reaped), reaped)


def reset_broker_connections() -> None:
    """Forget pooled broker connections, so that the next submit connects to ``app.conf.broker_url``
    afresh (used after changing it at run time: the fault benchmark and the broker-outage tests)."""
    app._pool = None  # Celery has no public way to drop its pools
    amqp = app.__dict__.get("amqp")
    if amqp is not None:
        amqp._producer_pool = None
