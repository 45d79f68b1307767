"""python manage.py plan --task IRI --robot IRI --environment IRI [--param property=IRI ...]
[--use ROLE=SLUG ...] [--json] [--cpl-out FILE] [--shop-out DIR]: the deliberation pipeline on the knowledge base's
documents (their current revisions, which the stored plan run records)."""

import json
from pathlib import Path

from django.core.management.base import BaseCommand, CommandError

from planner.deliberation.parameters import ParameterSyntaxError, parse_assignments
from roboearth_web.planning.services import PlanRequestError, parse_use, plan_run_create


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

    def handle(self, *args, **opts):
        try:
            params = parse_assignments(opts["param"])
        except ParameterSyntaxError as exc:
            raise CommandError(f"--param: {exc}") from exc
        try:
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
        if opts["json"]:
            self.stdout.write(json.dumps(run.result | {"plan_run": run.pk, "revisions": run.revisions}, indent=2))
        else:
            self.stdout.write(self._text(run))
        if not run.executable:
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
