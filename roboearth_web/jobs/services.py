"""Job lifecycle: create and enqueue, run (attempts, heartbeat, time limit, progress, cancel), reap the
jobs whose worker is gone.

What a job does belongs to the app that owns its kind: that app's Celery task calls
``job_execute(job_id=..., work=...)`` with a function ``work(job, progress) -> result`` (JSON-able; a
``"links"`` entry of ``[label, url]`` pairs is shown on the job's page). ``jobs`` knows nothing about
planning or simulation.

No job stays "running" without a live worker:

- tasks are acknowledged late and given back to the queue when the process running them dies, so a
  job whose worker process was killed runs once more (``MAX_ATTEMPTS``), then fails;
- the process running a job writes a heartbeat every ``JOBS_HEARTBEAT_INTERVAL`` seconds, and
  ``jobs_reap`` (called on dashboard and job reads, by the in-process runner, at worker start, by every
  running job now and then, and by ``manage.py reap_jobs``) fails a job silent for
  ``JOBS_HEARTBEAT_TIMEOUT`` seconds, or whose process on this host is gone;
- the time limit (``Job.time_limit``) is enforced in the process running the job, and by the worker
  pool (soft and hard limits sent with the task); cancel ends a queued or orphaned job at once and a
  running one within a heartbeat.

Without a broker (the embedded default) jobs run in this process, in a small pool of threads
(``JOBS_IN_PROCESS_WORKERS``), off the request thread: a submit answers at once. Every change of a job
(created, started, progress, finished, cancelled, reaped) is pushed to the live pages
(``roboearth_web.live.publish.job_changed``).
"""

from __future__ import annotations

import logging
import os
import signal
import socket
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Protocol

from django.conf import settings
from django.db import DatabaseError, connections, transaction
from django.db.models import Q
from django.utils import timezone

from .models import Job

logger = logging.getLogger(__name__)

INTERNAL_ERROR = "internal error"
UNAVAILABLE = "the job service is unavailable"
MAX_ATTEMPTS = 2  # a job whose worker process dies runs once more, then fails


class JobError(Exception):
    """A failure the user can act on (bad input, no plan); stored as the job's error as is."""


class JobCancelled(Exception):
    """Raised by the progress reporter when the user asked to cancel the job."""


class JobServiceUnavailable(Exception):
    """The message broker cannot be reached, so no worker will run the job; the job is stored as failed."""


class Progress(Protocol):
    def __call__(self, fraction: float, message: str = "") -> None: ...


Work = Callable[[Job, Progress], Any]


def heartbeat_interval() -> float:
    return float(getattr(settings, "JOBS_HEARTBEAT_INTERVAL", 5.0))


def heartbeat_timeout() -> float:
    return float(getattr(settings, "JOBS_HEARTBEAT_TIMEOUT", 60.0))


def this_process() -> str:
    return f"{socket.gethostname()}:{os.getpid()}"


# --------------------------------------------------------------------------------------------
# create and enqueue


def job_time_limit(kind: str, requested: int | None = None) -> int:
    """The soft time limit of a new job of ``kind``, in seconds: the worker's soft limit, lowered by the
    kind's ``JOBS_TIME_LIMITS`` entry and by ``requested`` (a job may ask for less, never for more)."""
    ceiling = int(getattr(settings, "CELERY_TASK_SOFT_TIME_LIMIT", 870))
    limit = min(ceiling, int(getattr(settings, "JOBS_TIME_LIMITS", {}).get(kind, ceiling)))
    if requested is not None:
        limit = min(limit, int(requested))
    return max(1, limit)


def _hard_grace() -> int:
    """Seconds between a job's soft limit (it is asked to stop) and its hard limit (its process is killed)."""
    hard = int(getattr(settings, "CELERY_TASK_TIME_LIMIT", 900))
    soft = int(getattr(settings, "CELERY_TASK_SOFT_TIME_LIMIT", hard))
    return max(5, hard - soft)


def job_create(
    *,
    kind: str,
    task,
    params: dict[str, Any] | None = None,
    user=None,
    documents: Iterable[str] = (),
    time_limit: int | None = None,
) -> Job:
    """Store a queued job and hand it to ``task`` (the Celery task of its kind, called with the job's id)
    once the transaction commits (a worker must see the row). ``documents``: slugs of the documents the
    job reads, which decide who may see it.

    Raises ``JobServiceUnavailable`` when the broker cannot be reached; the job is then stored as failed
    with that reason, never left queued."""
    job = Job.objects.create(
        kind=kind,
        params=params or {},
        documents=sorted(set(documents)),
        time_limit=job_time_limit(kind, time_limit),
        created_by=user if getattr(user, "pk", None) else None,
    )
    transaction.on_commit(lambda: _enqueue(job, task))
    return job


def _changed(job_id: int) -> None:
    """Tell the live pages (best effort: a channel layer that is down never fails a job)."""
    from roboearth_web.live.publish import job_changed

    job_changed(job_id)


_pool: ThreadPoolExecutor | None = None
_pool_lock = threading.Lock()


def _in_process_pool() -> ThreadPoolExecutor:
    global _pool
    with _pool_lock:
        if _pool is None:
            # The jobs' threads share the interpreter lock with the threads serving requests and the
            # live pages' sockets; a CPU-bound job (physics, search) would hold them up 5 ms at each
            # hand-over (CPython's default switch interval), which adds up to a lagging live view.
            sys.setswitchinterval(min(sys.getswitchinterval(), 0.001))
            workers = max(1, int(getattr(settings, "JOBS_IN_PROCESS_WORKERS", 2)))
            _pool = ThreadPoolExecutor(max_workers=workers, thread_name_prefix="job")
        return _pool


def _runs_in_thread(task) -> bool:
    return bool(task.app.conf.task_always_eager and getattr(settings, "JOBS_IN_PROCESS_THREADS", False))


def _run_in_thread(task, job_id: int) -> None:
    """An in-process job, in a thread of the pool: Celery's eager ``apply`` (the job knows it runs
    in-process), its own database connection, closed at the end."""
    try:
        task.apply(args=[job_id], throw=False)
    except BaseException:  # a thread's exception would be lost: the job's row says what happened
        logger.exception("job %s: the in-process run failed", job_id)
        job_fail_unfinished(job_id=job_id, error=INTERNAL_ERROR + ":\n" + traceback.format_exc(limit=20))
    finally:
        connections.close_all()


def _broker_errors() -> tuple[type[BaseException], ...]:
    from kombu.exceptions import OperationalError

    errors: list[type[BaseException]] = [OperationalError, OSError, TimeoutError]
    try:
        import redis.exceptions
    except ImportError:  # pragma: no cover - redis is installed with celery[redis]
        pass
    else:
        errors.append(redis.exceptions.ConnectionError)
        errors.append(redis.exceptions.TimeoutError)
    return tuple(errors)


def _enqueue(job: Job, task) -> None:
    _changed(job.pk)
    limit = job.time_limit or job_time_limit(job.kind)
    if _runs_in_thread(task):
        Job.objects.filter(pk=job.pk, celery_task_id="").update(celery_task_id=f"in-process-{job.pk}")
        _in_process_pool().submit(_run_in_thread, task, job.pk)
        return
    try:
        # In-process mode the job runs inside apply_async(); the limits matter to real workers.
        async_result = task.apply_async(args=[job.pk], soft_time_limit=limit, time_limit=limit + _hard_grace())
    except _broker_errors() as exc:
        logger.warning("job %s: cannot reach the message broker: %r", job.pk, exc)
        reason = (
            f"{UNAVAILABLE}: the message broker could not be reached, so nothing ran this job; "
            "try again later (an administrator can check REDIS_URL and the broker)"
        )
        Job.objects.filter(pk=job.pk, status=Job.Status.QUEUED).update(
            status=Job.Status.FAILED, error=reason, finished_at=timezone.now()
        )
        _changed(job.pk)
        raise JobServiceUnavailable(reason) from exc
    Job.objects.filter(pk=job.pk, celery_task_id="").update(celery_task_id=async_result.id or "")


# --------------------------------------------------------------------------------------------
# run


class _Stop(BaseException):
    """Raised in the thread running a job to stop it (time limit, cancel). A BaseException, so that the
    ``except Exception`` of library code cannot swallow it."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


class _Guard:
    """While a job runs: a heartbeat thread (heartbeat, cancel requests, an occasional reap) and, when the
    job runs in a worker's main thread, an alarm that stops it at its time limit or when cancelled."""

    REAP_EVERY = 6  # heartbeats

    def __init__(self, job_id: int, me: str, limit: float | None, *, interrupt: bool) -> None:
        self.job_id, self.me, self.limit = job_id, me, limit
        self.interrupt = interrupt and threading.current_thread() is threading.main_thread()
        self.fired: str | None = None
        self._lock = threading.Lock()  # no signal is sent once the main thread is leaving (see __exit__)
        self._closing = False
        self._done = threading.Event()
        self._main = threading.get_ident()
        self._thread = threading.Thread(target=self._beat, name=f"job-{job_id}-heartbeat", daemon=True)
        self._previous: Any = None
        self._previous_timer: tuple[float, float] = (0.0, 0.0)
        self._entered = 0.0

    def __enter__(self) -> _Guard:
        if self.interrupt:
            # someone else's alarm (a test runner's timeout) is put back as it was when the job ends
            self._previous_timer = signal.getitimer(signal.ITIMER_REAL)
            self._entered = time.monotonic()
            self._previous = signal.signal(signal.SIGALRM, self._on_alarm)
            if self.limit:
                signal.setitimer(signal.ITIMER_REAL, self.limit)
        self._thread.start()
        return self

    def __exit__(self, *exc_info) -> None:
        with self._lock:
            self._closing = True
        try:
            if self.interrupt:
                signal.setitimer(signal.ITIMER_REAL, 0)
        finally:
            try:
                if self.interrupt:
                    signal.signal(signal.SIGALRM, self._previous or signal.SIG_DFL)
                    delay, interval = self._previous_timer
                    if delay:
                        left = delay - (time.monotonic() - self._entered)
                        signal.setitimer(signal.ITIMER_REAL, max(left, 0.001), interval)
            finally:
                self._done.set()
                self._thread.join(timeout=heartbeat_interval() + 5)

    def _on_alarm(self, signum, frame) -> None:  # noqa: ARG002
        self.fired = self.fired or "time limit"
        raise _Stop(self.fired)

    def _beat(self) -> None:
        beats = 0
        try:
            while not self._done.wait(heartbeat_interval()):
                beats += 1
                try:
                    if job_heartbeat(job_id=self.job_id, worker=self.me):
                        with self._lock:
                            if self.fired is None and not self._closing:
                                self.fired = "cancel"
                                if self.interrupt:
                                    signal.pthread_kill(self._main, signal.SIGALRM)
                    if beats % self.REAP_EVERY == 0:
                        jobs_reap()
                except DatabaseError as exc:  # the next beat tries again; the reaper's timeout is 12 beats
                    logger.warning("job %s: heartbeat not written: %s", self.job_id, exc)
        finally:
            connections.close_all()


def job_heartbeat(*, job_id: int, worker: str) -> bool:
    """Record that ``worker`` still runs the job; True when the user asked to cancel it (or the job was
    taken away from this worker: reaped, or cancelled as orphaned)."""
    now = timezone.now()
    alive = Job.objects.filter(pk=job_id, status=Job.Status.RUNNING, worker=worker).update(heartbeat_at=now)
    return not alive or Job.objects.filter(pk=job_id, cancel_requested=True).exists()


def job_report_progress(*, job_id: int, fraction: float, message: str = "", worker: str | None = None) -> None:
    """Record progress (and a heartbeat); raise ``JobCancelled`` if the user asked to stop (checked at every
    report) or the job is no longer this worker's."""
    fraction = min(max(float(fraction), 0.0), 1.0)
    rows = Job.objects.filter(pk=job_id)
    if worker is not None:
        rows = rows.filter(status=Job.Status.RUNNING, worker=worker)
    updated = rows.update(progress=fraction, progress_message=message[:255], heartbeat_at=timezone.now())
    if updated:
        _changed(job_id)
    if not updated or Job.objects.filter(pk=job_id, cancel_requested=True).exists():
        raise JobCancelled()


def job_execute(*, job_id: int, work: Work, eager: bool = False) -> Job | None:
    """Run ``work`` for the job, recording start, heartbeat, progress, result or error. Safe to call
    again: a finished job is left alone; a job found "running" is a lost run's (its worker process died
    and the job came back to the queue) and runs once more, up to ``MAX_ATTEMPTS``. ``eager``: the job
    runs in-process (inside the web request), not in a worker."""
    if eager:
        jobs_reap()
    me = this_process()
    job = _job_start(job_id, me)
    if job is not None:
        _changed(job.pk)
    if job is None or job.status != Job.Status.RUNNING or job.worker != me:
        return job
    limit = _effective_limit(job)
    started = time.monotonic()

    def progress(fraction: float, message: str = "") -> None:
        job_report_progress(job_id=job.pk, fraction=fraction, message=message, worker=me)
        if limit and time.monotonic() - started > limit:
            raise _Stop("time limit")

    guard = _Guard(job.pk, me, limit, interrupt=not eager)
    outcome: tuple[str, str] | None = None
    result: Any = None
    interrupted = False  # by a signal, possibly half-way through a database call
    try:
        with guard:
            result = work(job, progress)
    except _Stop as stop:
        interrupted = guard.interrupt and guard.fired is not None
        outcome = _stopped(stop.reason, limit)
    except JobCancelled:
        outcome = (Job.Status.CANCELLED, "cancelled by the user")
    except BaseException as exc:
        from billiard.exceptions import SoftTimeLimitExceeded

        if guard.fired or isinstance(exc, SoftTimeLimitExceeded):
            # stopped mid-way; whatever the library turned the interruption into, this is why
            interrupted = guard.interrupt or isinstance(exc, SoftTimeLimitExceeded)
            outcome = _stopped(guard.fired or "time limit", limit)
        elif isinstance(exc, JobError):
            outcome = (Job.Status.FAILED, str(exc))
        elif isinstance(exc, Exception):  # a bug, not the user's fault: keep the traceback for the operator
            outcome = (Job.Status.FAILED, INTERNAL_ERROR + ":\n" + traceback.format_exc(limit=20))
        else:
            raise
    if outcome is not None:
        if interrupted and not connections["default"].in_atomic_block:
            connections["default"].close()  # the next query starts on a fresh connection
        return _finish(job, me, outcome[0], error=outcome[1])
    return _finish(job, me, Job.Status.SUCCEEDED, result=result, progress=1.0)


def _stopped(reason: str, limit: float | None) -> tuple[str, str]:
    if reason == "cancel":
        return (Job.Status.CANCELLED, "cancelled by the user")
    return (Job.Status.FAILED, f"exceeded the time limit of {limit:g} s")


def _effective_limit(job: Job) -> float | None:
    """The job's limit, lowered to this process's soft limit (a worker started with a smaller
    CELERY_TASK_SOFT_TIME_LIMIT or CELERY_TASK_TIME_LIMIT applies it to every job it runs)."""
    limits = [job.time_limit, job_time_limit(job.kind)]
    return float(min(x for x in limits if x)) if any(limits) else None


def _job_start(job_id: int, me: str) -> Job | None:
    now = timezone.now()
    with transaction.atomic():
        job = Job.objects.select_for_update().filter(pk=job_id).first()
        if job is None:
            logger.warning("job %s: no such job (deleted before it ran)", job_id)
            return None
        if job.is_finished:
            return job
        if job.cancel_requested:
            _set_finished(job, Job.Status.CANCELLED, error="cancelled before it started", now=now)
            return job
        if job.status == Job.Status.RUNNING:
            if job.worker != me and _process_alive(job.worker):
                return job  # delivered twice while its first run goes on: leave it to that run
            if job.attempts >= MAX_ATTEMPTS:
                _set_finished(job, Job.Status.FAILED, error=_lost_error(job.attempts), now=now)
                return job
        job.status = Job.Status.RUNNING
        job.attempts += 1
        job.started_at = job.started_at or now
        job.heartbeat_at = now
        job.worker = me
        job.save(update_fields=["status", "attempts", "started_at", "heartbeat_at", "worker"])
    return job


def _lost_error(attempts: int) -> str:
    return f"the worker process running this job died {attempts} times (killed, or out of memory); it is not run again"


def _set_finished(job: Job, status: str, *, error: str = "", now=None) -> None:
    job.status = status
    job.error = error
    job.finished_at = now or timezone.now()
    job.save(update_fields=["status", "error", "finished_at"])


def _finish(job: Job, me: str, status: str, *, error: str = "", result: Any = None, progress: float | None = None):
    """Store the outcome, unless the job is no longer this run's (reaped or cancelled as lost meanwhile)."""
    fields: dict[str, Any] = {"status": status, "error": error, "finished_at": timezone.now(), "result": result}
    if progress is not None:
        fields["progress"] = progress
    updated = Job.objects.filter(pk=job.pk, status=Job.Status.RUNNING, worker=me).update(**fields)
    if not updated:
        logger.warning("job %s: finished as %s, but it was no longer this worker's; left as it is", job.pk, status)
    job.refresh_from_db()
    _changed(job.pk)
    return job


def job_fail_unfinished(*, job_id: int, error: str) -> bool:
    """Mark a job that is not finished as failed (the worker killed the process running it)."""
    failed = bool(
        Job.objects.filter(pk=job_id, status__in=(Job.Status.QUEUED, Job.Status.RUNNING)).update(
            status=Job.Status.FAILED, error=error, finished_at=timezone.now()
        )
    )
    if failed:
        _changed(job_id)
    return failed


# --------------------------------------------------------------------------------------------
# lost workers and cancel


def _process_alive(worker: str) -> bool:
    """Whether the process ``host:pid`` still exists; False only when it is on this host and gone."""
    host, _, pid = worker.rpartition(":")
    if host != socket.gethostname() or not pid.isdigit():
        return True  # not ours to tell; the heartbeat decides
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _orphan_reason(job: Job, now, *, grace: float | None = None) -> str | None:
    """Why a running job has no live worker, or None when it may still be running. ``grace``: seconds of
    silence after which a dead process on this host counts (default two heartbeats, for the queue to
    hand the job to another process first)."""
    last = job.heartbeat_at or job.started_at or job.created_at
    silent = (now - last).total_seconds()
    if silent > heartbeat_timeout():
        return (
            f"the worker running this job stopped answering (no heartbeat for {silent:.0f} s: it was killed, "
            "lost its machine or hangs); the job did not finish"
        )
    if silent >= (2 * heartbeat_interval() if grace is None else grace) and not _process_alive(job.worker):
        return "the worker process running this job is gone (killed, or out of memory); the job did not finish"
    return None


def jobs_reap(*, grace: float | None = None) -> list[int]:
    """Fail every running job whose worker is gone: silent for ``JOBS_HEARTBEAT_TIMEOUT`` seconds, or its
    process on this host no longer exists (``grace``: see ``_orphan_reason``; a worker that starts passes
    0). Returns the ids of the jobs it failed."""
    now = timezone.now()
    reaped = []
    for job in Job.objects.filter(status=Job.Status.RUNNING).only(
        "pk", "worker", "heartbeat_at", "started_at", "created_at", "status"
    ):
        reason = _orphan_reason(job, now, grace=grace)
        if reason is None:
            continue
        same_beat = Q(heartbeat_at=job.heartbeat_at) if job.heartbeat_at else Q(heartbeat_at__isnull=True)
        if (
            Job.objects.filter(same_beat, pk=job.pk, status=Job.Status.RUNNING, worker=job.worker).update(
                status=Job.Status.FAILED, error=reason, finished_at=now
            )
            == 1
        ):
            logger.warning("job %s (worker %s) reaped: %s", job.pk, job.worker, reason)
            reaped.append(job.pk)
            _changed(job.pk)
    return reaped


def job_cancel(*, job: Job) -> Job:
    """Ask a job to stop. A queued job, and a running one whose worker is gone, are cancelled at once; a
    running one stops at its next progress report or heartbeat."""
    if job.is_finished:
        return job
    now = timezone.now()
    Job.objects.filter(pk=job.pk).update(cancel_requested=True)
    Job.objects.filter(pk=job.pk, status=Job.Status.QUEUED).update(
        status=Job.Status.CANCELLED, finished_at=now, error="cancelled before it started"
    )
    job.refresh_from_db()
    if job.status == Job.Status.RUNNING and _orphan_reason(job, now) is not None:
        Job.objects.filter(pk=job.pk, status=Job.Status.RUNNING, worker=job.worker).update(
            status=Job.Status.CANCELLED, finished_at=now, error="cancelled; the worker running it was already gone"
        )
        job.refresh_from_db()
    _changed(job.pk)
    return job


# --------------------------------------------------------------------------------------------
# the smallest real job


def owl_validate_job_create(*, source: str, name: str = "<job>", format: str | None = None, user=None) -> Job:
    """Check an OWL text in the background (no knowledge-base document: only its creator and staff see it)."""
    from .tasks import owl_validate_task

    if not isinstance(source, str) or not source.strip():
        raise JobError("owl.validate needs a non-empty source (the OWL text)")
    return job_create(
        kind="owl.validate",
        task=owl_validate_task,
        params={"source": source, "name": name, "format": format},
        user=user,
    )


def owl_validate(job: Job, progress: Progress) -> dict[str, Any]:
    """Parse an OWL source safely and summarise it: the smallest real job, used to check that the job
    machinery (queue, worker, progress, result, limits) works end to end."""
    from planner.owl.parsing import OwlParseError, parse_rdf

    params = job.params
    progress(0.1, "parsing")
    try:
        graph = parse_rdf(params.get("source") or "", format=params.get("format"), source=params.get("name", "<job>"))
    except OwlParseError as exc:
        raise JobError(str(exc)) from exc
    progress(0.9, "summarising")
    return {"triples": len(graph), "subjects": len(set(graph.subjects()))}
