"""The plans the deliberation layer makes (``python -m planner instantiate --json`` on the fixtures) run in
the simulator to success: both of Amigo's plans (either arm carries) and the Care-O-bot's tray plan."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from simulator.execution import run_plan
from tests.paper import TASK
from tests.paper import WORLD as MAP


def instantiate(repo, robot: str) -> dict:
    fixtures = repo / "fixtures"
    kb = [fixtures / d for d in ("ontology", "environment", "recipes", "annotations")]
    kb += sorted((fixtures / "robots").glob("*.owl"))
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "planner",
            "instantiate",
            "--task",
            TASK,
            "--robot",
            f"http://roboearth-deliberation.org/kb/{robot}.owl#{robot}-robot1",
            "--environment",
            MAP,
            "--kb",
            *map(str, kb),
            "--param",
            "objectActedOn=world:coke1",
            "--param",
            "knowrob:toLocation=world:bed1-top",
            "--json",
        ],
        cwd=repo,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout)


@pytest.mark.parametrize("robot, plans", [("amigo", 2), ("cob3-4", 1)])
def test_the_planners_plans_succeed_in_simulation(repo, paper_world, robot, plans):
    result = instantiate(repo, robot)
    assert len(result["plans"]) == plans
    for index in range(plans):
        report = run_plan(
            paper_world,
            repo / "fixtures" / "robots" / f"{robot}.owl",
            {"plans": result["plans"], "chosen": index},
            record=False,
        )
        assert report.success, [s.to_dict() for s in report.steps if s.outcome != "done"]
        ops = [s.step[0] for s in report.steps]
        assert "!press-button" in ops and ops.count("!move-to") == 5
