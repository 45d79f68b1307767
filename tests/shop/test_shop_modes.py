"""Search modes beyond first/all/shortest/cheapest: every shortest plan, a plan-count limit, plans
streamed without being kept (and without trees), a seeded random order, iterative deepening, and a
CPU-time limit next to the wall-time one."""

from __future__ import annotations

import json
import subprocess
import sys

from planner.shop import find_plans, parse_domain, parse_problems

CHOICES = """(defdomain choices (
  (:operator (!a ?x) () () ((did ?x)))
  (:operator (!b) () () ())
  (:method (pick) long ((item ?x)) ((!a ?x) (!b)))
  (:method (pick) short ((item ?x)) ((!a ?x)))))"""
STATE = "((item i1) (item i2) (item i3))"


def _run(which, **kw):
    domain = parse_domain(CHOICES)
    (problem,) = parse_problems(f"(defproblem p choices {STATE} ((pick)))")
    return find_plans(domain, problem, which=which, **kw)


def test_all_shortest_keeps_every_plan_of_the_fewest_actions():
    everything = _run("all").plans
    assert len(everything) == 6
    shortest = _run("all-shortest").plans
    assert len(shortest) == 3 and {len(p.steps) for p in shortest} == {1}
    assert [p.steps for p in shortest] == [p.steps for p in everything if len(p.steps) == 1]


def test_plan_count_limit_and_streamed_plans_without_trees():
    assert len(_run("all", max_plans=2).plans) == 2
    seen = []
    result = _run("all", on_plan=seen.append, trees=False)
    assert result.plans == () and result.stats.plans_found == 6 and len(seen) == 6
    assert all(p.tree is None for p in seen)
    assert [p.steps for p in seen] == [p.steps for p in _run("all").plans]


def test_random_order_is_reproducible_by_seed_and_only_gives_real_plans():
    every = {p.steps for p in _run("all").plans}
    picks = [_run("random", seed=s).plans[0].steps for s in range(12)]
    assert set(picks) <= every and len(set(picks)) > 1
    assert picks == [_run("random", seed=s).plans[0].steps for s in range(12)]


DEEP = """(defdomain deep (
  (:operator (!step) () () ())
  (:operator (!done) () () ())
  (:method (go) forever () ((!step) (go)))
  (:method (go) stop () ((!done)))))"""


def test_iterative_deepening_finds_the_shallow_plan_depth_first_search_misses():
    domain = parse_domain(DEEP)
    (problem,) = parse_problems("(defproblem p deep () ((go)))")
    (deep_first,) = find_plans(domain, problem, max_depth=200).plans  # cut at depth 200, then backtracks
    assert len(deep_first.steps) > 90
    (plan,) = find_plans(domain, problem, which="id-first").plans
    assert [s.name for s in plan.steps] == ["!done"]
    assert [[s.name for s in p.steps] for p in find_plans(domain, problem, which="id-all").plans] == [["!done"]]


def test_cpu_timeout_on_the_command_line(tmp_path):
    dom = tmp_path / "loop.lisp"
    dom.write_text("(defdomain loop ((:operator (!tick) () () ()) (:method (spin) () ((!tick) (spin)))))")
    prob = tmp_path / "p.lisp"
    prob.write_text("(defproblem p loop () ((spin)))")
    r = subprocess.run(
        [sys.executable, "-m", "planner", "shop", str(dom), str(prob), "--cpu-timeout", "0.3"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 2 and "cpu time limit" in r.stderr


def test_jsonl_streams_one_line_per_plan_then_the_stats(tmp_path):
    dom = tmp_path / "d.lisp"
    dom.write_text(CHOICES)
    prob = tmp_path / "p.lisp"
    prob.write_text(f"(defproblem p choices {STATE} ((pick)))")
    r = subprocess.run(
        [sys.executable, "-m", "planner", "shop", str(dom), str(prob), "--which", "all", "--jsonl"],
        capture_output=True,
        text=True,
        timeout=60,
    )
    lines = [json.loads(x) for x in r.stdout.splitlines()]
    assert r.returncode == 0 and len(lines) == 7
    assert all("steps" in x and "tree" not in x for x in lines[:6]) and lines[6]["stats"]["plans_found"] == 6
