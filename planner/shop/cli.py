"""``python -m planner shop DOMAIN PROBLEM``: plan from SHOP files, or HDDL files (IPC 2020's
``(define (domain ...))``, recognised by their text), on the command line.

HDDL plans are printed in the IPC 2020 plan format (``--ipc`` asks for it with SHOP files too);
``--check PLAN`` verifies an IPC 2020 plan file against the HDDL domain and problem instead of
planning (as pandaPIparser's ``-V`` does).

Exit status: 0 plans found (with --check: the plan is valid), 1 no plan exists (the plan is not
valid), 2 a limit (time, nodes, depth) stopped the search, 3 bad input (the message names file, line
and what is wrong).
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import NoReturn, TextIO

from .errors import ShopError
from .hddl import Translation, ipc_plan, is_hddl, load
from .loader import parse_domains, parse_problems
from .model import Domain, Problem
from .plan import Plan
from .search import WHICH, find_plans

EXIT_PLANS, EXIT_NO_PLAN, EXIT_LIMIT, EXIT_BAD_INPUT = 0, 1, 2, 3


class ArgumentParser(argparse.ArgumentParser):
    """argparse with a usage error (a missing file argument, ``--which bogus``, ``--timeout abc``)
    reported as bad input, exit status 3; argparse's own 2 is this command's "a limit stopped the
    search"."""

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("domain", help="a file with a (defdomain ...) form")
    parser.add_argument("problem", help="a file with (defproblem ...) or (make-problem ...) forms")
    parser.add_argument(
        "--problem",
        dest="problem_name",
        metavar="NAME",
        help="which problem of the file to plan for (default: the first)",
    )
    parser.add_argument(
        "--which",
        choices=WHICH,
        default="first",
        help="first plan, all plans, the shortest (fewest actions), every shortest one, the cheapest, the "
        "first in a random order (--seed), or by iterative deepening (the first, or all at the least depth)",
    )
    parser.add_argument("--max-plans", type=int, metavar="N", help="--which all: stop after N plans")
    parser.add_argument("--seed", type=int, help="--which random: the random seed (default: unseeded)")
    parser.add_argument(
        "--jsonl",
        action="store_true",
        help="print each plan as one JSON line as soon as it is found (memory stays bounded with --which all)",
    )
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument(
        "--ipc",
        action="store_true",
        help="print plans in the IPC 2020 plan format, with their decomposition (the default for HDDL files)",
    )
    parser.add_argument(
        "--check",
        metavar="PLAN",
        help="verify the IPC 2020 plan in this file against the HDDL domain and problem (exit 0 valid, 1 not)",
    )
    parser.add_argument("--tree", action="store_true", help="also print each plan's decomposition tree")
    parser.add_argument("--timeout", type=float, metavar="S", help="stop after S seconds of wall time (exit 2)")
    parser.add_argument(
        "--cpu-timeout",
        type=float,
        metavar="S",
        help="stop after S seconds of CPU time, as SHOP3's :time-limit (exit 2)",
    )
    parser.add_argument("--max-nodes", type=int, metavar="N", help="stop after N expanded nodes (exit 2)")
    parser.add_argument("--max-depth", type=int, metavar="D", help="fail branches deeper than D (exit 2)")


def _read(path: str) -> str:
    try:
        with open(path, encoding="utf-8") as fh:
            return fh.read()
    except OSError as exc:
        raise ShopError(f"cannot read {path}: {exc.strerror}", source=path) from None
    except UnicodeDecodeError as exc:
        raise ShopError(f"{path} is not UTF-8 text ({exc.reason})", source=path) from None


def run(args: argparse.Namespace, out: TextIO | None = None, err: TextIO | None = None) -> int:
    out = out or sys.stdout
    err = err or sys.stderr
    translation: Translation | None = None
    domains: tuple[Domain, ...]
    problems: tuple[Problem, ...]
    try:
        domain_text = _read(args.domain)
        problem_text = _read(args.problem)
        if is_hddl(domain_text):
            translation = load(domain_text, problem_text, args.domain, args.problem)
            if getattr(args, "check", None):
                return _check(translation, args.check, out)
            domains, problems = (translation.domain,), (translation.problem,)
        elif getattr(args, "check", None):
            raise ShopError(f"--check needs an HDDL domain; {args.domain} is not HDDL", source=args.domain)
        else:
            domains = parse_domains(domain_text, source=args.domain)
            problems = parse_problems(problem_text, source=args.problem)
        if args.problem_name:
            wanted = args.problem_name.lower()
            chosen = [p for p in problems if p.name == wanted]
            if not chosen:
                raise ShopError(
                    f"no problem named {wanted} in {args.problem}; it defines: " + ", ".join(p.name for p in problems),
                    source=args.problem,
                )
            problem = chosen[0]
        else:
            problem = problems[0]
        # a file may define several domains (SHOP3's openstacks): plan with the one the problem names
        domain = next((d for d in domains if d.name == problem.domain_name), domains[0])
        if problem.domain_name and problem.domain_name != domain.name:
            print(
                f"note: problem {problem.name} names domain {problem.domain_name}; planning with "
                f"{domain.name} from {args.domain}",
                file=err,
            )
        streamed = 0
        ipc = bool(getattr(args, "ipc", False)) or (translation is not None and not args.json and not args.jsonl)

        def emit(plan: Plan) -> None:
            nonlocal streamed
            streamed += 1
            record: dict[str, object] = {"steps": [s.to_list() for s in plan.steps], "cost": plan.cost}
            if args.tree and plan.tree is not None:
                record["tree"] = plan.tree.to_dict()
            print(json.dumps(record), file=out, flush=True)

        result = find_plans(
            domain,
            problem,
            which=args.which,
            time_limit=args.timeout,
            cpu_limit=args.cpu_timeout,
            max_nodes=args.max_nodes,
            max_depth=args.max_depth,
            max_plans=args.max_plans,
            seed=args.seed,
            trees=bool(args.tree) or ipc,
            on_plan=emit if args.jsonl else None,
        )
        if args.jsonl:
            for plan in result.plans:  # the modes other than "all" keep their plans
                emit(plan)
    except ShopError as exc:
        if getattr(args, "json", False):
            print(json.dumps(exc.to_dict()), file=out)
        print(f"{exc}", file=err)
        return EXIT_BAD_INPUT
    for warning in result.warnings:
        print(f"warning: {warning}", file=err)
    if args.jsonl:
        s = result.stats
        print(json.dumps({"stats": s.to_dict(), "limit": result.limit}), file=out)
    elif args.json:
        print(json.dumps(result.to_dict(tree=args.tree)), file=out)
    elif ipc:
        for plan in result.plans:
            print(ipc_plan(plan), end="", file=out)
        s = result.stats
        print(
            f";; problem {problem.name}: {s.plans_found} plan(s), {s.nodes_expanded} nodes expanded, "
            f"{s.backtracks} backtracks, {s.seconds:.3f} s",
            file=err,
        )
    else:
        for i, plan in enumerate(result.plans, 1):
            if len(result.plans) > 1:
                print(f";; plan {i} of {len(result.plans)}", file=out)
            text = plan.to_text()
            if text:
                print(text, file=out)
            print(f";; cost {plan.cost} ({len(plan.actions)} actions, {len(plan.steps)} steps)", file=out)
            if args.tree and plan.tree is not None:
                for line in plan.tree.to_text().splitlines():
                    print(";; " + line, file=out)
        s = result.stats
        print(
            f";; problem {problem.name}: {s.plans_found} plan(s), {s.nodes_expanded} nodes expanded, "
            f"{s.backtracks} backtracks, {s.seconds:.3f} s",
            file=out,
        )
    if result.limit is not None:
        print(
            f"{problem.name}: search stopped by the {result.limit} limit"
            + (" (plans shown are the best found so far)" if result.plans else ""),
            file=err,
        )
        return EXIT_LIMIT
    if not result.plans and not result.stats.plans_found:
        print(f"{problem.name}: no plan exists", file=err)
        if result.explanation is not None:
            print(result.explanation.to_text(), file=err)
        return EXIT_NO_PLAN
    return EXIT_PLANS


def _check(translation: Translation, path: str, out: TextIO) -> int:
    from .validate import verify_hddl_plan

    verdict = verify_hddl_plan(translation, _read(path), source=path)
    if verdict.ok:
        print(f"{path}: valid plan ({verdict.steps_checked} actions)", file=out)
        return EXIT_PLANS
    print(f"{path}: not a valid plan: {verdict.error}", file=out)
    return EXIT_NO_PLAN


def main(argv: list[str] | None = None) -> int:
    parser = ArgumentParser(
        prog="python -m planner shop", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    add_arguments(parser)
    return run(parser.parse_args(argv))
