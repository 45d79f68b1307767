"""Benchmark: the SHOP2-semantics planner on SHOP3's own problems, against SHOP3's times.

Runs every blocks-world and logistics problem of ``fixtures/corpus/shop`` (first plan), checks each
plan with the independent validator (every step applicable, protections respected, the goal atoms of
the task true at the end), compares it with SHOP3's reference plan, and prints per problem our CPU
time, SHOP3's CPU time from the benchmark README, and their ratio; then the median ratio and the
machine.  Usage::

    .venv/bin/python bench/planner.py [--quick] [--repeat N] [--markdown]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time
from pathlib import Path

from machine import describe  # bench/machine.py, beside this script

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planner.shop import find_plans, parse_domain, parse_plan, parse_problems  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "shop"))
from shop_cases import benchmark_cases, shop3_figures  # noqa: E402  (tests/shop/shop_cases.py)

from planner.shop.validate import validate_plan  # noqa: E402


def goal_atoms(case, problem):
    """Atoms the top tasks ask for: blocks' goal list, logistics' (obj-at package location)."""
    tasks = list(problem.tasks.atoms())
    if case.family == "blocks":
        return [tuple(a) for a in tasks[0].args[0] if a[0] != "clear"]
    return [(t.name,) + tuple(t.args) for t in tasks]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="blocks 100 and logistics k=1 only")
    ap.add_argument("--repeat", type=int, default=1, help="runs per problem; the median CPU time is kept")
    ap.add_argument("--markdown", action="store_true", help="print a Markdown table")
    args = ap.parse_args(argv)

    figures = shop3_figures()
    cases = benchmark_cases()
    if args.quick:
        cases = [c for c in cases if c.name == "bw_ran_100_1" or c.name.endswith("-1")]
    domains, problems = {}, {}
    rows = []
    for case in cases:
        if case.domain_file not in domains:
            domains[case.domain_file] = parse_domain(case.domain_file.read_text(), str(case.domain_file))
        if case.problem_file not in problems:
            problems[case.problem_file] = {
                p.name: p for p in parse_problems(case.problem_file.read_text(), str(case.problem_file))
            }
        domain, problem = domains[case.domain_file], problems[case.problem_file][case.name]
        cpu_times, wall = [], 0.0
        for _ in range(args.repeat):
            c0, w0 = time.process_time(), time.perf_counter()
            result = find_plans(domain, problem)
            cpu_times.append(time.process_time() - c0)
            wall = time.perf_counter() - w0
        ours = statistics.median(cpu_times)
        plan = result.plans[0] if result.plans else None
        valid = False
        reached = False
        identical = False
        if plan is not None:
            v = validate_plan(domain, problem, plan.steps)
            valid = v.ok
            reached = valid and all(a in v.final_state for a in goal_atoms(case, problem))
            ref = parse_plan(case.expected_file.read_text(), str(case.expected_file))
            identical = [s.call() for s in plan.steps] == [s.call() for s in ref.steps]
        fig = figures[case.name]
        ratio = ours / fig.cpu_seconds if fig.cpu_seconds else float("nan")
        rows.append(
            (
                case.name,
                len(plan.steps) if plan else 0,
                len(plan.actions) if plan else 0,
                fig.len_act,
                ours,
                wall,
                fig.cpu_seconds,
                ratio,
                valid and reached,
                identical,
            )
        )

    head = (
        "problem",
        "steps",
        "actions",
        "shop3_act",
        "ours_cpu_s",
        "ours_wall_s",
        "shop3_cpu_s",
        "ratio",
        "valid",
        "identical",
    )
    if args.markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for r in rows:
            print(
                f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]:.4f} | {r[5]:.4f} | {r[6]:.4f} | {r[7]:.2f} | "
                f"{'yes' if r[8] else 'NO'} | {'yes' if r[9] else 'no'} |"
            )
    else:
        print(
            f"{head[0]:16s} {'steps':>6s} {'acts':>6s} {'shop3':>6s} {'ours_cpu':>9s} {'wall':>8s} "
            f"{'shop3':>8s} {'ratio':>6s} valid identical"
        )
        for r in rows:
            print(
                f"{r[0]:16s} {r[1]:6d} {r[2]:6d} {r[3]:6d} {r[4]:9.4f} {r[5]:8.4f} {r[6]:8.4f} {r[7]:6.2f} "
                f"{'yes' if r[8] else 'NO ':5s} {'yes' if r[9] else 'no'}"
            )
    ratios = [r[7] for r in rows]
    by_family = {}
    for r, case in zip(rows, cases):
        by_family.setdefault(case.family, []).append(r)
    print()
    for fam, rs in by_family.items():
        print(
            f"{fam}: {len(rs)} problems, {sum(r[8] for r in rs)} valid, {sum(r[9] for r in rs)} identical "
            f"to SHOP3's plan, our CPU {sum(r[4] for r in rs):.2f} s vs SHOP3 {sum(r[6] for r in rs):.2f} s, "
            f"median ratio {statistics.median(r[7] for r in rs):.2f}"
        )
    print(f"median ratio (ours / SHOP3), all {len(rows)} problems: {statistics.median(ratios):.2f}")
    print(f"machine: {describe(platform.python_implementation(), platform.machine())}")
    return 0 if all(r[8] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
