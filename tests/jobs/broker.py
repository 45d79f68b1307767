"""Point this process's job submissions at a broker nobody listens on (a closed loopback port), as a
wrong REDIS_URL does, and back."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

DEAD_BROKER = "redis://127.0.0.1:1/0"


@contextmanager
def dead_broker() -> Iterator[str]:
    from roboearth_web.celery import app, reset_broker_connections

    saved = {key: app.conf[key] for key in ("broker_url", "task_always_eager")}
    app.conf.update(broker_url=DEAD_BROKER, task_always_eager=False)
    reset_broker_connections()
    try:
        yield DEAD_BROKER
    finally:
        app.conf.update(saved)
        reset_broker_connections()
