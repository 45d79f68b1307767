"""``python -m planner shop``: output forms and exit statuses on good and bad input."""

import json
import subprocess
import sys
from pathlib import Path

import pytest
import shop_cases

from planner.shop import parse_plan

REPO = Path(__file__).resolve().parents[2]


def cli(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "planner", "shop", *map(str, args)],
        cwd=cwd or REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_prints_plan_in_shop_syntax_and_exit_0():
    f = shop_cases.BENCH / "toy" / "basic-example.lisp"
    r = cli(f, f)
    assert r.returncode == 0, r.stderr
    assert r.stdout.splitlines()[:2] == ["(!drop banjo) 1.0", "(!pickup kiwi) 1.0"]
    assert parse_plan(r.stdout).steps[1].call() == ("!pickup", "kiwi")


def test_json_all_plans_with_tree():
    f = shop_cases.BENCH / "toy" / "ordering-example.lisp"
    r = cli(f, f, "--problem", "P3", "--which", "all", "--json", "--tree")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert len(out["plans"]) == 9 and out["plans"][0]["steps"][0] == ["!a1", "smurf"]
    assert out["plans"][0]["cost"] == 4.0 and out["stats"]["plans_found"] == 9
    assert out["plans"][0]["tree"]["roots"][0]["method"] == "a-and-b"


def test_logistics_problem_from_a_file_of_ten():
    d = shop_cases.BENCH / "logistic" / "logistic.lisp"
    p = shop_cases.BENCH / "logistic" / "Log_ran_problems_15.lisp"
    r = cli(d, p, "--problem", "log-ran-15-4", "--timeout", "60")
    assert r.returncode == 0, r.stderr
    assert len(parse_plan(r.stdout).steps) == 108


def test_no_plan_exits_1_with_explanation():
    f = shop_cases.BENCH / "features" / "axiom-else-bug.lisp"
    r = cli(f, f, "--problem", "testing-check-constraint")
    assert r.returncode == 1
    assert "no plan exists" in r.stderr and "fails at (:unbound 12)" in r.stderr


def test_limit_exits_2(tmp_path):
    dom = tmp_path / "loop.lisp"
    dom.write_text("(defdomain loop ((:operator (!tick) () () ()) (:method (spin) () ((!tick) (spin)))))")
    prob = tmp_path / "p.lisp"
    prob.write_text("(defproblem p loop () ((spin)))")
    r = cli(dom, prob, "--timeout", "0.5")
    assert r.returncode == 2 and "time limit" in r.stderr
    r = cli(dom, prob, "--max-depth", "50")
    assert r.returncode == 2 and "depth limit" in r.stderr


@pytest.mark.parametrize(
    "domain_text, fragment, line",
    [
        ("(defdomain d ((:method (m) () ((!a)))\n (:operator (!a) () () ())", "never closed", 1),
        ("(defdomain d ((:method (m) () ((!nope)))))", "unknown operator !nope", 1),
        (
            "(defdomain d (\n (:method (m) () ((!a)))\n (:operator (!a) () () ((at ?where)))))",
            "unbound variable ?where",
            3,
        ),
        (
            '(defdomain d (\n (:method (m) ((eval (shell "ls"))) ((!a)))\n (:operator (!a) () () ())))',
            "'shell' is not in the planner's safe set",
            2,
        ),
        ("(defdomain d ((:method (m) () ((!a))) (:operator (!a) () () ()))) )", "unbalanced ')'", 1),
    ],
)
def test_bad_input_exits_3_with_file_and_line(tmp_path, domain_text, fragment, line):
    dom = tmp_path / "bad.lisp"
    dom.write_text(domain_text)
    prob = tmp_path / "p.lisp"
    prob.write_text("(defproblem p d () ((m)))")
    r = cli(dom, prob)
    assert r.returncode == 3
    assert fragment in r.stderr
    assert f"{dom}:{line}" in r.stderr


def test_missing_file_and_unknown_problem_exit_3(tmp_path):
    f = shop_cases.BENCH / "toy" / "basic-example.lisp"
    r = cli(tmp_path / "nope.lisp", f)
    assert r.returncode == 3 and "cannot read" in r.stderr
    r = cli(f, f, "--problem", "missing")
    assert r.returncode == 3 and "no problem named missing" in r.stderr and "problem1" in r.stderr


def test_planner_command_lists_its_subcommands():
    r = subprocess.run(
        [sys.executable, "-m", "planner", "--help"], cwd=REPO, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0 and "shop" in r.stdout and "instantiate" in r.stdout
    r = subprocess.run(
        [sys.executable, "-m", "planner", "shop", "--help"], cwd=REPO, capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 0 and "--which" in r.stdout and "exit" in r.stdout.lower()


def test_endless_recursion_exits_3(tmp_path):
    dom = tmp_path / "rec.lisp"
    dom.write_text("(defdomain r ((:- (p ?x) ((p ?x))) (:method (m) ((p 1)) ((!a))) (:operator (!a) () () ())))")
    prob = tmp_path / "p.lisp"
    prob.write_text("(defproblem pr r () ((m)))")
    r = cli(dom, prob)
    assert r.returncode == 3 and "recurses without end" in r.stderr


@pytest.mark.parametrize(
    "expr, fragment",
    [
        ("(mod 1 0)", "mod: cannot evaluate (mod 1 0)"),
        ("(sqrt -1)", "sqrt: cannot evaluate (sqrt -1)"),
        ("(max)", "max: cannot evaluate (max)"),
        ("(expt 0 -1)", "expt: cannot evaluate (expt 0 -1)"),
        ("(expt -8 0.5)", "is a complex number"),
        ("(expt 10 (expt 10 9))", "has more than"),
    ],
)
def test_a_lisp_domain_error_in_an_expression_exits_3_not_a_traceback(tmp_path, expr, fragment):
    """SHOP2 manual, assign/eval: a Lisp error in an evaluated expression is the domain author's to fix;
    the CLI reports it with file and line (exit 3), never a Python traceback (which exited 1, the code
    of "no plan"), and a huge power is refused instead of computed for minutes."""
    dom = tmp_path / "arith.lisp"
    dom.write_text(
        f"(defdomain d (\n (:operator (!a ?x) ((assign ?c {expr})) () ((done ?c)))\n (:method (m ?x) () ((!a ?x)))))"
    )
    prob = tmp_path / "p.lisp"
    prob.write_text("(defproblem p d ((thing x)) ((m x)))")
    r = subprocess.run(
        [sys.executable, "-m", "planner", "shop", str(dom), str(prob)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert r.returncode == 3, r.stderr
    assert "Traceback" not in r.stderr
    assert fragment in r.stderr and f"{dom}:2" in r.stderr


@pytest.mark.parametrize(
    "args",
    [
        ["shop", "only-a-domain.lisp"],
        ["shop", "d.lisp", "p.lisp", "--which", "bogus"],
        ["shop", "d.lisp", "p.lisp", "--timeout", "soon"],
        ["instantiate", "--task", "recipe:TransportADrink"],
        [],
    ],
)
def test_a_command_line_usage_error_exits_3_not_the_limit_status(args):
    """Issue 3: exit 2 means a limit stopped the search, 3 bad input; argparse's own usage errors
    exited 2, so a script could not tell a typo on the command line from a timeout."""
    r = subprocess.run([sys.executable, "-m", "planner", *args], cwd=REPO, capture_output=True, text=True, timeout=60)
    assert r.returncode == 3, r.stderr
    assert "error:" in r.stderr and "usage:" in r.stderr


@pytest.mark.parametrize("which", ["domain", "problem"])
def test_a_file_nested_thousands_deep_exits_3_with_its_place(tmp_path, which):
    """Issue 9: a domain (or problem) nested 2,000 parentheses deep gave a Python traceback and exit 1,
    the status of "no plan"; it is bad input, named by file, line and column."""
    deep = "(" * 2000 + ")" * 2000
    dom = tmp_path / "d.lisp"
    dom.write_text(
        f"(defdomain d (\n(:method (m) () {deep if which == 'domain' else '()'}) (:operator (!a) () () ())))"
    )
    prob = tmp_path / "p.lisp"
    prob.write_text(f"(defproblem p d\n ((fact {deep if which == 'problem' else 'x'})) ((m)))")
    r = cli(dom, prob)
    assert r.returncode == 3, r.stderr
    bad = dom if which == "domain" else prob
    assert f"{bad}:2:" in r.stderr and "nested more than 128 levels deep" in r.stderr
    assert "Traceback" not in r.stderr


def test_a_time_limit_holds_on_a_state_that_grows_with_every_step(tmp_path):
    """Issue 9: ``--timeout`` on a state that grows with every step ran 12.3 s for a 10 s limit: the
    deadline was looked at between nodes and not while a node's precondition or effects examined
    the whole state, and explaining the failure then took time of its own.  Here each step doubles the
    state; the planner stops with the limit's exit status and says so (bench/planner.py measures how
    closely the limit is kept)."""
    dom = tmp_path / "grow.lisp"
    dom.write_text(
        "(defdomain grow (\n"
        " (:operator (!double ?n) () () ((forall (?x) ((fact ?x)) ((fact (?n ?x))))))\n"
        " (:method (grow ?n) ((setof ?x (fact ?x) ?all) (assign ?m (+ ?n 1))) ((!double ?m) (grow ?m)))))"
    )
    prob = tmp_path / "p.lisp"
    prob.write_text("(defproblem p grow ((fact 0)) ((grow 0)))")
    r = cli(dom, prob, "--timeout", "1")
    assert r.returncode == 2, r.stderr
    assert "p: search stopped by the time limit" in r.stderr
