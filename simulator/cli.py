"""``python -m simulator run ...`` and ``python -m simulator urdf2srdl ...``."""

from __future__ import annotations

import argparse
import json
import sys
import time
import warnings
from pathlib import Path

from .errors import SimulatorError


def _progress_bar(stream):
    def show(k: int, n: int, step):
        width = 24
        filled = int(width * (k - 1) / max(n, 1))
        text = " ".join(step)
        stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] step {k} of {n}: {text[:60]:<60}")
        stream.flush()

    return show


def cmd_run(args) -> int:
    from .execution import run_plan
    from .plan_input import read_plan
    from .replay import write_replay_html

    steps = read_plan(args.plan)
    progress = None if args.quiet else _progress_bar(sys.stderr)
    report = run_plan(
        args.environment,
        args.robot,
        steps,
        progress=progress,
        record=bool(args.record),
        time_limit=args.time_limit,
        start_region=args.start_region,
    )
    if progress:
        sys.stderr.write("\n")
    if args.record:
        t0 = time.perf_counter()
        Path(args.record).write_text(write_replay_html(report.recording), encoding="utf-8")
        if not args.quiet:
            sys.stderr.write(f"replay written to {args.record} in {time.perf_counter() - t0:.2f} s\n")
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        for s in report.steps:
            mark = "ok " if s.outcome == "done" else "FAIL"
            line = f"{mark} {s.started_at:7.2f}s +{s.sim_time:5.2f}s  {' '.join(s.step)}"
            print(line + (f"\n     {s.reason}" if s.outcome == "failed" else ""))
        for name, check in report.checks.items():
            print(f"check {name}: {'ok' if check['ok'] else 'NOT MET'} ({check['detail']})")
        rtf = report.sim_time / report.wall_time if report.wall_time else 0.0
        print(
            f"{'success' if report.success else 'failure'}: {report.sim_time:.1f} s simulated in "
            f"{report.wall_time:.2f} s ({rtf:.0f}x real time)"
        )
    return 0 if report.success else 1


def cmd_urdf2srdl(args) -> int:
    from .kinematic_chains import robot_structure
    from .robot import missing_meshes
    from .srdl import SrdlNames, srdl_text, urdf_to_srdl
    from .urdf_model import read_urdf

    model = read_urdf(args.urdf)
    for mesh in missing_meshes(Path(args.urdf)):
        sys.stderr.write(f"warning: {args.urdf}: mesh {mesh} is missing (the SRDL does not need it)\n")
    structure = robot_structure(model, args.groups)
    names = SrdlNames.for_robot(args.name or model.name, args.namespace)
    text = srdl_text(urdf_to_srdl(model, structure, names))
    if args.output == "-":
        sys.stdout.write(text)
    else:
        Path(args.output).write_text(text, encoding="utf-8")
        arms = ", ".join(f"{a.base_link}..{a.tip_link} ({len(a.joints)} joints)" for a in structure.arms)
        sys.stderr.write(
            f"{args.output}: {len(model.links)} links, {len(model.joints)} joints, "
            f"{len(structure.arms)} arm(s) [{arms}], {len(structure.trays)} tray(s)\n"
        )
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m simulator", description="Execute plans in PyBullet; convert URDF to SRDL."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="execute a plan in the simulated world")
    run.add_argument(
        "--environment", required=True, help="semantic map (OWL), e.g. fixtures/environment/paper-world.owl"
    )
    run.add_argument("--robot", required=True, help="amigo, cob3-4, or an SRDL file of one of them")
    run.add_argument("--plan", required=True, help="the planner's --json output or a SHOP plan file")
    run.add_argument("--record", metavar="REPLAY.html", help="write a self-contained meshcat replay")
    run.add_argument("--json", action="store_true", help="print the report as JSON")
    run.add_argument("--time-limit", type=float, help="give up after this many wall-clock seconds")
    run.add_argument("--start-region", help="where the robot starts (default: the map's robotStartRegion)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(func=cmd_run)
    conv = sub.add_parser("urdf2srdl", help="write an SRDL description of a URDF robot")
    conv.add_argument("urdf")
    conv.add_argument("--groups", help="MoveIt SRDF (or similar) naming the arm chains; else inferred")
    conv.add_argument("-o", "--output", required=True, help="output .owl file, or - for stdout")
    conv.add_argument("--name", help="robot name for the IRIs (default: the URDF's robot name)")
    conv.add_argument("--namespace", help="ontology namespace (default http://roboearth-deliberation.org/kb/NAME.owl#)")
    conv.set_defaults(func=cmd_urdf2srdl)
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return args.func(args)
    except SimulatorError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
