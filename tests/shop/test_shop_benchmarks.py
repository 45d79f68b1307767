"""SHOP3's own benchmark problems: every plan passes the independent validator, reaches the goals the
tasks ask for, and equals SHOP3's reference plan step for step (all 100 logistics plans and the blocks
plans are identical to SHOP3's; bench/planner.py runs the full sweep with timings)."""

import pytest
import shop_cases
from shop_cases import benchmark_cases

from planner.shop import find_plans, parse_plan
from planner.shop.validate import validate_plan

CASES = {c.name: c for c in benchmark_cases()}
# Representative subset: every logistics problem of sizes 15 and 20, one of every larger size, and
# the 100- and 200-block problems (the full sweep is bench/planner.py's job).
SUBSET = (
    [f"log-ran-{n}-{k}" for n in (15, 20) for k in range(1, 11)]
    + [f"log-ran-{n}-1" for n in range(25, 65, 5)]
    + ["bw_ran_100_1", "bw_ran_200_1"]
)


def _load(case):
    rel_dom = str(case.domain_file.relative_to(shop_cases.BENCH))
    rel_prob = str(case.problem_file.relative_to(shop_cases.BENCH))
    return shop_cases.domain(rel_dom), shop_cases.problems(rel_prob)[case.name]


def _goals(case, problem):
    tasks = list(problem.tasks.atoms())
    if case.family == "blocks":
        return [tuple(a) for a in tasks[0].args[0]]
    return [(t.name,) + tuple(t.args) for t in tasks]


@pytest.mark.parametrize("name", SUBSET)
def test_benchmark_plan_is_valid_and_identical_to_shop3(name):
    """Validator, goal check, and step-for-step equality with SHOP3 4.3.1 reference plan."""
    case = CASES[name]
    domain, problem = _load(case)
    result = find_plans(domain, problem)
    assert result.limit is None and len(result.plans) == 1
    plan = result.plans[0]
    check = validate_plan(domain, problem, plan.steps)
    assert check.ok, check.error
    assert all(g in check.final_state for g in _goals(case, problem))
    reference = parse_plan(case.expected_file.read_text(), str(case.expected_file))
    assert len(plan.steps) == len(reference.steps)
    assert [s.call() for s in plan.steps] == [s.call() for s in reference.steps]
    assert [s.cost for s in plan.steps] == [s.cost for s in reference.steps]
    assert plan.cost == reference.cost


def test_validator_rejects_broken_plans():
    """The validator is not a rubber stamp: reordered, truncated or foreign steps fail."""
    case = CASES["log-ran-15-1"]
    domain, problem = _load(case)
    steps = list(find_plans(domain, problem).plans[0].steps)
    swapped = steps[:]
    swapped[0], swapped[1] = swapped[1], swapped[0]  # load before the truck is there
    assert not validate_plan(domain, problem, swapped).ok
    drive_away = steps[:1] + [("!drive-truck", "truck8-1", "loc8-3", "loc8-1")] + steps[1:]
    assert "protected" in validate_plan(domain, problem, drive_away).error
    check = validate_plan(domain, problem, steps[:-1])
    assert check.ok and not all(g in check.final_state for g in _goals(case, problem))
    assert not validate_plan(domain, problem, [("!teleport", "package1")]).ok
