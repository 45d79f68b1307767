"""``python -m planner instantiate``: the whole pipeline on files.

Exit codes follow ``python -m planner shop``: 0 a plan was found, 1 no plan (or the robot lacks what
the recipe needs), 2 the search hit its time limit without a plan, 3 bad input (a message names the
file, line or IRI).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from planner.owl.names import local_name

from .errors import DeliberationError
from .map_geometry import START_PARAM, explain_map_command
from .parameters import parse_assignments
from .pipeline import DEFAULT, InstantiationResult, task_text
from .sources import sources_from_paths


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--task", help="IRI of the recipe, e.g. recipe:TransportADrink (required unless --explain-map)")
    parser.add_argument("--robot", help="IRI of the robot individual in its SRDL (required unless --explain-map)")
    parser.add_argument("--environment", help="IRI of the semantic map individual (required unless --check-only)")
    parser.add_argument(
        "--kb",
        required=True,
        nargs="+",
        metavar="DIR_OR_FILE",
        help="OWL documents, or folders searched for them (ontologies, map, SRDL, recipe, annotations)",
    )
    parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="PROPERTY=IRI",
        help="a task parameter, e.g. objectActedOn=world:coke1 (repeatable)",
    )
    parser.add_argument("--shop-out", metavar="DIR", help="write the compiled domain.lisp and problem.lisp here")
    parser.add_argument("--hddl-out", metavar="DIR", help="write the compiled domain and problem as HDDL here")
    parser.add_argument("--cpl-out", metavar="FILE", help="write the chosen plan's CPL program here")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument(
        "--check-only",
        action="store_true",
        help="print only the capability verdict (KnowRob's action_feasible_on_robot): exit 0 can, 1 cannot",
    )
    parser.add_argument(
        "--list-params",
        action="store_true",
        help="print the recipe's parameters, their types (its restrictions) and the map's candidates, then exit",
    )
    parser.add_argument("--timeout", type=float, default=30.0, metavar="S", help="planning time limit in seconds")
    parser.add_argument(
        "--which",
        choices=("shortest", "cheapest", "fastest"),
        default="shortest",
        help="the plan to choose: fewest actions (the paper's choice, default), least cost, or least expected "
        "duration (planning with time)",
    )
    parser.add_argument(
        "--no-time",
        action="store_true",
        help="plan without time (no clock, durations or door windows), as the paper does",
    )
    parser.add_argument(
        "--verify",
        action="store_true",
        help="plan and verify: simulate the chosen plan (python -m simulator), on a failure replan from what "
        "was observed or try the next plan, until one succeeds; exit 0 verified, 1 none could be verified",
    )
    parser.add_argument(
        "--replans", default="3", metavar="N", help="with --verify: replans allowed per plan (0: none; default 3)"
    )
    parser.add_argument(
        "--sim-robot",
        metavar="NAME_OR_FILE",
        help="with --verify: the simulator's robot model (amigo, cob3-4, an SRDL or URDF file); default: "
        "the one named after the robot individual",
    )
    parser.add_argument(
        "--explain-map",
        action="store_true",
        help="print the facts derived from the map's geometry (regions, adjacency, supports, symbolic poses, "
        "start) and the warnings, then exit; with --turtle as Turtle (an overlay to correct), with --json as JSON",
    )
    parser.add_argument("--turtle", action="store_true", help="with --explain-map: print the derived facts as Turtle")
    parser.add_argument(
        "--start",
        metavar="REGION",
        help="where the robot starts when the map names no core:robotStartRegion: a derived region, or a map "
        "object (the region in reach of it); IRI or local name",
    )


def run(args: argparse.Namespace) -> int:
    if args.explain_map:
        return explain_map_command(args)
    if not args.task or not args.robot:
        print("error: --task and --robot are required (unless --explain-map)", file=sys.stderr)
        return 3
    if args.check_only:
        return _check_only(args)
    if not args.environment:
        print("error: --environment is required (the IRI of the semantic map), unless --check-only", file=sys.stderr)
        return 3
    if args.list_params:
        return _list_params(args)
    if args.verify:  # a bad replan limit is refused before anything is planned
        from .replanning import ReplanError, check_replan_limit

        try:
            check_replan_limit(args.replans)
        except ReplanError as exc:
            print(f"error: --replans: {exc}", file=sys.stderr)
            return 3
    try:
        sources = sources_from_paths(args.kb)
        result = DEFAULT.instantiate(
            args.task,
            args.robot,
            args.environment,
            sources,
            params={**parse_assignments(args.param), **({START_PARAM: args.start} if args.start else {})},
            time_limit=args.timeout,
            timed=False if args.no_time else None,
            which=args.which,
        )
    except DeliberationError as exc:
        if exc.report is not None:  # the verdict was reached before the refusal: it comes first
            print(json.dumps(exc.report.to_dict(), indent=2) if args.json else exc.report.explain())
        print(f"error: {exc}", file=sys.stderr)
        return 3
    try:
        if args.shop_out and result.domain_text:
            out = Path(args.shop_out)
            out.mkdir(parents=True, exist_ok=True)
            (out / "domain.lisp").write_text(result.domain_text)
            (out / "problem.lisp").write_text(result.problem_text)
        if args.hddl_out and result.domain_text:
            from planner.shop.hddl import export_hddl

            refused = export_hddl(result.domain_text, result.problem_text, Path(args.hddl_out))
            if refused:
                print(f"error: --hddl-out: {refused}", file=sys.stderr)
                return 3
        if args.cpl_out and result.cpl:
            Path(args.cpl_out).parent.mkdir(parents=True, exist_ok=True)
            Path(args.cpl_out).write_text(result.cpl)
    except OSError as exc:  # --cpl-out naming a folder, --shop-out naming a file, no permission ...
        print(f"error: cannot write {exc.filename}: {exc.strerror}", file=sys.stderr)
        return 3
    verification = None
    if args.verify and result.chosen is not None:
        from simulator.monitoring import verify_command  # lazily: the planner never needs the simulator

        verification = verify_command(args, result, sources)
        if verification is None:
            return 3
    if args.json:
        print(json.dumps(result.to_dict() | ({"verification": verification} if verification else {}), indent=2))
    else:
        _print_text(result)
        if verification is not None:
            print(verification["text"])
    if verification is not None:
        return 0 if verification["verified"] else 1
    if result.chosen is not None:
        return 0
    return 2 if result.limit else 1


def _check_only(args: argparse.Namespace) -> int:
    try:
        report = DEFAULT.check(args.task, args.robot, sources_from_paths(args.kb))
    except DeliberationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 3
    print(json.dumps(report.to_dict(), indent=2) if args.json else report.explain())
    return 0 if report.executable else 1


def _list_params(args: argparse.Namespace) -> int:
    try:
        specs = DEFAULT.parameters(args.task, args.environment, sources_from_paths(args.kb))
    except DeliberationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 3
    if args.json:
        print(json.dumps([s.to_dict() for s in specs], indent=2))
        return 0
    print(
        f"parameters of {local_name(args.task)} (typed by its restrictions), "
        f"candidates from {local_name(args.environment)}:"
    )
    if not specs:
        print("  none")
    for spec in specs:
        actions = ", ".join(local_name(a) for a in spec.actions)
        print(f"  {spec.name} <{spec.prop}>: {spec.type_text()} (for {actions})")
        if spec.fixed is not None:
            print(f"    fixed by the recipe: {spec.fixed}")
            continue
        if not spec.candidates:
            print(f"    no candidates: the map has no {spec.type_text()}")
        for c in spec.candidates:
            print(f"    {c.text()}")
        if len(spec.candidates) == 1:
            print(f"    (the only one: inferred when {spec.name} is not given)")
    return 0


def _print_text(result: InstantiationResult) -> None:
    print(result.report.explain())
    if not result.report.executable:
        return
    print("tasks: " + " ".join(task_text(t) for t in result.network))
    if result.chosen is None:
        print("no plan.")
        if result.explanation_text:
            print(result.explanation_text)
        return
    for i, plan in enumerate(result.plans):
        mark = "chosen" if i == result.chosen else "      "
        took = f"  expected {plan.duration:.1f} s" if plan.duration is not None else ""
        print(f"plan {i + 1} ({plan.actions} actions, cost {plan.cost:g}) {mark}{took}")
        times = plan.schedule.times if plan.schedule is not None else None
        for k, step in enumerate(plan.steps):
            if not str(step[0]).startswith("!!"):
                when = f"{times[k].start:7.1f} {times[k].end:7.1f}  " if times is not None else ""
                print("   " + when + "(" + " ".join(map(str, step)) + ")")
    print()
    print(result.cpl, end="")
    timings = ", ".join(f"{k} {v * 1000:.1f} ms" for k, v in result.timings.items())
    print(f";; {local_name(result.robot)}: {timings}")
