"""``python -m planner instantiate`` on the fixture files: the --json shape of the issue, --shop-out
text that ``python -m planner shop`` reads back to the same plans, --cpl-out, and exit codes."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from deliberation_data import PIONEER, REPO, knowledge_paths

from tests.paper import AMIGO, COB, TASK
from tests.paper import WORLD as WORLD_MAP


def planner(*args, cwd=REPO) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "planner", *args], capture_output=True, text=True, cwd=cwd, timeout=120
    )


def instantiate(robot, *extra):
    return planner(
        "instantiate",
        "--task",
        TASK,
        "--robot",
        robot,
        "--environment",
        WORLD_MAP,
        "--kb",
        *map(str, knowledge_paths()),
        "--param",
        "objectActedOn=world:coke1",
        "--param",
        "knowrob:toLocation=world:bed1-top",
        *extra,
    )


@pytest.fixture(scope="module")
def amigo_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("amigo")
    proc = instantiate(AMIGO, "--json", "--shop-out", str(out / "shop"), "--cpl-out", str(out / "plan.lisp"))
    return proc, out


def test_json_has_the_shape_the_issue_gives(amigo_run):
    proc, _ = amigo_run
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert {"executable", "missing", "plans", "chosen", "cpl", "timings"} <= set(data)
    assert data["executable"] is True and data["missing"] == [] and data["chosen"] == 0
    assert len(data["plans"]) == 2
    first = data["plans"][0]
    assert first["cost"] == 14.0
    assert ["!move-to", "amigo-robot1", "start-region", "cabinet1-reachable-space"] in first["steps"]
    assert data["cpl"].startswith(";;; CRAM plan") and "(def-cram-function generated-plan ()" in data["cpl"]
    assert {"parse", "match", "compile", "plan", "cpl", "total"} <= set(data["timings"])


def test_shop_out_is_read_back_by_the_planners_cli_with_the_same_plans(amigo_run):
    proc, out = amigo_run
    data = json.loads(proc.stdout)
    shop = planner(
        "shop", str(out / "shop" / "domain.lisp"), str(out / "shop" / "problem.lisp"), "--which", "all", "--json"
    )
    assert shop.returncode == 0, shop.stderr
    again = json.loads(shop.stdout)
    assert [p["steps"] for p in again["plans"]] == [p["steps"] for p in data["plans"]]


def test_cpl_out_holds_the_chosen_plan(amigo_run):
    proc, out = amigo_run
    assert (out / "plan.lisp").read_text() == json.loads(proc.stdout)["cpl"]


def test_text_output_names_the_chosen_plan_and_the_tray_for_care_o_bot():
    proc = instantiate(COB)
    assert proc.returncode == 0, proc.stderr
    assert "cob3-4-robot1 can execute TransportADrink" in proc.stdout
    assert "plan 1 (17 actions, cost 17) chosen" in proc.stdout
    assert "(!put-on-tray cobarm coke1 cobtray)" in proc.stdout


def test_a_robot_that_cannot_is_exit_1_with_the_missing_capabilities():
    proc = instantiate(PIONEER, "--json")
    assert proc.returncode == 1
    data = json.loads(proc.stdout)
    assert data["executable"] is False and len(data["missing"]) == 6  # 3 capabilities, 3 component types


def test_bad_input_is_exit_3_with_a_message():
    proc = instantiate("http://roboearth-deliberation.org/kb/amigo.owl#no-such-robot")
    assert proc.returncode == 3
    assert "robot http://roboearth-deliberation.org/kb/amigo.owl#no-such-robot is not described" in proc.stderr
    proc = instantiate(AMIGO, "--param", "objectActedOn")
    assert proc.returncode == 3 and "expected PROPERTY=IRI" in proc.stderr


def test_a_parameter_iri_that_names_nothing_is_exit_3_not_no_plan():
    # a typo in --param used to plan on with the unknown symbol and end in "no plan" (exit 1) with an
    # explanation about carrying the drink; it is an unknown identifier, like a wrong --robot
    proc = instantiate(COB, "--param", "toLocation=world:bed1-topp")
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "toLocation=http://roboearth-deliberation.org/kb/paper-world.owl#bed1-topp: names nothing" in proc.stderr
    assert "SymbolicPose, candidates in the map: bed1-top <" in proc.stderr  # what was meant is listed


def test_an_output_path_that_cannot_be_written_is_exit_3_with_a_message(tmp_path):
    # --cpl-out naming a folder and --shop-out naming a file used to end in a Python traceback
    # (exit 1, the code of "no plan")
    proc = instantiate(COB, "--cpl-out", str(tmp_path))
    assert proc.returncode == 3 and "Traceback" not in proc.stderr
    assert f"error: cannot write {tmp_path}: Is a directory" in proc.stderr
    taken = tmp_path / "shop"
    taken.write_text("not a folder")
    proc = instantiate(COB, "--shop-out", str(taken))
    assert proc.returncode == 3 and "Traceback" not in proc.stderr
    assert f"error: cannot write {taken}" in proc.stderr


CORPUS_RECIPES = [
    REPO / "fixtures" / "corpus" / "owl" / f"flavoi_roboearth__re_ontology_owl_{n}.owl"
    for n in ("roboearth", "serve_drink_new")
]
ROBOEARTH_SERVE = "http://www.roboearth.org/kb/roboearth.owl#ServeADrink"


def test_a_real_recipe_with_unannotated_actions_prints_the_verdict_then_one_error_naming_them_all():
    # without the generic KnowRob annotations (fixtures/annotations/htn-knowrob.owl), which annotate them
    paper_only = [p for p in knowledge_paths() if p.name != "annotations"]
    paper_only += sorted(p for p in (REPO / "fixtures" / "annotations").glob("*.owl") if p.name != "htn-knowrob.owl")
    proc = planner(
        "instantiate",
        *("--task", ROBOEARTH_SERVE, "--robot", AMIGO, "--environment", WORLD_MAP),
        *("--kb", *map(str, paper_only), *map(str, CORPUS_RECIPES)),
    )
    assert proc.returncode == 3
    assert proc.stdout.strip() == "amigo-robot1 can execute ServeADrink"
    assert proc.stderr.count("error:") == 1
    # in the order the recipe states its steps (it has no ordering constraints)
    assert "ReachToHandoverPose, OpenGripperForHandover" in proc.stderr and "no HTN method" in proc.stderr


@pytest.mark.parametrize(
    ("task", "robot", "code", "text"),
    [(ROBOEARTH_SERVE, AMIGO, 0, "can execute"), (TASK, PIONEER, 1, "cannot execute TransportADrink: it lacks")],
)
def test_check_only_prints_the_verdict_alone_without_a_map(task, robot, code, text):
    proc = planner(
        "instantiate",
        *("--task", task, "--robot", robot, "--check-only"),
        *("--kb", *map(str, knowledge_paths()), *map(str, CORPUS_RECIPES)),
    )
    assert proc.returncode == code, proc.stderr
    assert len(proc.stdout.strip().splitlines()) == 1 and text in proc.stdout and proc.stderr == ""


def test_without_check_only_the_environment_is_required():
    proc = planner("instantiate", "--task", TASK, "--robot", AMIGO, "--kb", *map(str, knowledge_paths()))
    assert proc.returncode == 3 and "--environment is required" in proc.stderr
