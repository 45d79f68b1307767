"""SHOP3's own examples (fixtures/corpus/shop3-examples, verbatim): PDDL-style domains (rovers,
satellite, openstacks: ``:action``, ``:pddl-method``, ``:types``, ``:include`` of a PDDL file, the
equality axiom), Lisp as it is written there (``#:`` symbols, ``#.(make-problem ...)``, ``call``
nested in Lisp, a single-variable ``forall``), and UMT2 (a task that no operator defines).

Every problem is read from the files unmodified and planned; its first plan must be SHOP3's, step for
step, internal ``!!`` operators included (expected/*.sexp were made by running SHOP3 4.3.1), and must
pass the project's independent validator.  Where the repository itself records SHOP3's plan (UMT2's
umt-tests.lisp), the plan is compared with that record too."""

from __future__ import annotations

from pathlib import Path

import pytest
from shop_cases import SHOP3_EXAMPLES, example_sets, shop3_runs

from planner.shop import ShopError, UnsupportedFunctionError, find_plans, parse_problems
from planner.shop.loader import parse_domains
from planner.shop.sexpr import read_all
from planner.shop.validate import validate_plan

# openstacks problems with 30 or more orders take seconds each (SHOP3 too); bench/planner.py plans them
_BENCH_ONLY = ("p30_", "p40_", "p50_", "p60_", "p80_", "p100_")


def _cases():
    out = []
    for ex in example_sets():
        runs = [r for r in shop3_runs(ex.name) if r.file in ex.problem_files]
        by_file: dict[str, list] = {}
        for r in runs:
            by_file.setdefault(r.file, []).append(r)
        for pf in ex.problem_files:
            for i, run in enumerate(by_file.get(pf, [])):
                if any(tag in run.problem for tag in _BENCH_ONLY):
                    continue
                out.append(pytest.param(ex.domain_file, pf, i, run, id=f"{ex.name}:{Path(pf).name}:{run.problem}"))
    return out


CASES = _cases()


def _read(rel: str) -> str:
    return (SHOP3_EXAMPLES / rel).read_text()


def test_every_vendored_problem_has_shop3s_result():
    """No vendored problem file is left out of the comparison."""
    for ex in example_sets():
        runs = shop3_runs(ex.name)
        assert {r.file for r in runs} >= set(ex.problem_files), ex.name
    assert len(CASES) >= 75


@pytest.mark.parametrize("domain_file, problem_file, index, run", CASES)
def test_first_plan_is_shop3s(domain_file, problem_file, index, run):
    domains = parse_domains(_read(domain_file), str(SHOP3_EXAMPLES / domain_file))
    problem = parse_problems(_read(problem_file), str(SHOP3_EXAMPLES / problem_file))[index]
    assert problem.name == run.problem
    domain = next((d for d in domains if d.name == problem.domain_name), domains[0])
    result = find_plans(domain, problem)
    if not run.plans:  # SHOP3 finds no plan (UMT2 pfile3)
        assert run.error is None and not result.plans and result.limit is None
        return
    (plan,) = result.plans
    assert [s.call() for s in plan.steps] == list(run.plans[0])
    check = validate_plan(domain, problem, plan.steps)
    assert check.ok, check.error


def _umt_recorded_plans() -> dict[str, list[tuple]]:
    """umt-tests.lisp's (defparameter *pfileN-plan* '(...)): SHOP3's plans without their costs."""
    out = {}
    for form in read_all(_read("UMT2/umt-tests.lisp")):
        if isinstance(form, tuple) and form and form[0] == "defparameter" and str(form[1]).endswith("-plan*"):
            out[str(form[1]).strip("*").removesuffix("-plan")] = [tuple(s) for s in form[2][1]]
    return out


def test_umt2_plans_equal_the_ones_shop3s_tests_record():
    """UMT2 names !!do-nothing, which it never defines: a warning, and SHOP3's recorded plans."""
    recorded = _umt_recorded_plans()
    assert set(recorded) == {"pfile1", "pfile2"}
    (domain,) = parse_domains(_read("UMT2/UMT2.lisp"), "UMT2.lisp")
    for name, steps in recorded.items():
        (problem,) = parse_problems(_read(f"UMT2/{name}.lisp"), f"{name}.lisp")
        result = find_plans(domain, problem)
        assert [s.call() for s in result.plans[0].steps] == steps
        assert any("!!do-nothing" in w for w in result.warnings)
    (problem,) = parse_problems(_read("UMT2/pfile3.lisp"))
    assert not find_plans(domain, problem).plans  # umt-tests.lisp: (null (find-plans 'umt.pfile3 ...))


def test_pddl_domain_gets_equality_axiom_and_type_axioms():
    """SHOP3 puts (:- (= ?x ?x) nil) in front of a PDDL domain's items; (:types ...) gives supertype axioms."""
    (domain,) = parse_domains(_read("satellite/strips/adlSat-cleaned.lisp"), "adlSat-cleaned.lisp")
    assert domain.axioms[0].name == "="
    heads = {a.head for a in domain.axioms if a.name == "object"}
    assert len(heads) == 1 and len([a for a in domain.axioms if a.name == "object"]) == 4
    turn = domain.operator("!turn_to")
    assert turn is not None and turn.head[0] == "!turn_to" and len(turn.head) == 4


def test_include_reads_the_pddl_domain_next_to_the_file():
    """openstacks' second domain includes domain-nocosts.pddl's actions through #.(merge-pathnames ...)."""
    domains = parse_domains(_read("openstacks-adl/domain.lisp"), str(SHOP3_EXAMPLES / "openstacks-adl/domain.lisp"))
    included = next(d for d in domains if d.name == "openstacks-sequencedstrips-adl-included")
    assert {op.name for op in included.operators} >= {"!make-product", "!start-order", "!ship-order"}


def test_unsupported_lisp_is_refused_with_every_form_and_line():
    """User Lisp the planner does not run: a warning per call (SHOP3 evaluates Lisp only when a search
    reaches it), and, when a search does, one error naming each unsupported call with its line."""
    text = (
        "(defdomain bad (\n"
        ' (:operator (!a ?x) ((eval (shell "ls"))) () () (my-cost ?x))\n'
        " (:method (m) ((assign ?y (frobnicate 1 (+ 2 3))) (call my-test ?y)) ((!a 1)))\n"
        " (:- (ok ?x) ((eval (sort '(3 1) #'my-less))))\n"
        " (:operator (!fine) () () ())))\n"
    )
    (domain,) = parse_domains(text, "bad.lisp")
    calls = [(2, "shell"), (2, "my-cost"), (3, "frobnicate"), (3, "my-test"), (4, "sort"), (4, "my-less")]
    (fine,) = parse_problems("(defproblem p bad () ((!fine)))")
    result = find_plans(domain, fine)
    assert result.plans
    for line, name in calls:
        assert any(f"bad.lisp:{line}: Lisp function '{name}'" in w for w in result.warnings)
    (problem,) = parse_problems("(defproblem p bad () ((m)))")
    with pytest.raises(UnsupportedFunctionError) as e:
        find_plans(domain, problem)
    message = e.value.message
    for line, name in calls:
        assert f"line {line}: Lisp function '{name}'" in message
    assert "'+'" not in message.split(" -- ")[1].split(". The planner")[0]
    assert e.value.source == "bad.lisp" and e.value.line == 3  # the first one the search reached


def test_enforce_message_is_formatted_and_partly_bound_axiom_arguments_unify():
    """SHOP3's enforce formats its message like Lisp's format; (= ?os (?o . ?rest)) destructures a list."""
    text = (
        "(defdomain d (\n"
        ' (:operator (!check ?x) ((enforce (q ?x) "no q for ~a (~s)" (quote ?x) "why")) () ())\n'
        " (:method (split ?l) ((= ?l (?h . ?t))) ((!take ?h ?t)))\n"
        " (:operator (!take ?h ?t) () () ((got ?h ?t)))\n"
        " (:- (= ?x ?x) nil)))\n"
    )
    (domain,) = parse_domains(text, "d.lisp")
    (problem,) = parse_problems("(defproblem p d () ((!check a)))")
    with pytest.raises(ShopError, match=r'no q for a \("why"\)'):
        find_plans(domain, problem)
    (problem,) = parse_problems("(defproblem p d () ((split (1 2 3))))")
    (plan,) = find_plans(domain, problem).plans
    assert [s.call() for s in plan.steps] == [("!take", 1, (2, 3))]


def test_reader_takes_uninterned_symbols_and_read_eval_of_make_problem():
    forms = read_all("(defpackage #:p (:use #:shop3)) #.(make-problem 'x 'd '((a)) '((t)))")
    assert forms[0][1] == "p" and forms[0][2] == (":use", "shop3")
    (problem,) = parse_problems("#.(make-problem 'x 'd '((a)) '((t)))")
    assert problem.name == "x" and problem.state == (("a",),)
