"""Benchmark: the SHOP2-semantics planner on SHOP3's own problems, against SHOP3's times.

Runs every blocks-world and logistics problem of ``fixtures/corpus/shop`` (first plan), checks each
plan with the independent validator (every step applicable, protections respected, the goal atoms of
the task true at the end), compares it with SHOP3's reference plan, and prints per problem our CPU
time, SHOP3's CPU time from the benchmark README, and their ratio; then the median ratio and the
machine.

Then the HDDL table (IPC 2020 total-order domains, the five smallest problems of each, a CPU-time
limit per problem, depth-first and iterative-deepening search): problems solved, and every plan
checked by the HDDL verifier in the IPC 2020 plan format.  It runs on the sample vendored in
``fixtures/corpus/hddl``, or on the whole IPC 2020 set with ``--hddl DIR`` (a checkout of
panda-planner-dev/ipc2020-domains, or its ``total-order`` folder).

Then how closely time limits are kept: in-process searches that only a limit stops (endless
recursion, an exponential proof, a state that grows with every step), and ``python -m planner shop
--timeout S`` on growing states, wall time against the limit (the tests pin where a search stops, not
how fast).  Usage::

    .venv/bin/python bench/planner.py [--quick] [--repeat N] [--markdown] [--timeout S]
    .venv/bin/python bench/planner.py --hddl-only [--hddl DIR] [--hddl-limit S] [--hddl-which first,id-first]
"""

from __future__ import annotations

import argparse
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import describe  # bench/machine.py, beside this script

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from planner.shop import find_plans, parse_domain, parse_plan, parse_problems  # noqa: E402
from planner.shop.loader import parse_domains  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "shop"))
from shop_cases import (  # noqa: E402  (tests/shop/shop_cases.py)
    SHOP3_EXAMPLES,
    benchmark_cases,
    example_sets,
    shop3_figures,
    shop3_runs,
)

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
    ap.add_argument(
        "--timeout", type=float, help="the --timeout of the command-line runs on growing states (default 2, 10 in full)"
    )
    ap.add_argument("--hddl", type=Path, help="an IPC 2020 domains checkout (default: the vendored sample)")
    ap.add_argument("--hddl-limit", type=float, default=10.0, help="CPU seconds per HDDL problem (default 10)")
    ap.add_argument(
        "--hddl-which", default="first,id-first", help="search modes for the HDDL table (default first,id-first)"
    )
    ap.add_argument("--hddl-only", action="store_true", help="only the HDDL table")
    args = ap.parse_args(argv)
    if args.hddl_only:
        hddl_table(args.hddl, args.hddl_limit, args.hddl_which.split(","), args.markdown)
        print(f"machine: {describe(platform.python_implementation(), platform.machine())}")
        return 0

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
    print()
    examples_ok = shop3_examples_table(args.repeat, args.quick, args.markdown)
    print()
    hddl_table(args.hddl, args.hddl_limit, args.hddl_which.split(","), args.markdown)
    print()
    limits_in_process()
    limits_on_the_command_line(args.timeout or (2.0 if args.quick else 10.0))
    print(f"machine: {describe(platform.python_implementation(), platform.machine())}")
    return 0 if all(r[8] for r in rows) and examples_ok else 1


def shop3_examples_table(repeat: int, quick: bool, markdown: bool) -> bool:
    """SHOP3's other examples (fixtures/corpus/shop3-examples): per domain, how many problems plan,
    how many plans equal SHOP3's step for step, and the median of our CPU time over SHOP3's (SHOP3's
    first problem of a set also pays for compiling its domain; ours is planned once before timing, so
    the median, not the sum, is the figure to read).  ``quick``: openstacks up to 20 orders."""
    head = ("domain", "problems", "planned", "identical", "ours_cpu_s", "shop3_cpu_s", "median_ratio")
    out = []
    for ex in example_sets():
        domains = parse_domains((SHOP3_EXAMPLES / ex.domain_file).read_text(), str(SHOP3_EXAMPLES / ex.domain_file))
        runs: dict[str, list] = {}
        for r in shop3_runs(ex.name):
            runs.setdefault(r.file, []).append(r)
        n = planned = identical = 0
        ours_total = shop3_total = 0.0
        ratios = []
        for pf in ex.problem_files:
            problems = parse_problems((SHOP3_EXAMPLES / pf).read_text(), str(SHOP3_EXAMPLES / pf))
            for problem, run in zip(problems, runs.get(pf, [])):
                if quick and any(f"p{k}_" in problem.name for k in (30, 40, 50)):
                    continue
                domain = next((d for d in domains if d.name == problem.domain_name), domains[0])
                cpu = []
                for _ in range(repeat):
                    c0 = time.process_time()
                    result = find_plans(domain, problem)
                    cpu.append(time.process_time() - c0)
                n += 1
                ours = statistics.median(cpu)
                expected = list(run.plans[0]) if run.plans else None
                got = [s.call() for s in result.plans[0].steps] if result.plans else None
                ok = got == expected and (got is None or validate_plan(domain, problem, result.plans[0].steps).ok)
                planned += bool(result.plans) or (expected is None and not result.limit)
                identical += ok
                ours_total += ours
                shop3_total += run.cpu_seconds
                if run.cpu_seconds > 0:
                    ratios.append(ours / run.cpu_seconds)
        out.append((ex.name, n, planned, identical, ours_total, shop3_total, statistics.median(ratios)))
    if markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
        for r in out:
            print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]} | {r[4]:.3f} | {r[5]:.3f} | {r[6]:.2f} |")
    else:
        cols = f"{'probs':>5s} {'planned':>7s} {'identical':>9s} {'ours_cpu':>9s} {'shop3':>8s} ratio"
        print(f"{'SHOP3 examples':18s} {cols}")
        for r in out:
            print(f"{r[0]:18s} {r[1]:5d} {r[2]:7d} {r[3]:9d} {r[4]:9.3f} {r[5]:8.3f} {r[6]:5.2f}")
    return all(r[1] == r[2] == r[3] for r in out)


HDDL_SAMPLE = Path(__file__).resolve().parents[1] / "fixtures" / "corpus" / "hddl"


def hddl_sets(root: Path | None) -> list[tuple[str, list[tuple[Path, Path]]]]:
    """Per domain folder: its five smallest problems (by file size) with their domain files (one
    ``domain.hddl``, or ``NAME-domain.hddl`` beside each ``NAME.hddl`` as in Entertainment, Monroe)."""
    base = root or HDDL_SAMPLE
    if (base / "total-order").is_dir():
        base = base / "total-order"
    out = []
    for folder in sorted(p for p in base.iterdir() if p.is_dir()):
        problems = [p for p in folder.glob("*.hddl") if "domain" not in p.name]
        pairs = []
        for p in sorted(problems, key=lambda p: (p.stat().st_size, p.name))[:5]:
            d = folder / "domain.hddl"
            if not d.exists():
                d = folder / (p.stem + "-domain.hddl")
            pairs.append((d, p))
        if pairs:
            out.append((folder.name, pairs))
    return out


def hddl_table(root: Path | None, limit: float, modes: list[str], markdown: bool) -> None:
    """Solved counts on IPC 2020 total-order HDDL problems (see the module's text)."""
    from planner.shop.errors import ShopError
    from planner.shop.hddl import ipc_plan, load
    from planner.shop.validate import verify_hddl_plan

    sets = hddl_sets(root)
    rows = []
    refusals: list[str] = []
    head = ["domain", "problems", *(f"solved {m}" for m in modes), "verified " + "/".join(modes)]
    head.append(f"median cpu s ({modes[0]})")
    print(f"HDDL, IPC 2020 total order ({'vendored sample' if root is None else root}), {limit:g} CPU s per problem:")
    if markdown:
        print("| " + " | ".join(head) + " |")
        print("|" + "---|" * len(head))
    for name, pairs in sets:
        solved = {m: 0 for m in modes}
        verified = {m: 0 for m in modes}
        cpu: dict[str, list[float]] = {m: [] for m in modes}
        for dpath, ppath in pairs:
            try:
                c0 = time.process_time()
                t = load(dpath.read_text(), ppath.read_text(), str(dpath), str(ppath))
                read = time.process_time() - c0
            except ShopError as exc:
                refusals.append(f"{name}/{ppath.name}: {exc}")
                continue
            for mode in modes:
                c0 = time.process_time()
                try:
                    budget = max(limit - read, 0.01)  # reading counts against the limit
                    result = find_plans(t.domain, t.problem, which=mode, cpu_limit=budget, explain=False)
                except ShopError as exc:
                    refusals.append(f"{name}/{ppath.name} ({mode}): {exc}")
                    continue
                spent = time.process_time() - c0 + read
                if result.plans:
                    solved[mode] += 1
                    cpu[mode].append(spent)
                    verified[mode] += verify_hddl_plan(t, ipc_plan(result.plans[0])).ok
        rows.append((name, len(pairs), solved))
        med = f"{statistics.median(cpu[modes[0]]):.2f}" if cpu[modes[0]] else "-"
        ver = "/".join(str(verified[m]) for m in modes)
        cells = [name, str(len(pairs)), *(str(solved[m]) for m in modes), ver, med]
        print(
            ("| " + " | ".join(cells) + " |") if markdown else "  " + " ".join(f"{c:>12s}" for c in cells), flush=True
        )
    total = sum(r[1] for r in rows)
    summary = ", ".join(f"{m}: {sum(r[2][m] for r in rows)}" for m in modes)
    print(f"solved of {total} problems in {len(rows)} domains: {summary}")
    for r in refusals:
        print(f"  refused: {r}")


FOREVER = "(defdomain loop ((:operator (!tick) () () ()) (:method (spin) () ((!tick) (spin)))))"
SLOW_PROOF = """(defdomain slow (
  (:- (path ?x ?y) ((edge ?x ?y)) ((edge ?x ?z) (path ?z ?y) (never)))
  (:- (never) ((missing)))
  (:method (m) ((path n0 nowhere)) ((!a)))
  (:operator (!a) () () ())))"""
# states that grow with every step: a setof over all facts per step; a forall that doubles the state;
# a join of every fact with every other fact per step
GROWING = {
    "setof over a growing state": """(defdomain grow (
  (:operator (!add ?n) () () ((fact ?n)))
  (:method (grow ?n) ((setof ?x (fact ?x) ?all) (assign ?m (+ ?n 1))) ((!add ?m) (grow ?m)))))""",
    "forall doubling the state": """(defdomain grow (
  (:operator (!double ?n) () () ((forall (?x) ((fact ?x)) ((fact (?n ?x))))))
  (:method (grow ?n) ((assign ?m (+ ?n 1))) ((!double ?m) (grow ?m)))))""",
    "join over a growing state": """(defdomain grow (
  (:operator (!add ?n) () () ((fact ?n)))
  (:method (grow ?n) ((fact ?x) (fact ?y) (eval (> ?x 1000000000))) ((!add 0))
                     ((assign ?m (+ ?n 1))) ((!add ?m) (grow ?m)))))""",
}
GROWING_PROBLEM = "(defproblem p grow ((fact 0)) ((grow 0)))"


def limits_in_process() -> None:
    """Searches that only a limit stops, in-process: wall time of find_plans against the limit."""
    edges = " ".join(f"(edge n{i} n{j})" for i in range(30) for j in range(i + 1, 30))
    cases = [
        ("endless recursion", FOREVER, "(defproblem p loop () ((spin)))", 0.2, {"max_depth": 10**9}),
        ("an exponential axiom proof", SLOW_PROOF, f"(defproblem p slow ({edges}) ((m)))", 0.3, {}),
        *((name, text, GROWING_PROBLEM, 1.0, {}) for name, text in GROWING.items()),
    ]
    print("time limits in-process (find_plans, wall time including the explanation of the failure):")
    for name, domain_text, problem_text, limit, options in cases:
        domain = parse_domain(domain_text)
        (problem,) = parse_problems(problem_text)
        t = time.perf_counter()
        result = find_plans(domain, problem, time_limit=limit, **options)
        wall = time.perf_counter() - t
        print(
            f"  {name:28s} limit {limit:4.1f} s  stopped by {result.limit}, after {wall:6.3f} s "
            f"({(wall - limit) / limit * 100:+5.1f}%), {result.stats.nodes_expanded} nodes"
        )


def limits_on_the_command_line(timeout: float) -> None:
    """``python -m planner shop --timeout S`` on growing states: exit status and process wall time
    (interpreter start and file reading included) against the limit."""
    repo = Path(__file__).resolve().parents[1]
    print(f"time limits on the command line (python -m planner shop --timeout {timeout:g}, process wall time):")
    with tempfile.TemporaryDirectory() as tmp:
        problem = Path(tmp) / "p.lisp"
        problem.write_text(GROWING_PROBLEM)
        for name, text in GROWING.items():
            domain = Path(tmp) / "d.lisp"
            domain.write_text(text)
            t = time.perf_counter()
            r = subprocess.run(
                [sys.executable, "-m", "planner", "shop", str(domain), str(problem), "--timeout", str(timeout)],
                cwd=repo,
                capture_output=True,
                text=True,
            )
            wall = time.perf_counter() - t
            searched = re.search(r"backtracks, ([\d.]+) s", r.stdout)
            print(
                f"  {name:28s} exit {r.returncode} ({'time limit' if 'time limit' in r.stderr else r.stderr[-60:]!r}), "
                f"search {float(searched.group(1)) if searched else float('nan'):6.3f} s, process {wall:6.3f} s "
                f"({(wall - timeout) / timeout * 100:+5.1f}% over the limit)"
            )


if __name__ == "__main__":
    sys.exit(main())
