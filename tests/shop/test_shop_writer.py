"""The writer prints SHOP2 syntax that reads back to an equal domain/problem (issue 3: "reading,
writing and reading again gives the same domain")."""

import pytest
import shop_cases

from planner.shop import find_plans, parse_domain, parse_problems, write_domain, write_problem
from tests.tools import required_tool

FILES = [
    "blocks/block2.lisp",
    "logistic/logistic.lisp",
    "toy/basic-example.lisp",
    "toy/optimize-example.lisp",
    "toy/ordering-example.lisp",
    "toy/sort-example.lisp",
    "toy/unbound-example.lisp",
    "toy/test-immediate.lisp",
    "toy/test-force-immediate.lisp",
    "features/axiom-else-bug.lisp",
    "features/test-assign-star.lisp",
    "features/apply-operator-bug.lisp",
]


@pytest.mark.parametrize("rel", FILES)
def test_domain_round_trip(rel):
    d = shop_cases.domain(rel)
    text = write_domain(d)
    again = parse_domain(text, "written.lisp")
    assert again == d
    assert write_domain(again) == text


@pytest.mark.parametrize(
    "rel",
    [
        "logistic/Log_ran_problems_15.lisp",
        "blocks/problem100.lisp",
        "toy/ordering-example.lisp",
        "toy/test-immediate.lisp",
        "features/test-assign-star.lisp",
    ],
)
def test_problem_round_trip(rel):
    for p in shop_cases.problems(rel).values():
        (again,) = parse_problems(write_problem(p), "written.lisp")
        assert again == p


def test_written_domain_plans_the_same():
    d = shop_cases.domain("logistic/logistic.lisp")
    p = shop_cases.problems("logistic/Log_ran_problems_15.lisp")["log-ran-15-3"]
    d2 = parse_domain(write_domain(d), "w.lisp")
    (p2,) = parse_problems(write_problem(p), "w.lisp")
    assert find_plans(d2, p2).plans[0].steps == find_plans(d, p).plans[0].steps


def test_written_text_is_read_by_common_lisp(tmp_path):
    """SHOP3 reads the writer's output: at least SBCL's reader must accept every form of it."""
    import subprocess

    sbcl = required_tool("sbcl")  # the Lisp SHOP3 runs on
    parts = [write_domain(shop_cases.domain(rel)) for rel in FILES]
    parts += [
        write_problem(p)
        for rel in ("toy/ordering-example.lisp", "blocks/problem100.lisp")
        for p in shop_cases.problems(rel).values()
    ]
    path = tmp_path / "written.lisp"
    path.write_text("\n".join(parts))
    script = (
        f"(let ((*package* (make-package :shop-written :use (list :cl))) (n 0)) "
        f'(with-open-file (s "{path}") (loop for f = (read s nil) while f do (incf n))) '
        f'(format t "forms=~d~%" n))'
    )
    r = subprocess.run(
        [sbcl, "--non-interactive", "--no-userinit", "--eval", script], capture_output=True, text=True, timeout=120
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert f"forms={len(parts)}" in r.stdout
