"""HDDL on the command line (``python -m planner shop`` / ``python -m planner.shop`` with HDDL files,
``--check`` of IPC 2020 plans, exit codes), and SHOP domains written as HDDL (``write_hddl``, the
deliberation layer's ``--hddl-out``), read back and planned to the same plan."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from planner.shop import find_plans, parse_domain, parse_problems
from planner.shop.hddl import NotExpressible, load, write_hddl
from planner.shop.validate import verify_hddl_plan

REPO = Path(__file__).resolve().parents[2]
SNAKE = REPO / "fixtures" / "corpus" / "hddl" / "Snake"


def run(*args, module="planner", cwd=REPO):
    cmd = [sys.executable, "-m", module, *(["shop"] if module == "planner" else []), *map(str, args)]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, timeout=300)


def test_hddl_files_plan_to_an_ipc_plan_that_verifies(tmp_path):
    proc = run(SNAKE / "domain.hddl", SNAKE / "pb02.snake.hddl")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith("==>\n0 move-long viper") and proc.stdout.rstrip().endswith("<==")
    t = load((SNAKE / "domain.hddl").read_text(), (SNAKE / "pb02.snake.hddl").read_text())
    assert verify_hddl_plan(t, proc.stdout).ok
    plan = tmp_path / "plan.txt"
    plan.write_text(proc.stdout)
    ok = run(SNAKE / "domain.hddl", SNAKE / "pb02.snake.hddl", "--check", plan)
    assert ok.returncode == 0 and "valid plan (8 actions)" in ok.stdout
    plan.write_text(proc.stdout.replace("1 move-long viper px0y2", "1 move-long viper px2y0"))
    bad = run(SNAKE / "domain.hddl", SNAKE / "pb02.snake.hddl", "--check", plan)
    assert bad.returncode == 1 and "not a valid plan" in bad.stdout and "Traceback" not in bad.stderr


def test_python_m_planner_shop_is_the_same_command():
    proc = run(SNAKE / "domain.hddl", SNAKE / "pb02.snake.hddl", "--json", module="planner.shop")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["plans"][0]["steps"][0] == ["!move-long", "viper", "px1y2", "px2y2", "px2y2", "px2y1"]


def test_malformed_hddl_is_exit_3_with_file_and_line(tmp_path):
    bad = tmp_path / "domain.hddl"
    bad.write_text(
        "(define (domain snake)\n  (:requirements :typing)\n  (:action move :parameters (?x -) :effect ()))\n"
    )
    proc = run(bad, SNAKE / "pb02.snake.hddl")
    assert proc.returncode == 3
    assert f"{bad}:3:" in proc.stderr and "Traceback" not in proc.stderr
    unbalanced = tmp_path / "unbalanced.hddl"
    unbalanced.write_text("(define (domain snake)\n  (:task hunt :parameters ()\n")
    proc = run(unbalanced, SNAKE / "pb02.snake.hddl")
    assert proc.returncode == 3 and str(unbalanced) in proc.stderr and "Traceback" not in proc.stderr


def test_check_of_a_file_that_is_no_plan_is_bad_input_free_of_tracebacks(tmp_path):
    plan = tmp_path / "plan.txt"
    plan.write_text("this is not a plan\n")
    proc = run(SNAKE / "domain.hddl", SNAKE / "pb02.snake.hddl", "--check", plan)
    assert proc.returncode == 1 and "no '==>' line" in proc.stdout and "Traceback" not in proc.stderr


def test_runaway_recursion_is_a_limit_exit(tmp_path):
    d = tmp_path / "loop.hddl"
    d.write_text(
        "(define (domain loop) (:requirements :hierarchy)\n (:task spin :parameters ())\n"
        " (:method again :parameters () :task (spin) :ordered-subtasks (and (tick) (spin)))\n"
        " (:action tick :parameters ()))\n"
    )
    p = tmp_path / "p.hddl"
    p.write_text("(define (problem p) (:domain loop) (:htn :subtasks (spin)))")
    proc = run(d, p, "--max-depth", "400")
    assert proc.returncode == 2 and "depth limit" in proc.stderr and "Traceback" not in proc.stderr
    proc = run(d, p, "--cpu-timeout", "1", "--max-depth", "100000000")
    assert proc.returncode == 2 and "limit" in proc.stderr and "Traceback" not in proc.stderr


# ------------------------------------------------------------------------------- SHOP as HDDL

SHOP_DOMAIN = """(defdomain grip (
  (:- (hand-empty ?arm) ((arm ?arm) (not (holds ?arm ?thing))))
  (:operator (!pick ?arm ?obj) ((hand-empty ?arm) (at ?obj ?place)) ((at ?obj ?place)) ((holds ?arm ?obj)))
  (:method (take ?obj)
    already ((holds ?arm ?obj)) ()
    with-a-free-arm ((hand-empty ?arm)) ((!pick ?arm ?obj)))
  (:method (take-all) () (:unordered (take c1) (take c2)))))
"""
SHOP_PROBLEM = (
    "(defproblem p grip ((arm left) (arm right) (arm middle) (holds left c0) (at c1 table) (at c2 shelf)) ((take-all)))"
)


def test_a_shop_domain_written_as_hddl_plans_the_same():
    d = parse_domain(SHOP_DOMAIN)
    (p,) = parse_problems(SHOP_PROBLEM)
    domain_text, problem_text = write_hddl(d, p)
    assert "(not (exists (?thing" in domain_text  # SHOP's "holds nothing", not "fails to hold something"
    assert ":subtasks (and (task0 (take c1)) (task1 (take c2)))" in domain_text
    t = load(domain_text, problem_text, "grip.hddl", "p.hddl")
    shop = find_plans(d, p, which="all")
    assert len(shop.plans) == 4  # c1 first or c2 first, by the right or the middle arm
    hddl = find_plans(t.domain, t.problem, which="all")
    trim = lambda plan: [s.call()[:3] for s in plan.steps]  # noqa: E731 (the HDDL action's extra ?place)
    assert [s.call() for s in shop.plans[0].steps] == trim(hddl.plans[0])
    assert {tuple(map(tuple, trim(x))) for x in hddl.plans} == {tuple(map(tuple, trim(x))) for x in shop.plans}
    for plan in hddl.plans:
        from planner.shop.hddl import ipc_plan

        assert verify_hddl_plan(t, ipc_plan(plan)).ok


def test_what_hddl_cannot_express_is_named():
    d = parse_domain(
        "(defdomain n ((:operator (!wait ?t) ((clock ?now) (assign ?t (+ ?now 1))) ((clock ?now)) ((clock ?t)))"
        " (:operator (!go) ((eval (> 2 1))) () ())))"
    )
    with pytest.raises(NotExpressible) as err:
        write_hddl(d)
    assert "operator !wait" in str(err.value) and "operator !go" in str(err.value)


def test_hddl_out_of_the_deliberation_layer_plans_like_its_shop_domain(tmp_path):
    sys.path.insert(0, str(REPO / "tests" / "deliberation"))
    from deliberation_data import knowledge_paths

    from tests.paper import AMIGO, TASK, WORLD

    proc = subprocess.run(
        [
            sys.executable, "-m", "planner", "instantiate", "--task", TASK, "--robot", AMIGO, "--environment", WORLD,
            "--kb", *map(str, knowledge_paths()), "--param", "objectActedOn=world:coke1",
            "--param", "knowrob:toLocation=world:bed1-top", "--no-time",
            "--hddl-out", str(tmp_path / "hddl"), "--shop-out", str(tmp_path / "shop"),
        ],
        capture_output=True, text=True, cwd=REPO, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    shop_domain = parse_domain((tmp_path / "shop" / "domain.lisp").read_text())
    (shop_problem,) = parse_problems((tmp_path / "shop" / "problem.lisp").read_text())
    t = load(
        (tmp_path / "hddl" / "domain.hddl").read_text(),
        (tmp_path / "hddl" / "problem.hddl").read_text(),
        "domain.hddl",
        "problem.hddl",
    )
    shop = find_plans(shop_domain, shop_problem).plans[0]
    hddl = find_plans(t.domain, t.problem, cpu_limit=120).plans[0]

    def named(call):
        name = "!bookkeeping_" + call[0][2:] if call[0].startswith("!!") else call[0]
        return (name, *call[1:])

    assert len(shop.steps) == len(hddl.steps) == 24
    assert [named(s.call()) for s in shop.steps] == [h.call()[: len(s.call())] for s, h in zip(shop.steps, hddl.steps)]
    from planner.shop.hddl import ipc_plan

    assert verify_hddl_plan(t, ipc_plan(hddl)).ok
