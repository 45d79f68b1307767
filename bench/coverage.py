"""The coverage matrix (issue 10 item 8): every robot (fixtures and corpus SRDL) x every recipe with
HTN annotations x every semantic map of the fixtures and the corpus: the capability verdict, then the plan
(count, length of the chosen one) or the named reason there is none, with cold and warm CPU times per cell
(matching + initial state + compiling + planning; documents parsed beforehand, parsing reported apart).
Targets: cold < 1 s, warm < 50 ms per cell.

    .venv/bin/python bench/coverage.py [--markdown] [--time-limit S]

The matrix is computed by planner/deliberation/coverage.py, which the test suite pins
(tests/deliberation/test_delib_coverage.py).
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from machine import describe  # bench/machine.py, beside this script

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from planner.deliberation.coverage import compact_table, coverage_cases, coverage_matrix, markdown_table  # noqa: E402
from planner.deliberation.sources import GraphCache  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--markdown", action="store_true", help="print the matrix as the BENCHMARKS.md table")
    parser.add_argument("--cells", action="store_true", help="with --markdown: one row per cell, with the reasons")
    parser.add_argument("--time-limit", type=float, default=30.0, metavar="S", help="planning limit per request")
    args = parser.parse_args()
    print(describe())
    graphs = GraphCache()
    t0 = time.process_time()
    cases = coverage_cases(REPO / "fixtures", REPO / "fixtures" / "corpus" / "owl", graphs)
    for case in cases:
        for s in case.sources:
            graphs.graph(s)
    print(f"{len(cases)} cells; parsing every document once: {time.process_time() - t0:.2f} s CPU")
    cells = coverage_matrix(cases, graphs=graphs, time_limit=args.time_limit)
    if args.markdown:
        print(markdown_table(cells) if args.cells else compact_table(cells))
    else:
        for c in cells:
            print(
                f"{c.recipe:<22} {c.environment:<34} {c.robot:<15} {c.verdict:<8} cold {c.cold:6.3f} s  "
                f"warm {c.warm * 1000:7.1f} ms  {c.outcome() if c.verdict != 'plan' else c.outcome()}"
            )
    colds, warms = [c.cold for c in cells], [c.warm for c in cells]
    print(
        f"cold: median {statistics.median(colds):.3f} s, max {max(colds):.3f} s (target < 1 s); "
        f"warm: median {statistics.median(warms) * 1000:.1f} ms, max {max(warms) * 1000:.1f} ms (target < 50 ms)"
    )
    for verdict in ("plan", "cannot", "refused", "no plan"):
        group = [c.warm for c in cells if c.verdict == verdict]
        if group:
            print(f"  warm, {verdict} cells ({len(group)}): max {max(group) * 1000:.1f} ms")
    slow = [c for c in cells if c.cold >= 1.0 or c.warm >= 0.05]
    for c in slow:
        print(
            f"over target: {c.recipe} / {c.environment} / {c.robot}: cold {c.cold:.3f} s, warm {c.warm * 1000:.1f} ms"
        )
    counts: dict[str, int] = {}
    for c in cells:
        counts[c.verdict] = counts.get(c.verdict, 0) + 1
    print("verdicts: " + ", ".join(f"{k} {v}" for k, v in sorted(counts.items())))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
