"""The command lines: ``python -m simulator run`` prints the report (JSON on stdout with nothing else, a
progress bar on stderr) and writes the replay; ``python -m simulator urdf2srdl`` writes an SRDL file."""

from __future__ import annotations

import json
import subprocess
import sys

import rdflib

from simulator.srdl import CORE


def run_cli(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "simulator", *args], cwd=cwd, capture_output=True, text=True, timeout=120
    )


def test_run_json_is_the_only_stdout_and_failure_exits_1(repo, paper_world, tmp_path):
    replay = tmp_path / "r.html"
    done = run_cli(
        "run",
        "--environment",
        str(paper_world),
        "--robot",
        "cob3-4",
        "--plan",
        str(repo / "tests" / "simulator" / "data" / "cob-press-while-holding.json"),
        "--json",
        "--record",
        str(replay),
        cwd=repo,
    )
    assert done.returncode == 1, done.stderr
    report = json.loads(done.stdout)  # fails if Bullet's banners leaked into stdout
    assert report["success"] is False
    assert report["steps"][-1]["step"] == ["!press-button", "cobarm", "button1"]
    assert report["steps"][-1]["outcome"] == "failed" and report["steps"][-1]["reason"]
    assert isinstance(report["sim_time"], float) and isinstance(report["wall_time"], float)
    assert set(report["checks"]) == {"drink_at_drop_off", "arms_free"}
    assert "step 7 of 11" in done.stderr
    assert replay.read_text().startswith("<!DOCTYPE html>")


def test_run_reports_a_bad_plan_file_as_bad_input_exit_3(repo, paper_world, tmp_path):
    plan = tmp_path / "plan.json"
    plan.write_text('{"plans": [{"steps": [["!move-to", "amigo-robot1"]]')
    done = run_cli("run", "--environment", str(paper_world), "--robot", "amigo", "--plan", str(plan), cwd=repo)
    assert done.returncode == 3 and "plan.json, line 1: invalid JSON" in done.stderr
    assert "Traceback" not in done.stderr


def test_urdf2srdl_writes_an_srdl_file(repo, corpus, tmp_path):
    out = tmp_path / "cob.owl"
    done = run_cli("urdf2srdl", str(corpus / "robots" / "cob3-4" / "cob3-4.urdf"), "-o", str(out), cwd=repo)
    assert done.returncode == 0, done.stderr
    assert "1 arm(s)" in done.stderr and "1 tray(s)" in done.stderr
    g = rdflib.Graph().parse(out, format="xml")
    assert len(set(g.subjects(rdflib.RDF.type, CORE.Arm))) == 1
    assert len(set(g.subjects(rdflib.RDF.type, CORE.Tray))) == 1
