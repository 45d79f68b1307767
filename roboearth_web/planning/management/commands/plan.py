"""python manage.py plan --task IRI --robot IRI --environment IRI [--param property=IRI ...]
[--use ROLE=SLUG ...] [--json] [--cpl-out FILE] [--shop-out DIR] [--verify [--replans N]]: the deliberation pipeline
on the knowledge base's documents (their current revisions, which the stored plan run records); ``--verify``
then simulates the chosen plan, replanning or trying the next plan on a failure, until one is verified
(each attempt a stored simulation run). Exit 1 when the robot cannot, there is no plan, or none is verified."""

import json
from pathlib import Path

from django.core.management.base import BaseCommand, CommandError

from planner.deliberation.parameters import ParameterSyntaxError, parse_assignments
from roboearth_web.planning.services import (
    PlanRequestError,
    parse_use,
    plan_run_create,
    plan_run_verify,
    replan_limit,
)


class Command(BaseCommand):
    help = "Plan a task for a robot in an environment from the knowledge base (records a plan run)."

    def add_arguments(self, parser):
        parser.add_argument("--task", required=True, help="IRI of the recipe (task) class")
        parser.add_argument("--robot", required=True, help="IRI of the robot individual (SRDL)")
        parser.add_argument("--environment", required=True, help="IRI of the environment (semantic map)")
        parser.add_argument(
            "--param",
            action="append",
            default=[],
            metavar="PROPERTY=IRI",
            help="bind a recipe parameter, e.g. knowrob:objectActedOn=world:coke1",
        )
        parser.add_argument(
            "--use",
            action="append",
            default=[],
            metavar="ROLE=SLUG",
            help="the document to read for a role when several define its IRI (task, robot, environment), "
            "or annotation=SLUG (repeatable) to read only those HTN annotation documents",
        )
        parser.add_argument("--json", action="store_true", help="print the result as JSON")
        parser.add_argument("--cpl-out", type=Path, help="write the CRAM plan to this file")
        parser.add_argument("--shop-out", type=Path, help="write domain.lisp and problem.lisp to this folder")
        parser.add_argument(
            "--verify",
            action="store_true",
            help="plan and verify: simulate the chosen plan; on a failure replan or try the next plan",
        )
        parser.add_argument("--replans", default=None, metavar="N", help="with --verify: replans per plan (default 3)")

    def handle(self, *args, **opts):
        try:
            params = parse_assignments(opts["param"])
        except ParameterSyntaxError as exc:
            raise CommandError(f"--param: {exc}") from exc
        try:
            replans = replan_limit(opts["replans"])
            run = plan_run_create(
                task_iri=opts["task"],
                robot_iri=opts["robot"],
                environment_iri=opts["environment"],
                params=params,
                use=parse_use(opts["use"]),
            )
        except PlanRequestError as exc:
            raise CommandError(str(exc)) from exc
        if opts["cpl_out"] and run.cpl:
            opts["cpl_out"].write_text(run.cpl)
        if opts["shop_out"] and run.domain_text:
            opts["shop_out"].mkdir(parents=True, exist_ok=True)
            (opts["shop_out"] / "domain.lisp").write_text(run.domain_text)
            (opts["shop_out"] / "problem.lisp").write_text(run.problem_text)
        verification = plan_run_verify(run, max_replans=replans) if opts["verify"] and run.plans else None
        if opts["json"]:
            extra = {"verification": verification} if verification is not None else {}
            self.stdout.write(
                json.dumps(run.result | {"plan_run": run.pk, "revisions": run.revisions} | extra, indent=2)
            )
        else:
            self.stdout.write(self._text(run))
            if verification is not None:
                self.stdout.write(verification_text(verification))
        if not run.executable or (verification is not None and not verification["verified"]):
            raise SystemExit(1)

    def _text(self, run) -> str:
        lines = [f"plan run {run.pk} from " + ", ".join(f"{r['slug']}@{r['number']}" for r in run.revisions)]
        if run.missing:
            lines.append("the robot cannot execute the task; missing: " + ", ".join(run.missing))
            return "\n".join(lines)
        plans = run.plans
        if not plans:
            lines.append("no plan: " + (run.result.get("explanation_text") or "the search found none"))
            return "\n".join(lines)
        lines.append(f"{len(plans)} plan(s); chosen: plan {run.chosen + 1} ({plans[run.chosen]['actions']} actions)")
        for step in plans[run.chosen]["steps"]:
            lines.append("  (" + " ".join(str(s) for s in step) + ")")
        return "\n".join(lines)


def verification_text(verification: dict) -> str:
    """The verdict of plan and verify for a person: "verified in simulation" with the plan, the simulated
    duration and the simulation run, or why no plan could be verified; then each attempt."""
    if verification.get("verified"):
        head = (
            f"verified in simulation: plan {verification['plan_index'] + 1}, "
            f"{verification['sim_time']:.1f} s simulated (simulation run {verification.get('simulation_run')})"
        )
    else:
        head = "not verified: " + str(verification.get("reason") or verification.get("error") or "")
    lines = [head]
    for a in verification.get("attempts", []):
        why = f": {a['reason']}" if a.get("reason") else ""
        lines.append(
            f"  plan {a['plan_index'] + 1}: {a['outcome']} after {a['replans']} replan(s), "
            f"{a['sim_time']:.1f} s simulated (simulation run {a.get('simulation_run')}){why}"
        )
    return "\n".join(lines)
