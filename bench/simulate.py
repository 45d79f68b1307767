"""Benchmark: the paper's experiment in PyBullet (DIRECT mode) by both robots.

For Amigo's and the Care-O-bot's paper plans (``tests/simulator/data``) on ``fixtures/environment/
paper-world.owl``: simulated time, wall time of the run (world build included, map parsing not), their
ratio (real-time factor, one core), CPU time and its ratio (steadier on a shared machine), physics
steps per wall second, and the time and size of writing the meshcat replay. The median of ``--repeat``
runs is kept.

Then the scale series: the same runs in the paper world with 50, 200 and 800 more static boxes
(``simulator.clutter.with_boxes``), as real-time factors (wall and CPU), against the targets: the paper
world >= 30x and the 800-box world >= 20x with the box models.  Usage::

Then, with ``--real``, the same plans on the real corpus URDFs (``fixtures/corpus/robots``, meshes and
all), in the same series of worlds: the real-time factor of the run (URDF loading included; the target,
>= 10x, is the paper world's) and how far the plan got.  Usage::

    .venv/bin/python bench/simulate.py [--repeat N] [--markdown] [--series-only] [--real] [--code DIR]

``--code DIR`` imports ``simulator`` (and ``planner``) from DIR instead of this checkout (e.g. an older
revision unpacked with ``git archive REV simulator planner | tar -x -C DIR``), so that old and new code
are measured on the same machine under the same load; maps, plans and URDFs still come from here.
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
if "--code" in sys.argv[:-1]:  # before the imports below: the code measured comes from there
    sys.path.insert(0, str(Path(sys.argv[sys.argv.index("--code") + 1]).resolve()))

from simulator.clutter import with_boxes  # noqa: E402
from simulator.execution import run_plan  # noqa: E402
from simulator.plan_input import read_plan  # noqa: E402
from simulator.replay import write_replay_html  # noqa: E402
from simulator.semantic_map import read_semantic_map  # noqa: E402

CASES = (("amigo", "amigo-paper-plan.json"), ("cob3-4", "cob-paper-plan.shop"))
SERIES = (0, 50, 200, 800)  # static boxes added to the paper world
TARGETS = {0: 30.0, 800: 20.0}  # real-time factor the box models must reach in these worlds
REAL = (
    ("amigo", REPO / "fixtures" / "corpus" / "robots" / "amigo" / "amigo.urdf", "amigo-paper-plan.json"),
    ("cob3-4", REPO / "fixtures" / "corpus" / "robots" / "cob3-4" / "cob3-4.urdf", "cob-paper-plan.shop"),
)
REAL_TARGET = 10.0


def measure(world_map, robot: str, plan: str, replay: bool = True):
    steps = read_plan(REPO / "tests" / "simulator" / "data" / plan)
    cpu0 = time.process_time()
    report = run_plan(world_map, robot, steps)
    cpu = time.process_time() - cpu0
    if not report.success:
        raise SystemExit(f"{robot}: the paper plan failed: {report.failed_step}")
    result = {"sim": report.sim_time, "wall": report.wall_time, "cpu": cpu, "steps": report.physics_steps}
    if replay:
        t0 = time.perf_counter()
        page = write_replay_html(report.recording)
        result["replay"] = time.perf_counter() - t0
        result["replay_mb"] = len(page.encode()) / 1e6
    return result


def series(world_map, repeat: int, markdown: bool) -> bool:
    """The scale series; True when every target holds (on the CPU-time factor, steadier under load)."""
    header = ["world", "bodies"] + [f"{robot} {k}" for robot, _ in CASES for k in ("RTF", "RTF (CPU)")]
    rows, ok = [], True
    for n in SERIES:
        m = with_boxes(world_map, n)
        cells = [("paper world" if n == 0 else f"+{n} boxes"), str(len(m.objects))]
        for robot, plan in CASES:
            runs = [measure(m, robot, plan, replay=False) for _ in range(repeat)]
            sim = statistics.median(r["sim"] for r in runs)
            rtf = sim / statistics.median(r["wall"] for r in runs)
            rtf_cpu = sim / statistics.median(r["cpu"] for r in runs)
            target = TARGETS.get(n)
            mark = "" if target is None else (" ok" if rtf_cpu >= target else f" < {target:.0f}x")
            ok = ok and (target is None or rtf_cpu >= target)
            cells += [f"{rtf:.0f}x", f"{rtf_cpu:.0f}x{mark}"]
        rows.append(cells)
    print()
    _table(header, rows, markdown)
    targets = ", ".join(f"{'paper world' if n == 0 else f'+{n} boxes'} >= {t:.0f}x" for n, t in TARGETS.items())
    print(f"targets (box models, CPU-time factor): {targets}: {'met' if ok else 'NOT met'}")
    return ok


def real_models(world_map, repeat: int, markdown: bool, worlds=SERIES) -> bool:
    """The paper plans on the real URDFs, in the paper world and with the scale series' boxes: real-time
    factor and how far each plan got (the target, >= 10x, is the paper world's)."""
    header = ["robot", "URDF", "world", "sim s", "wall s", "RTF", "RTF (CPU)", "steps done", "first failure"]
    rows, ok = [], True
    for n in worlds:
        m = with_boxes(world_map, n)
        for robot, urdf, plan in REAL:
            steps = read_plan(REPO / "tests" / "simulator" / "data" / plan)
            runs = []
            for _ in range(repeat):
                cpu0 = time.process_time()
                report = run_plan(m, urdf, steps, record=False)
                runs.append((report, time.process_time() - cpu0))
            report = runs[0][0]
            sim = statistics.median(r.sim_time for r, _ in runs)
            rtf = sim / statistics.median(r.wall_time for r, _ in runs)
            rtf_cpu = sim / statistics.median(c for _, c in runs)
            done = sum(s.outcome == "done" for s in report.steps)
            failed = report.failed_step
            if n == 0:
                ok = ok and report.success and rtf_cpu >= REAL_TARGET
            rows.append(
                [
                    robot,
                    urdf.name,
                    "paper world" if n == 0 else f"+{n} boxes",
                    f"{sim:.1f}",
                    f"{statistics.median(r.wall_time for r, _ in runs):.2f}",
                    f"{rtf:.0f}x",
                    f"{rtf_cpu:.0f}x" + (" ok" if n == 0 and rtf_cpu >= REAL_TARGET else ""),
                    f"{done} of {report.total_steps}",
                    f"{' '.join(failed.step)}: {failed.reason}" if failed else "-",
                ]
            )
    print()
    _table(header, rows, markdown)
    verdict = "met" if ok else "NOT met"
    print(f"target (real URDFs, paper world): every plan succeeds at >= {REAL_TARGET:.0f}x (CPU): {verdict}")
    return ok


def _table(header, rows, markdown: bool) -> None:
    if markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for cells in rows:
            print("| " + " | ".join(cells) + " |")
    else:
        print("  ".join(f"{h:>14}" for h in header))
        for cells in rows:
            print("  ".join(f"{v:>14}" for v in cells))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3, help="runs per robot; the median is kept")
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    ap.add_argument("--series-only", action="store_true", help="only the scale series")
    ap.add_argument("--real", action="store_true", help="also run the paper plans on the real corpus URDFs")
    ap.add_argument("--code", type=Path, default=REPO, help="directory holding the simulator package to measure")
    args = ap.parse_args(argv)
    world_map = read_semantic_map(REPO / "fixtures" / "environment" / "paper-world.owl")
    if not args.series_only:
        paper_table(world_map, args.repeat, args.markdown)
    ok = series(world_map, args.repeat, args.markdown)
    if args.real:
        ok = real_models(world_map, args.repeat, args.markdown) and ok
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(
        f"\nmachine: {describe(f'load average {load:.2f}')}; median of {args.repeat} run(s) per robot, "
        f"1/120 s physics steps; code from {args.code}"
    )
    return 0 if ok else 1


def paper_table(world_map, repeat: int, markdown: bool) -> None:
    rows = []
    for robot, plan in CASES:
        runs = [measure(world_map, robot, plan) for _ in range(repeat)]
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

    _table(header, [(robot,) + fmt(m) for robot, m in rows], markdown)


if __name__ == "__main__":
    sys.exit(main())
