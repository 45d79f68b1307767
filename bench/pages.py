"""Page timings of issue 14: the start page, a large document (knowrob.owl), recipe feasibility, a plan
page (with the SVG decomposition tree) and the compare page, each cold (first request) and warm (median
and worst of N), for an anonymous visitor and for a signed-in user (whose pages are always rendered).
Target: each under 300 ms warm.

    .venv/bin/python bench/pages.py [--requests N] [--keep DIR]

A scratch SQLite database in a temporary folder gets ``migrate`` and ``load_demo`` (the corpus and the
paper's fixtures) and two plan runs (Amigo and the Care-O-bot); the pages are requested in-process
through Django's test client (the whole view, template and middleware stack, no network), so the figures
are the server's time for a page.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from machine import describe  # bench/machine.py, beside this script

REPO = Path(__file__).resolve().parent.parent
KNOWROB = "knowrob_knowrob__ias_knowledge_base_owl_knowrob"
TARGET_MS = 300.0
KB = "http://roboearth-deliberation.org/kb/"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=15, help="warm requests per page (default 15)")
    parser.add_argument("--keep", help="use (and keep) this folder for the database instead of a temporary one")
    args = parser.parse_args()
    folder = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bench-pages-"))
    folder.mkdir(parents=True, exist_ok=True)
    os.environ["DATABASE_URL"] = f"sqlite:///{folder / 'bench.sqlite3'}"
    os.environ.setdefault("DJANGO_SETTINGS_MODULE", "roboearth_web.settings.local")
    os.environ["DJANGO_DEBUG"] = "0"
    os.environ.setdefault("DEMO_PASSWORD", "bench-password-1")
    sys.path.insert(0, str(REPO))
    import django

    django.setup()
    from django.conf import settings
    from django.contrib.auth import get_user_model
    from django.core.management import call_command
    from django.test import Client

    settings.ALLOWED_HOSTS = ["*"]
    print(describe())
    started = time.perf_counter()
    call_command("migrate", verbosity=0)
    if not get_user_model().objects.filter(username="demo").exists():
        call_command("load_demo", verbosity=0)
    print(f"database ready in {time.perf_counter() - started:.1f} s ({folder})")

    from roboearth_web.planning import services
    from roboearth_web.planning.models import PlanRun

    user = get_user_model().objects.get(username="demo")
    runs = list(PlanRun.objects.order_by("pk")[:2])
    if len(runs) < 2:
        runs = [
            services.plan_run_create(
                user=user,
                task_iri=KB + "transport-drink.owl#TransportADrink",
                robot_iri=KB + robot,
                environment_iri=KB + "paper-world.owl#paper-world-map",
                params={"knowrob:toLocation": KB + "paper-world.owl#bed1-top"},
            )
            for robot in ("amigo.owl#amigo-robot1", "cob3-4.owl#cob3-4-robot1")
        ]
    pages = [
        ("start page", "/"),
        ("knowrob.owl document page", f"/documents/{KNOWROB}/"),
        ("recipe feasibility", "/plan/recipe/transport-drink/"),
        ("plan page (SVG tree)", f"/plan/runs/{runs[1].pk}/"),
        ("compare page (2 runs)", f"/plan/compare/?runs={runs[0].pk},{runs[1].pk}"),
    ]
    anonymous = Client()
    signed_in = Client()
    signed_in.force_login(user)
    failed = False
    print(f"{'page':34} {'visitor':10} {'cold ms':>8} {'p50 ms':>8} {'max ms':>8}  target")
    for label, path in pages:
        for who, client in (("anonymous", anonymous), ("signed in", signed_in)):
            times = []
            for _ in range(args.requests + 1):
                t = time.perf_counter()
                response = client.get(path, HTTP_HOST="127.0.0.1")
                times.append((time.perf_counter() - t) * 1000)
                if response.status_code != 200:
                    raise SystemExit(f"{path}: HTTP {response.status_code}")
            cold, warm = times[0], times[1:]
            p50 = statistics.median(warm)
            ok = p50 < TARGET_MS
            failed |= not ok
            print(
                f"{label:34} {who:10} {cold:8.1f} {p50:8.1f} {max(warm):8.1f}  "
                f"< {TARGET_MS:.0f} ms warm: {'met' if ok else 'MISSED'}"
            )
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
