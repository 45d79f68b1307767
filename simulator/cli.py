"""``python -m simulator run ...`` and ``python -m simulator urdf2srdl ...``.

Exit status, as ``python -m planner`` has it: 0 the plan ran and its checks hold (``urdf2srdl``: the SRDL
is written), 1 the plan failed in simulation, 3 bad input (a file that is missing, unreadable, hostile or
not what it was given as; the message names it, and the line where there is one). Nothing is simulated
before every input has been read and checked.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import NoReturn, TextIO

from .errors import OutputPathError, SimulatorError
from .plan_input import Step

EXIT_SUCCESS, EXIT_FAILURE, EXIT_BAD_INPUT = 0, 1, 3


class ArgumentParser(argparse.ArgumentParser):
    """argparse with a usage error (a missing option, ``--time-limit abc``) reported as bad input,
    exit status 3, as ``python -m planner`` reports it."""

    def error(self, message: str) -> NoReturn:
        self.print_usage(sys.stderr)
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\n")


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of seconds") from None
    if not math.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"{text!r}: give a number of seconds, 0 or more")
    return value


def _progress_bar(stream: TextIO) -> Callable[[int, int, Step], None]:
    def show(k: int, n: int, step: Step) -> None:
        width = 24
        filled = int(width * (k - 1) / max(n, 1))
        text = " ".join(step)
        stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] step {k} of {n}: {text[:60]:<60}")
        stream.flush()

    return show


def _writable(path: str, what: str) -> Path:
    """``path`` if a file can be written there; checked before a run, so a typo does not cost the run."""
    target = Path(path)
    if target.is_dir():
        raise OutputPathError(f"{target}: is a folder; give a file name for the {what}")
    if not target.parent.is_dir():
        raise OutputPathError(f"{target}: folder {target.parent} does not exist; cannot write the {what} there")
    return target


def _write(target: Path, text: str, what: str) -> None:
    try:
        target.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise OutputPathError(f"{target}: cannot write the {what}: {exc.strerror or exc}") from None


def cmd_run(args: argparse.Namespace) -> int:
    from .execution import run_plan
    from .plan_input import read_plan
    from .replay import write_replay_html

    record = _writable(args.record, "replay") if args.record else None
    steps = read_plan(args.plan)
    progress = None if args.quiet else _progress_bar(sys.stderr)
    robot = args.robot
    if str(robot).endswith((".owl", ".rdf", ".ttl")):
        from .srdl_reader import platform_from_srdl

        robot = platform_from_srdl(robot, box_model=args.box_model)
    report = run_plan(
        args.environment,
        robot,
        steps,
        progress=progress,
        record=record is not None,
        time_limit=args.time_limit,
        start_region=args.start_region,
    )
    if progress:
        sys.stderr.write("\n")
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
    if record is not None and report.recording is not None:
        t0 = time.perf_counter()
        _write(record, write_replay_html(report.recording), "replay")
        if not args.quiet:
            sys.stderr.write(f"replay written to {record} in {time.perf_counter() - t0:.2f} s\n")
    return EXIT_SUCCESS if report.success else EXIT_FAILURE


def cmd_urdf2srdl(args: argparse.Namespace) -> int:
    from .kinematic_chains import robot_structure
    from .robot import missing_meshes
    from .srdl import Software, SrdlNames, srdl_text, urdf_to_srdl
    from .urdf_model import read_urdf

    output = None if args.output == "-" else _writable(args.output, "SRDL description")
    model = read_urdf(args.urdf)
    for mesh in missing_meshes(Path(args.urdf)):
        sys.stderr.write(f"warning: {args.urdf}: mesh {mesh} is missing (the SRDL does not need it)\n")
    structure = robot_structure(model, args.groups)
    names = SrdlNames.for_robot(args.name or model.name, args.namespace)
    software = Software(object_recognition=args.object_recognition)
    text = srdl_text(urdf_to_srdl(model, structure, names, software))
    if output is None:
        sys.stdout.write(text)
    else:
        _write(output, text, "SRDL description")
        arms = ", ".join(f"{a.base_link}..{a.tip_link} ({len(a.joints)} joints)" for a in structure.arms)
        sys.stderr.write(
            f"{output}: {len(model.links)} links, {len(model.joints)} joints, "
            f"{len(structure.arms)} arm(s) [{arms}], {len(structure.trays)} tray(s)\n"
        )
    return EXIT_SUCCESS


def build_parser() -> ArgumentParser:
    parser = ArgumentParser(
        prog="python -m simulator",
        description="Execute plans in PyBullet; convert URDF to SRDL.",
        epilog="Exit status: 0 success, 1 the plan failed in simulation, 3 bad input.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="execute a plan in the simulated world")
    run.add_argument(
        "--environment", required=True, help="semantic map (OWL), e.g. fixtures/environment/paper-world.owl"
    )
    run.add_argument(
        "--robot",
        required=True,
        help="amigo, cob3-4 (the stand-in models), a URDF, or an SRDL file: one naming its URDF "
        "(core:urdfModel, as urdf2srdl writes it) runs on that URDF when it lies beside the SRDL "
        "(or in a folder named after it)",
    )
    run.add_argument(
        "--box-model", action="store_true", help="run an SRDL's robot on the project's stand-in model, not its URDF"
    )
    run.add_argument("--plan", required=True, help="the planner's --json output or a SHOP plan file")
    run.add_argument("--record", metavar="REPLAY.html", help="write a self-contained meshcat replay")
    run.add_argument("--json", action="store_true", help="print the report as JSON")
    run.add_argument("--time-limit", type=_seconds, help="give up after this many wall-clock seconds")
    run.add_argument("--start-region", help="where the robot starts (default: the map's robotStartRegion)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(func=cmd_run)
    conv = sub.add_parser("urdf2srdl", help="write an SRDL description of a URDF robot")
    conv.add_argument("urdf")
    conv.add_argument("--groups", help="MoveIt SRDF (or similar) naming the arm chains; else inferred")
    conv.add_argument("-o", "--output", required=True, help="output .owl file, or - for stdout")
    conv.add_argument("--name", help="robot name for the IRIs (default: the URDF's robot name)")
    conv.add_argument("--namespace", help="ontology namespace (default http://roboearth-deliberation.org/kb/NAME.owl#)")
    conv.add_argument(
        "--object-recognition",
        action="store_true",
        help="the robot runs object recognition (an SRDL component a URDF cannot show)",
    )
    conv.set_defaults(func=cmd_urdf2srdl)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    command: Callable[[argparse.Namespace], int] = args.func
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return command(args)
    except SimulatorError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return EXIT_BAD_INPUT
