"""Fault benchmark: what happens to jobs when workers die, the broker is gone, or 20 jobs come at once.

Bounded (every wait has a deadline, the whole run at most ``--budget`` seconds) and loopback only: a
scratch PostgreSQL database on 127.0.0.1:5432 (created and dropped), Redis on 127.0.0.1:6379 (a
database of its own, ``--redis-db``, emptied at the end), real ``celery worker`` processes (prefork, two
children) started and stopped here. Scenarios:

1. kill -9 of the worker child running a simulation, mid-job (the job goes back to the queue and runs
   once more);
2. kill -9 of the whole worker mid-job, then a fresh worker (it fails the orphan at start);
3. a web process whose REDIS_URL points at a closed port submits a background plan (503, and the job
   row is stored failed, not left queued) while its document pages keep answering;
4. 20 jobs submitted at once from 20 threads: plans, simulations, two with a 1 s limit, two cancelled
   while queued.

It prints what happened to each job and exits 1 if any job is not in a final state. Usage::

    .venv/bin/python bench/faults.py [--budget 300] [--redis-db 13]
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from machine import describe  # bench/machine.py, beside this script

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
PG_ADMIN = "postgres://postgres@127.0.0.1:5432/postgres"
KB = "http://roboearth-deliberation.org/kb/"
TASK = KB + "transport-drink.owl#TransportADrink"
ROBOTS = {"amigo": KB + "amigo.owl#amigo-robot1", "cob3-4": KB + "cob3-4.owl#cob3-4-robot1"}
WORLD = KB + "paper-world.owl#paper-world-map"
DROP_OFF = {"toLocation": KB + "paper-world.owl#bed1-top"}
CELERY = str(Path(sys.executable).parent / "celery")

DEAD_BROKER_CLIENT = textwrap.dedent(
    """
    import json, sys, time
    import django
    django.setup()
    from django.contrib.auth import get_user_model
    from django.test import Client
    from roboearth_web.jobs.models import Job
    client = Client()
    client.force_login(get_user_model().objects.get(username="bench"))
    form = json.loads(sys.argv[1])
    before = set(Job.objects.values_list("pk", flat=True))
    seconds = []
    for _ in range(2):  # the first request of a process also loads its code
        t0 = time.perf_counter()
        response = client.post("/plan/runs/create/", form | {"background": "1"}, HTTP_ACCEPT="application/json")
        seconds.append(time.perf_counter() - t0)
    page = client.get("/documents/amigo/")
    new = list(Job.objects.exclude(pk__in=before).values("pk", "status", "error"))
    print(json.dumps({"status": response.status_code, "seconds": seconds, "body": response.json(),
                      "document_page": page.status_code, "jobs": new}))
    """
)


class Budget:
    def __init__(self, seconds: float) -> None:
        self.end = time.monotonic() + seconds

    def left(self, cap: float) -> float:
        return max(0.0, min(cap, self.end - time.monotonic()))


def say(text: str) -> None:
    print(text, flush=True)


def scratch_env(db: str, redis_url: str, queue: str) -> dict[str, str]:
    return dict(
        os.environ,
        DJANGO_SETTINGS_MODULE="roboearth_web.settings.base",
        DATABASE_URL=f"postgres://postgres@127.0.0.1:5432/{db}",
        REDIS_URL=redis_url,
        CELERY_TASK_DEFAULT_QUEUE=queue,
        JOBS_HEARTBEAT_INTERVAL="1",
        DJANGO_ALLOWED_HOSTS="testserver,127.0.0.1,localhost",
        PYTHONPATH=str(REPO),
    )


def start_worker(env: dict[str, str], queue: str, name: str) -> subprocess.Popen:
    return subprocess.Popen(
        [CELERY, "-A", "roboearth_web", "worker", "--pool=prefork", "-c", "2", "-Q", queue, "-n", f"{name}@%h",
         "--without-gossip", "--without-mingle", "--loglevel=ERROR"],
        cwd=REPO, env=env, start_new_session=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip


def wait_ready(app, budget: Budget, worker: subprocess.Popen) -> None:
    deadline = time.monotonic() + budget.left(60)
    while time.monotonic() < deadline:
        if worker.poll() is not None:
            raise SystemExit(f"the worker exited with status {worker.returncode}")
        if app.control.ping(timeout=0.5):
            return
    raise SystemExit("no worker answered within 60 s")


def stop(worker: subprocess.Popen | None, sig: int = signal.SIGTERM) -> None:
    if worker is None or worker.poll() is not None:
        return
    os.killpg(worker.pid, sig)
    try:
        worker.wait(timeout=20)
    except subprocess.TimeoutExpired:
        os.killpg(worker.pid, signal.SIGKILL)
        worker.wait(timeout=10)


def wait_final(jobs, budget: Budget, cap: float) -> float:
    from roboearth_web.jobs.models import Job

    t0 = time.monotonic()
    deadline = t0 + budget.left(cap)
    pks = [j.pk for j in jobs]
    while time.monotonic() < deadline:
        if not Job.objects.filter(pk__in=pks).exclude(status__in=Job.FINISHED).exists():
            break
        time.sleep(0.1)
    return time.monotonic() - t0


def wait_running(job, budget: Budget, *, progress: float = 0.15):
    deadline = time.monotonic() + budget.left(60)
    while time.monotonic() < deadline:
        job.refresh_from_db()
        if job.status == "running" and job.progress >= progress:
            return job
        if job.is_finished:
            raise SystemExit(f"job {job.pk} finished before it could be interrupted: {job.status} {job.error}")
        time.sleep(0.02)
    raise SystemExit(f"job {job.pk} did not get going within 60 s ({job.status})")


ROWS: list[tuple[str, object]] = []


def row(scenario: str, job) -> None:
    job.refresh_from_db()
    ROWS.append((scenario, job))


def report() -> int:
    say("")
    say("| job | scenario | kind | status | attempts | limit s | queued s | ran s | what happened |")
    say("|---|---|---|---|---|---|---|---|---|")
    unfinished = 0
    for scenario, job in ROWS:
        start = job.started_at or job.finished_at
        queued = (start - job.created_at).total_seconds() if start else float("nan")
        ran = (job.finished_at - job.started_at).total_seconds() if job.finished_at and job.started_at else 0.0
        if job.status == "succeeded":
            what = ", ".join(f"{k}={v}" for k, v in (job.result or {}).items() if k not in ("links", "failed_step"))
        else:
            what = job.error.splitlines()[0] if job.error else job.progress_message
        unfinished += not job.is_finished
        say(
            f"| {job.pk} | {scenario} | {job.kind} | {job.status} | {job.attempts} | {job.time_limit} | "
            f"{queued:.2f} | {ran:.2f} | {what[:100]} |"
        )
    say("")
    say(f"{len(ROWS)} jobs, {len(ROWS) - unfinished} in a final state, {unfinished} not")
    return 1 if unfinished else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=float, default=300.0, help="seconds the whole run may take")
    parser.add_argument("--redis-db", type=int, default=13, help="the Redis database used (emptied at the end)")
    args = parser.parse_args()
    budget = Budget(args.budget)
    tag = f"faults{os.getpid()}"
    db, queue = f"roboearth_{tag}", tag
    redis_url = f"redis://127.0.0.1:6379/{args.redis_db}"
    env = scratch_env(db, redis_url, queue)
    os.environ.update({k: env[k] for k in ("DJANGO_SETTINGS_MODULE", "DATABASE_URL", "REDIS_URL",
                                           "CELERY_TASK_DEFAULT_QUEUE", "JOBS_HEARTBEAT_INTERVAL")})  # fmt: skip
    say(describe(f"scratch database {db}, Redis {redis_url}, queue {queue}"))

    import psycopg

    with psycopg.connect(PG_ADMIN, autocommit=True) as admin:
        admin.execute(f'CREATE DATABASE "{db}"')
    worker = None
    try:
        import django

        django.setup()
        from django.contrib.auth import get_user_model
        from django.core.management import call_command
        from django.db import connections

        from roboearth_web.celery import app
        from roboearth_web.jobs import services as jobs
        from roboearth_web.knowledge.corpus import fixture_files, fixture_kind
        from roboearth_web.knowledge.services import document_import
        from roboearth_web.planning import services as planning

        call_command("migrate", verbosity=0)
        user = get_user_model().objects.create_user("bench", password="bench-pw-123")
        for path in fixture_files():
            document_import(owner=user, source=path.read_bytes(), file_name=path.name, kind=fixture_kind(path))
        runs = {
            name: planning.plan_run_create(
                task_iri=TASK, robot_iri=iri, environment_iri=WORLD, params=DROP_OFF, user=user
            )
            for name, iri in ROBOTS.items()
        }

        worker = start_worker(env, queue, f"{tag}-a")
        wait_ready(app, budget, worker)
        say("worker up (prefork, 2 children)")

        # 1. kill -9 of the child running a simulation
        job = planning.simulation_job_create(plan_run=runs["cob3-4"], user=user)
        job = wait_running(job, budget)
        child = int(job.worker.rsplit(":", 1)[1])
        os.kill(child, signal.SIGKILL)
        killed_at = time.monotonic()
        wait_final([job], budget, 90)
        say(f"1. killed child {child} at {job.progress:.0%} of job {job.pk}; final after "
            f"{time.monotonic() - killed_at:.2f} s")  # fmt: skip
        row("child killed", job)

        # 2. kill -9 of the whole worker, then a fresh one
        job = planning.simulation_job_create(plan_run=runs["amigo"], user=user)
        job = wait_running(job, budget)
        stop(worker, signal.SIGKILL)
        killed_at = time.monotonic()
        job.refresh_from_db()
        say(f"2. killed the whole worker during job {job.pk}: it is {job.status!r} with no worker")
        worker = start_worker(env, queue, f"{tag}-b")
        wait_ready(app, budget, worker)
        wait_final([job], budget, 90)
        say(f"   a fresh worker started; the job was final {time.monotonic() - killed_at:.2f} s after the kill")
        row("whole worker killed", job)

        # 3. a web process pointed at a dead broker
        form = {
            "task": TASK,
            "robot": ROBOTS["amigo"],
            "environment": WORLD,
            "params": "toLocation=" + DROP_OFF["toLocation"],
        }
        dead = dict(env, REDIS_URL="redis://127.0.0.1:1/0")
        out = subprocess.run(
            [sys.executable, "-c", DEAD_BROKER_CLIENT, json.dumps(form)],
            cwd=REPO, env=dead, capture_output=True, text=True, timeout=budget.left(60) or 1, check=False,
        )  # fmt: skip
        if out.returncode != 0:
            raise SystemExit(f"the dead-broker web process failed:\n{out.stderr[-2000:]}")
        answer = json.loads(out.stdout.strip().splitlines()[-1])
        first, second = answer["seconds"]
        say(f"3. background plan with REDIS_URL=redis://127.0.0.1:1/0: HTTP {answer['status']} in {first:.3f} s "
            f"(first request of the process) and {second:.3f} s, {answer['body']['error'][:40]!r}...; "
            f"the document page answered {answer['document_page']}")  # fmt: skip
        for item in answer["jobs"]:
            row("dead broker", jobs.Job.objects.get(pk=item["pk"]))

        # 4. 20 jobs at once
        def submit(i: int):
            try:
                if i < 8:
                    return "plan", planning.plan_job_create(
                        task_iri=TASK, robot_iri=ROBOTS[("amigo", "cob3-4")[i % 2]], environment_iri=WORLD,
                        params=DROP_OFF, user=user,
                    )  # fmt: skip
                if i < 16:
                    return "simulate", planning.simulation_job_create(
                        plan_run=runs[("amigo", "cob3-4")[i % 2]], user=user
                    )
                if i < 18:
                    return "1 s limit", planning.simulation_job_create(plan_run=runs["cob3-4"], user=user, time_limit=1)
                job = jobs.owl_validate_job_create(source=(REPO / "fixtures/robots/amigo.owl").read_text(), user=user)
                return "cancelled", jobs.job_cancel(job=job)
            finally:
                connections.close_all()

        t0 = time.monotonic()
        with ThreadPoolExecutor(max_workers=20) as pool:
            burst = list(pool.map(submit, range(20)))
        submitted = time.monotonic() - t0
        took = wait_final([j for _, j in burst], budget, 180)
        say(f"4. 20 jobs submitted from 20 threads in {submitted:.2f} s; all final {took:.2f} s later")
        for scenario, job in burst:
            row(f"burst: {scenario}", job)
    finally:
        stop(worker)
        try:
            from django.db import connections

            connections.close_all()
        except Exception:  # noqa: BLE001 - Django may not be set up; the database is dropped below either way
            pass
        with psycopg.connect(PG_ADMIN, autocommit=True) as admin:
            admin.execute(f'DROP DATABASE IF EXISTS "{db}" WITH (FORCE)')
        subprocess.run(["redis-cli", "-n", str(args.redis_db), "flushdb"], capture_output=True, check=False)
    return report()


if __name__ == "__main__":
    raise SystemExit(main())
