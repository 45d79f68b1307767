"""Load benchmark of the pages robots and people hit: gunicorn (2 workers) on PostgreSQL with the demo
knowledge, concurrency 8, a fixed number of requests per page, loopback only. Prints the machine, then
per page the first (cold) request and, warm, p50 / p95 latency and requests per second.

    .venv/bin/python bench/load.py [--requests N] [--concurrency C] [--database-url URL] [--keep]

It creates a scratch PostgreSQL database (default postgres://postgres@127.0.0.1:5432/roboearth_bench,
dropped at the end unless --keep), runs ``manage.py migrate`` and ``load_demo`` on it, starts gunicorn
on a free loopback port with the production settings (``DJANGO_SECURE_COOKIES=0``: plain HTTP), and
measures with threads and urllib (no compression asked, like ``ab``; the knowrob page is measured
gzipped too). Targets (issue 9): document page p50 < 30 ms; API list >= 200 req/s; the knowrob page
and its Turtle < 100 ms warm; recipe feasibility < 100 ms warm.
"""

from __future__ import annotations

import argparse
import os
import secrets
import socket
import statistics
import subprocess
import sys
import time
import urllib.error
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from urllib.parse import urlsplit, urlunsplit

from machine import describe  # bench/machine.py, beside this script

REPO = Path(__file__).resolve().parent.parent
PYTHON = sys.executable
KNOWROB = "knowrob_knowrob__ias_knowledge_base_owl_knowrob"
PAGES = [  # (label, path, extra headers, target)
    ("API document list (50)", "/api/documents/?limit=50", {}, ">= 200 req/s"),
    ("document page (amigo)", "/documents/amigo/", {}, "p50 < 30 ms"),
    ("knowrob.owl page", f"/documents/{KNOWROB}/", {}, "< 100 ms warm"),
    ("knowrob.owl page, gzip", f"/documents/{KNOWROB}/", {"Accept-Encoding": "gzip"}, "(browsers)"),
    ("knowrob.owl as Turtle", f"/api/documents/{KNOWROB}/source/?format=turtle", {}, "< 100 ms warm"),
    ("recipe feasibility", "/plan/recipe/transport-drink/", {}, "< 100 ms warm"),
]


def _admin_url(database_url: str) -> tuple[str, str]:
    parts = urlsplit(database_url)
    name = parts.path.lstrip("/")
    if parts.scheme not in ("postgres", "postgresql") or not name:
        raise SystemExit(f"--database-url must be a PostgreSQL URL with a database name, not {database_url!r}")
    if parts.hostname not in ("127.0.0.1", "localhost", "::1"):
        raise SystemExit("the benchmark runs on loopback only: use a PostgreSQL on 127.0.0.1")
    return urlunsplit(parts._replace(path="/postgres")), name


def _psql(admin_url: str, statement: str) -> None:
    import psycopg

    with psycopg.connect(admin_url, autocommit=True) as connection:
        connection.execute(statement)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _get(url: str, headers: dict[str, str]) -> tuple[float, int, int]:
    request = urllib.request.Request(url, headers=headers)
    started = time.perf_counter()
    try:
        with urllib.request.urlopen(request, timeout=60) as response:
            body = response.read()
            status = response.status
    except urllib.error.HTTPError as error:
        body, status = error.read(), error.code
    return time.perf_counter() - started, status, len(body)


def _measure(base: str, path: str, headers: dict[str, str], requests: int, concurrency: int) -> dict:
    url = base + path
    cold, status, size = _get(url, headers)
    if status != 200:
        raise SystemExit(f"{path} answered {status}")
    for _ in range(4 * concurrency):  # every worker process warm
        _get(url, headers)
    started = time.perf_counter()
    with ThreadPoolExecutor(concurrency) as pool:
        results = list(pool.map(lambda _: _get(url, headers), range(requests)))
    elapsed = time.perf_counter() - started
    bad = [s for _, s, _ in results if s != 200]
    if bad:
        raise SystemExit(f"{path}: {len(bad)} of {requests} requests failed ({sorted(set(bad))})")
    latencies = sorted(t for t, _, _ in results)
    return {
        "cold": cold,
        "p50": statistics.median(latencies),
        "p95": latencies[int(0.95 * (len(latencies) - 1))],
        "rps": requests / elapsed,
        "bytes": size,
    }


def _measure_ab(base: str, path: str, headers: dict[str, str], requests: int, concurrency: int) -> dict:
    """The same figures measured by ApacheBench (``ab``, a C client), so the client takes little of the
    machine's CPU from the server it measures."""
    import re
    import shutil

    ab = shutil.which("ab")
    if ab is None:
        raise SystemExit("--client ab needs ApacheBench: apt-get install -y apache2-utils")
    url = base + path
    cold, status, size = _get(url, headers)
    if status != 200:
        raise SystemExit(f"{path} answered {status}")
    for _ in range(4 * concurrency):
        _get(url, headers)
    command = [ab, "-q", "-n", str(requests), "-c", str(concurrency)]
    for key, value in headers.items():
        command += ["-H", f"{key}: {value}"]
    out = subprocess.run([*command, url], capture_output=True, text=True, check=True).stdout
    # ab counts a response whose length differs from the first one's as "failed" (Length: N): a page
    # that varies per response (the gzip stream) is not a failure; refused or broken connections are
    broken = re.search(r"\(Connect: (\d+), Receive: (\d+), Length: \d+, Exceptions: (\d+)\)", out)
    non_2xx = re.search(r"Non-2xx responses:\s+(\d+)", out)
    if (broken and any(int(n) for n in broken.groups())) or non_2xx:
        raise SystemExit(f"{path}: ab saw failed or non-2xx responses:\n{out}")
    percent = {int(m.group(1)): float(m.group(2)) for m in re.finditer(r"^\s+(\d+)%\s+(\d+)", out, re.M)}
    return {
        "cold": cold,
        "p50": percent[50] / 1000,
        "p95": percent[95] / 1000,
        "rps": float(re.search(r"Requests per second:\s+([\d.]+)", out).group(1)),
        "bytes": size,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=400, help="requests per page (default 400)")
    parser.add_argument("--concurrency", type=int, default=8)
    parser.add_argument("--workers", type=int, default=2, help="gunicorn workers (default 2)")
    parser.add_argument("--database-url", default="postgres://postgres@127.0.0.1:5432/roboearth_bench")
    parser.add_argument("--keep", action="store_true", help="keep the scratch database")
    parser.add_argument(
        "--client",
        choices=("python", "ab"),
        default="python",
        help="python threads with urllib (default), or ApacheBench, whose C client leaves the server the CPU",
    )
    args = parser.parse_args()
    if not 1 <= args.requests <= 10_000 or not 1 <= args.concurrency <= 64:
        raise SystemExit("--requests must be 1..10000 and --concurrency 1..64 (a bounded benchmark)")
    admin_url, name = _admin_url(args.database_url)
    port = _free_port()
    env = {
        k: v
        for k, v in os.environ.items()
        if not k.startswith(("DJANGO_", "REDIS_URL", "CELERY_", "DATABASE_", "ROBOEARTH_TEST"))
    }
    env |= {
        "DATABASE_URL": args.database_url,
        "DATABASE_CONN_MAX_AGE": "60",
        "DJANGO_SETTINGS_MODULE": "roboearth_web.settings.production",
        "DJANGO_SECRET_KEY": secrets.token_urlsafe(48),
        "DJANGO_ALLOWED_HOSTS": "127.0.0.1",
        "DJANGO_SECURE_COOKIES": "0",
        "DEMO_PASSWORD": secrets.token_urlsafe(12),
        "LOG_LEVEL": "WARNING",
    }
    print(
        describe(f"gunicorn {args.workers} workers, PostgreSQL, concurrency {args.concurrency}, client {args.client}")
    )
    _psql(admin_url, f'DROP DATABASE IF EXISTS "{name}"')
    _psql(admin_url, f'CREATE DATABASE "{name}"')
    server = None
    try:
        started = time.perf_counter()
        for command in (["migrate", "--noinput", "-v0"], ["load_demo"]):
            subprocess.run([PYTHON, "manage.py", *command], cwd=REPO, env=env, check=True, stdout=subprocess.DEVNULL)
        print(f"scratch database {name}: migrate + load_demo in {time.perf_counter() - started:.1f} s")
        gunicorn = str(Path(PYTHON).with_name("gunicorn"))
        server = subprocess.Popen(
            [gunicorn, "roboearth_web.wsgi", "-b", f"127.0.0.1:{port}", "-w", str(args.workers), "--timeout", "120"],
            cwd=REPO,
            env=env,
            stderr=subprocess.DEVNULL,
        )
        base = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 60
        while True:
            try:
                _get(base + "/api/schema/", {})
                break
            except OSError:
                if server.poll() is not None or time.monotonic() > deadline:
                    raise SystemExit("gunicorn did not start") from None
                time.sleep(0.3)
        print(f"{'page':26} {'bytes':>9} {'cold ms':>8} {'p50 ms':>7} {'p95 ms':>7} {'req/s':>7}  target")
        for label, path, headers, target in PAGES:
            measure = _measure_ab if args.client == "ab" else _measure
            m = measure(base, path, headers, args.requests, args.concurrency)
            print(
                f"{label:26} {m['bytes']:>9,} {m['cold'] * 1000:>8.0f} {m['p50'] * 1000:>7.1f} "
                f"{m['p95'] * 1000:>7.1f} {m['rps']:>7.0f}  {target}"
            )
    finally:
        if server is not None:
            server.terminate()
            server.wait(timeout=30)
        if not args.keep:
            _psql(admin_url, f'DROP DATABASE IF EXISTS "{name}"')
    return 0


if __name__ == "__main__":
    sys.exit(main())
