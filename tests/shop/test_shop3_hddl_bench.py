"""bench/shop3_hddl.py: its argument handling (a missing sbcl or SHOP3 checkout is exit status 2 with a
message, never a traceback) and its mapping of a SHOP3 plan tree back to an IPC 2020 plan."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _bench():
    spec = importlib.util.spec_from_file_location("shop3_hddl_bench", ROOT / "bench" / "shop3_hddl.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["shop3_hddl_bench"] = module
    spec.loader.exec_module(module)
    return module


def test_missing_sbcl_is_exit_2(tmp_path, capsys):
    code = _bench().main(["--shop3", str(tmp_path), "--hddl", str(tmp_path), "--sbcl", "no-such-sbcl-here"])
    assert code == 2
    assert "sbcl not found" in capsys.readouterr().err


def test_missing_shop3_checkout_is_exit_2(tmp_path, capsys):
    code = _bench().main(["--shop3", str(tmp_path / "absent"), "--hddl", str(tmp_path), "--sbcl", sys.executable])
    assert code == 2
    assert "no SHOP3 checkout" in capsys.readouterr().err


def test_missing_dependency_dir_is_exit_2(tmp_path, capsys):
    (tmp_path / "shop3").mkdir()
    (tmp_path / "shop3" / "shop3.asd").write_text("")
    args = ["--shop3", str(tmp_path), "--hddl", str(tmp_path), "--sbcl", sys.executable, "--deps", str(tmp_path / "x")]
    assert _bench().main(args) == 2
    assert "dependency directories not found" in capsys.readouterr().err


def test_required_arguments():
    with pytest.raises(SystemExit) as exc:
        _bench().main([])
    assert exc.value.code == 2


HANOI = """(define (domain hanoi) (:requirements :hierarchy)
  (:types peg)
  (:predicates (moved ?a ?b - peg))
  (:task shift :parameters (?a ?b - peg))
  (:task tidy :parameters (?a - peg))
  (:method m-shift :parameters (?a ?b - peg) :task (shift ?a ?b)
    :ordered-subtasks (and (move ?a ?b) (tidy ?a)))
  (:method m-tidy :parameters (?a - peg) :task (tidy ?a) :ordered-subtasks (and))
  (:action move :parameters (?a ?b - peg) :effect (moved ?a ?b)))"""
HANOI_P = """(define (problem p1) (:domain hanoi) (:objects t1 t2 - peg)
  (:htn :ordered-subtasks (and (shift t1 t2))) (:init) (:goal (moved t1 t2)))"""


def test_shop3_tree_maps_back_to_a_verified_ipc_plan():
    from planner.shop.hddl import ipc_plan, load
    from planner.shop.sexpr import read_one
    from planner.shop.validate import verify_hddl_plan

    t = load(HANOI, HANOI_P)
    # what SHOP3 4.3.1 prints for such a problem: no label on the reduction to an empty task list
    plan = read_one("((!move t1 t2) (!__goal))")
    tree = read_one("(((shift t1 t2) m-shift ((1.0 (!move t1 t2) 0) ((tidy t1) nil nil))))")
    text = ipc_plan(_bench().to_plan(plan, tree, t))
    assert "-> m-tidy" in text
    assert verify_hddl_plan(t, text).ok
    wrong = read_one("(((shift t1 t2) m-tidy ((1.0 (!move t1 t2) 0) ((tidy t1) nil nil))))")
    assert not verify_hddl_plan(t, ipc_plan(_bench().to_plan(plan, wrong, t))).ok
