"""Benchmark: the paper's experiment in PyBullet (DIRECT mode) by both robots.

For Amigo's and the Care-O-bot's paper plans (``tests/simulator/data``) on ``fixtures/environment/
paper-world.owl``: simulated time, wall time of the run (world build included, map parsing not), their
ratio (real-time factor; target >= 20x on one core), CPU time and its ratio (steadier on a shared
machine), physics steps per wall second, and the time and size of writing the meshcat replay. The
median of ``--repeat`` runs is kept.  Usage::

    .venv/bin/python bench/simulate.py [--repeat N] [--markdown]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

from machine import describe  # bench/machine.py, beside this script

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from simulator.execution import run_plan  # noqa: E402
from simulator.plan_input import read_plan  # noqa: E402
from simulator.replay import write_replay_html  # noqa: E402
from simulator.semantic_map import read_semantic_map  # noqa: E402

CASES = (("amigo", "amigo-paper-plan.json"), ("cob3-4", "cob-paper-plan.shop"))


def measure(world_map, robot: str, plan: str):
    steps = read_plan(REPO / "tests" / "simulator" / "data" / plan)
    cpu0 = time.process_time()
    report = run_plan(world_map, robot, steps)
    cpu = time.process_time() - cpu0
    if not report.success:
        raise SystemExit(f"{robot}: the paper plan failed: {report.failed_step}")
    t0 = time.perf_counter()
    page = write_replay_html(report.recording)
    replay = time.perf_counter() - t0
    return {
        "sim": report.sim_time,
        "wall": report.wall_time,
        "cpu": cpu,
        "steps": report.physics_steps,
        "replay": replay,
        "replay_mb": len(page.encode()) / 1e6,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3, help="runs per robot; the median is kept")
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    args = ap.parse_args(argv)
    world_map = read_semantic_map(REPO / "fixtures" / "environment" / "paper-world.owl")
    rows = []
    for robot, plan in CASES:
        runs = [measure(world_map, robot, plan) for _ in range(args.repeat)]
        med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
        med["rtf"] = med["sim"] / med["wall"]
        med["rtf_cpu"] = med["sim"] / med["cpu"]
        med["steps_s"] = med["steps"] / med["wall"]
        rows.append((robot, med))
    header = (
        "robot",
        "sim s",
        "wall s",
        "RTF",
        "CPU s",
        "RTF (CPU)",
        "physics steps",
        "steps/s",
        "replay write s",
        "replay MB",
    )

    def fmt(m: dict[str, float]) -> tuple[str, ...]:
        return (
            f"{m['sim']:.1f}",
            f"{m['wall']:.2f}",
            f"{m['rtf']:.0f}x",
            f"{m['cpu']:.2f}",
            f"{m['rtf_cpu']:.0f}x",
            f"{m['steps']:.0f}",
            f"{m['steps_s']:.0f}",
            f"{m['replay']:.2f}",
            f"{m['replay_mb']:.1f}",
        )

    if args.markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for robot, m in rows:
            print("| " + " | ".join((robot,) + fmt(m)) + " |")
    else:
        print("  ".join(f"{h:>14}" for h in header))
        for robot, m in rows:
            print("  ".join(f"{v:>14}" for v in (robot,) + fmt(m)))
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"\nmachine: {describe(f'load average {load:.2f}')}; median of {args.repeat} run(s) per robot, "
        "1/120 s physics steps"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
