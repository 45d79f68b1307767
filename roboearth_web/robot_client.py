#!/usr/bin/env python3
"""A robot's client for the RoboEarth deliberation API, standard library only: copy this one file to
the robot. It gets a token, checks whether the robot can execute a recipe, requests a plan and waits
for it, fetches the CRAM plan, asks for a simulation, and reports how its own execution went.

    client = RobotClient("http://kb.example.org", token="...")
    verdict = client.feasibility("transport-drink", robot=ROBOT_IRI)
    job = client.wait(client.plan(task=TASK, robot=ROBOT_IRI, environment=MAP, params={"toLocation": BED}))
    plan = client.plan_run(job)
    cpl = client.cpl(plan)

Command line (prints JSON, or the CPL text; exit 1 on an HTTP error, 2 on bad usage)::

    python robot_client.py --url http://127.0.0.1:8000 token --username cob --password ... --name cob3-4
    python robot_client.py --url ... --token T feasibility transport-drink --robot IRI
    python robot_client.py --url ... --token T plan --task IRI --robot IRI --environment IRI \\
        --param toLocation=IRI [--use robot=cob3-4] [--verify] [--wait] [--cpl-out plan.lisp]
    python robot_client.py --url ... --token T job 12 [--wait]
    python robot_client.py --url ... --token T cpl 7
    python robot_client.py --url ... --token T simulate 7 [--wait]
    python robot_client.py --url ... --token T report 7 report.json
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import urllib.error
import urllib.parse
import urllib.request
from collections.abc import Mapping, Sequence
from typing import Any

FINISHED = ("succeeded", "failed", "cancelled")


class ApiError(Exception):
    """The server answered with an error; ``status`` and ``body`` (its JSON, or text) say why."""

    def __init__(self, status: int, body: Any, url: str) -> None:
        self.status, self.body, self.url = status, body, url
        detail = body.get("detail") if isinstance(body, dict) else None
        super().__init__(f"HTTP {status} from {url}: {detail or body}")


class JobTimeout(Exception):
    """The job did not finish in the time given to ``wait``."""


class RobotClient:
    def __init__(self, url: str, token: str | None = None, *, timeout: float = 30.0) -> None:
        self.url = url.rstrip("/")
        self.token = token
        self.timeout = timeout

    # -- HTTP -----------------------------------------------------------------------------

    def _absolute(self, path: str) -> str:
        return path if path.startswith(("http://", "https://")) else self.url + path

    def request(
        self, method: str, path: str, body: Any = None, *, accept: str = "application/json"
    ) -> tuple[int, dict, Any]:
        """``(status, headers, parsed body)``; raises ``ApiError`` for 4xx and 5xx answers."""
        url = self._absolute(path)
        data = json.dumps(body).encode() if body is not None else None
        headers = {"Accept": accept}
        if data is not None:
            headers["Content-Type"] = "application/json"
        if self.token:
            headers["Authorization"] = f"Token {self.token}"
        req = urllib.request.Request(url, data=data, method=method, headers=headers)
        try:
            with urllib.request.urlopen(req, timeout=self.timeout) as response:
                return response.status, dict(response.headers), _parse(response.read(), response.headers)
        except urllib.error.HTTPError as exc:
            raise ApiError(exc.code, _parse(exc.read(), exc.headers), url) from None

    def get(self, path: str, **query: str) -> Any:
        if query:
            path += ("&" if "?" in path else "?") + urllib.parse.urlencode(query)
        return self.request("GET", path)[2]

    # -- the robot's operations ---------------------------------------------------------

    def obtain_token(
        self, username: str, password: str, *, name: str | None = None, expires_in_days: int | None = None
    ) -> dict:
        """Trade the robot's username and password for a named token (kept in this client)."""
        body: dict[str, Any] = {"username": username, "password": password}
        if name:
            body["name"] = name
        if expires_in_days:
            body["expires_in_days"] = expires_in_days
        answer = self.request("POST", "/api/auth/token/", body)[2]
        self.token = answer["token"]
        return answer

    def feasibility(self, recipe_slug: str, *, robot: str | None = None) -> dict:
        """Whether ``robot`` (an IRI; default every robot) can execute the recipe, and what it misses."""
        query = {"robot": robot} if robot else {}
        return self.get(f"/api/recipes/{urllib.parse.quote(recipe_slug)}/feasibility/", **query)

    def plan(
        self,
        *,
        task: str,
        robot: str,
        environment: str,
        params: Mapping[str, str] | None = None,
        use: Mapping[str, Any] | None = None,
        verify: bool = False,
    ) -> dict:
        """Request a plan; returns the queued job (follow it with ``wait``)."""
        body = {"task": task, "robot": robot, "environment": environment, "params": dict(params or {})}
        if use:
            body["use"] = dict(use)
        if verify:
            body["verify"] = True
        return self.request("POST", "/api/plans/", body)[2]

    def job(self, job: dict | int | str) -> dict:
        return self.get(_job_url(job))

    def wait(self, job: dict | int | str, *, timeout: float = 300.0, poll: float = 0.2) -> dict:
        """Poll the job until it ends; returns it (``status`` says how). ``JobTimeout`` after ``timeout`` s."""
        deadline = time.monotonic() + timeout
        url = _job_url(job)
        while True:
            current = self.get(url)
            if current["status"] in FINISHED:
                return current
            if time.monotonic() > deadline:
                raise JobTimeout(f"job {current['id']} still {current['status']} after {timeout:g} s")
            time.sleep(poll)

    def cancel(self, job: dict | int | str) -> dict:
        return self.request("DELETE", _job_url(job))[2]

    def plan_run(self, plan: dict | int | str) -> dict:
        """The plan run (plans, chosen, tree, revisions); ``plan``: its id, or a finished plan job."""
        return self.get(_plan_url(plan))

    def cpl(self, plan: dict | int | str) -> str:
        """The chosen plan as CRAM Plan Language (Lisp text)."""
        return self.request("GET", _plan_url(plan) + "cpl", accept="text/x-lisp")[2]

    def simulate(self, plan: dict | int | str, *, plan_index: int | None = None, model: str | None = None) -> dict:
        """Ask for a simulation of the plan (default: the chosen one) on the robot's URDF (``model``
        "urdf") or the stand-in ("box"; default: the site's choice); returns the queued job."""
        body: dict[str, Any] = {} if plan_index is None else {"plan_index": plan_index}
        if model is not None:
            body["model"] = model
        return self.request("POST", _plan_url(plan) + "simulations/", body)[2]

    def simulation(self, job_or_id: dict | int | str) -> dict:
        if isinstance(job_or_id, dict):
            return self.get(job_or_id["links"]["simulation"])
        return self.get(f"/api/simulations/{job_or_id}/")

    def report(
        self,
        plan: dict | int | str,
        *,
        steps: Sequence[Mapping[str, Any]],
        observed_facts: Sequence[Sequence[str]] = (),
        outcome: str | None = None,
        notes: str = "",
        plan_index: int | None = None,
        save_facts: bool = False,
    ) -> dict:
        """Report how the robot's own execution went: per step ``{"step": n, "outcome": "succeeded" |
        "failed" | "skipped", "duration": s, "failure_reason": text}``, and the facts it observed.
        ``save_facts``: also save what it measured (drive durations, ``["object-pose", OBJECT, x, y, z,
        qx, qy, qz, qw]``, ``["door-open-for", DOOR, seconds]``) to the map's overlay."""
        body: dict[str, Any] = {"steps": [dict(s) for s in steps], "observed_facts": [list(f) for f in observed_facts]}
        if outcome:
            body["outcome"] = outcome
        if notes:
            body["notes"] = notes
        if plan_index is not None:
            body["plan_index"] = plan_index
        if save_facts:
            body["save_facts"] = True
        return self.request("POST", _plan_url(plan) + "reports/", body)[2]


def _parse(raw: bytes, headers) -> Any:
    text = raw.decode("utf-8", errors="replace")
    if (headers.get("Content-Type") or "").startswith("application/json"):
        try:
            return json.loads(text)
        except ValueError:
            return text
    return text


def _job_url(job: dict | int | str) -> str:
    if isinstance(job, dict):
        return job["links"]["self"]
    return f"/api/jobs/{int(job)}/"


def _plan_url(plan: dict | int | str) -> str:
    if isinstance(plan, dict):
        if "links" in plan and "plan" in plan["links"]:
            return plan["links"]["plan"]  # a finished plan job
        if "links" in plan and "self" in plan["links"] and "cpl" in plan["links"]:
            return plan["links"]["self"]  # a plan run
        raise ValueError("not a finished plan job or a plan run (no link to the plan)")
    return f"/api/plans/{int(plan)}/"


# -- command line ------------------------------------------------------------------------


def _pairs(items: Sequence[str], what: str) -> dict[str, str]:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip() or not value.strip():
            raise SystemExit(f"robot_client: {what} {item!r}: expected KEY=VALUE")
        out[key.strip()] = value.strip()
    return out


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description="The robot's client of the RoboEarth deliberation API.")
    parser.add_argument("--url", required=True, help="the site, e.g. http://127.0.0.1:8000")
    parser.add_argument("--token", help="the robot's token (from the token page, or the token command)")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds to wait for a job (--wait)")
    sub = parser.add_subparsers(dest="command", required=True)
    token = sub.add_parser("token", help="get a token with a username and password")
    token.add_argument("--username", required=True)
    token.add_argument("--password", required=True)
    token.add_argument("--name", help="the robot or device the token is for")
    token.add_argument("--expires-in-days", type=int)
    feasible = sub.add_parser("feasibility", help="can a robot execute a recipe, and what does it miss")
    feasible.add_argument("recipe", help="the recipe document's slug")
    feasible.add_argument("--robot", help="the robot individual IRI (default: every robot)")
    plan = sub.add_parser("plan", help="request a plan")
    plan.add_argument("--task", required=True, help="the recipe class IRI")
    plan.add_argument("--robot", required=True, help="the robot individual IRI")
    plan.add_argument("--environment", required=True, help="the semantic map IRI")
    plan.add_argument("--param", action="append", default=[], help="PROPERTY=IRI (repeatable)")
    plan.add_argument("--use", action="append", default=[], help="ROLE=SLUG, the documents to read (repeatable)")
    plan.add_argument("--verify", action="store_true", help="also simulate the chosen plan in the same job")
    plan.add_argument("--wait", action="store_true", help="wait for the job to end")
    plan.add_argument("--cpl-out", help="with --wait: write the CRAM plan to this file")
    job = sub.add_parser("job", help="a job's status")
    job.add_argument("id", type=int)
    job.add_argument("--wait", action="store_true")
    cpl = sub.add_parser("cpl", help="a plan run's CRAM plan")
    cpl.add_argument("plan", type=int)
    simulate = sub.add_parser("simulate", help="simulate a plan run's chosen plan")
    simulate.add_argument("plan", type=int)
    simulate.add_argument("--wait", action="store_true")
    report = sub.add_parser("report", help="report an execution (a JSON file with steps, observed_facts, ...)")
    report.add_argument("plan", type=int)
    report.add_argument("file", help="JSON: {steps: [...], observed_facts: [...], outcome, notes}")
    return parser


def _use(items: Sequence[str]) -> dict[str, Any]:
    use: dict[str, Any] = {}
    for role, value in _pairs(items, "--use").items():
        if role == "annotation":
            use["annotation"] = value.replace(",", " ").split()
        else:
            use[role] = value
    return use


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    client = RobotClient(args.url, args.token)
    try:
        if args.command == "token":
            out: Any = client.obtain_token(
                args.username, args.password, name=args.name, expires_in_days=args.expires_in_days
            )
        elif args.command == "feasibility":
            out = client.feasibility(args.recipe, robot=args.robot)
        elif args.command == "plan":
            out = client.plan(
                task=args.task,
                robot=args.robot,
                environment=args.environment,
                params=_pairs(args.param, "--param"),
                use=_use(args.use),
                verify=args.verify,
            )
            if args.wait:
                out = client.wait(out, timeout=args.timeout)
                if args.cpl_out and out["status"] == "succeeded":
                    with open(args.cpl_out, "w", encoding="utf-8") as handle:
                        handle.write(client.cpl(out))
        elif args.command == "job":
            out = client.wait(args.id, timeout=args.timeout) if args.wait else client.job(args.id)
        elif args.command == "cpl":
            sys.stdout.write(client.cpl(args.plan))
            return 0
        elif args.command == "simulate":
            out = client.simulate(args.plan)
            if args.wait:
                out = client.wait(out, timeout=args.timeout)
        else:
            with open(args.file, encoding="utf-8") as handle:
                body = json.load(handle)
            out = client.report(args.plan, **body)
    except (ApiError, JobTimeout, OSError) as exc:
        print(f"robot_client: {exc}", file=sys.stderr)
        return 1
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
