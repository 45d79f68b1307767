"""HDDL (IPC 2020) in the planner: the vendored IPC 2020 total-order domains are read unmodified,
translated, planned, and their plans, written in the IPC 2020 plan format, pass both the project's
validator (the actions) and its HDDL verifier (the decomposition); partial order through SHOP2's
unordered task lists; the verifier refuses what HDDL's semantics refuse; bad HDDL gets file:line."""

from __future__ import annotations

from pathlib import Path

import pytest

from planner.shop import find_plans
from planner.shop.errors import ShopError, ShopSyntaxError
from planner.shop.hddl import (
    TOP,
    ipc_plan,
    is_hddl,
    load,
    parse_hddl_domain,
    parse_hddl_problem,
    parse_ipc_plan,
    translate,
)
from planner.shop.model import TaskAtom, TaskList
from planner.shop.validate import validate_plan, verify_hddl_plan

HDDL = Path(__file__).resolve().parents[2] / "fixtures" / "corpus" / "hddl"

# problems of the vendored sample that depth-first or iterative-deepening search plans quickly
SOLVED = [
    ("Snake", "pb02.snake.hddl", "first"),
    ("Snake", "pb05.snake.hddl", "first"),
    ("Snake", "pb01.snake.hddl", "id-first"),
    ("Snake", "pb03.snake.hddl", "id-first"),
    ("Factories-simple", "pfile01.hddl", "id-first"),
]


def translation(domain: str, problem: str):
    d, p = HDDL / domain / "domain.hddl", HDDL / domain / problem
    return load(d.read_text(), p.read_text(), str(d), str(p))


def plan_text(t, which="first"):
    result = find_plans(t.domain, t.problem, which=which, cpu_limit=60, explain=False)
    assert result.plans, f"no plan ({result.limit})"
    return result.plans[0], ipc_plan(result.plans[0])


def test_every_vendored_domain_and_problem_reads_and_translates():
    n = 0
    for domain_file in sorted(HDDL.glob("*/domain.hddl")):
        d = parse_hddl_domain(domain_file.read_text(), str(domain_file))
        assert d.actions and d.methods and d.tasks
        for pf in sorted(domain_file.parent.glob("*.hddl")):
            if pf.name == "domain.hddl":
                continue
            assert is_hddl(pf.read_text())
            t = translate(d, parse_hddl_problem(pf.read_text(), str(pf)))
            # every object has its type, and every supertype up to object, as a fact
            objects = t.hddl_problem.objects
            assert objects
            for o, ty in objects.items():
                for anc in d.ancestors(ty):
                    assert (f"type-{anc}", o) in t.problem.state
            # one SHOP method per HDDL method, each one branch named after it, in the order written
            assert [m.branches[0].name for m in t.domain.methods if m.name != TOP] == [m.name for m in d.methods]
            assert {op.name for op in t.domain.operators} >= {"!" + a.name for a in d.actions}
            n += 1
    assert n == 15


@pytest.mark.parametrize("domain,problem,which", SOLVED)
def test_vendored_problems_plan_and_the_ipc_plan_verifies(domain, problem, which):
    t = translation(domain, problem)
    plan, text = plan_text(t, which)
    assert validate_plan(t.domain, t.problem, plan.steps).ok
    verdict = verify_hddl_plan(t, text)
    assert verdict.ok, verdict.error
    parsed = parse_ipc_plan(text)
    assert [a for _, a in parsed.actions] == [(s.name[1:], *s.args) for s in plan.steps]
    assert parsed.roots and all(r in parsed.decompositions or r < len(parsed.actions) for r in parsed.roots)


def test_the_ipc_plan_format_of_snake_pb02():
    t = translation("Snake", "pb02.snake.hddl")
    _, text = plan_text(t)
    lines = text.splitlines()
    assert lines[0] == "==>" and lines[-1] == "<=="
    assert lines[1] == "0 move-long viper px1y2 px2y2 px2y2 px2y1"
    root = next(ln for ln in lines if ln.startswith("root"))
    top = lines[lines.index(root) + 1]
    assert root == "root 8" and top.startswith("8 hunt -> hunt_all ")


# ------------------------------------------------------------------------- the verifier refuses


@pytest.fixture(scope="module")
def snake():
    t = translation("Snake", "pb05.snake.hddl")
    _, text = plan_text(t)
    assert verify_hddl_plan(t, text).ok
    return t, text


def _lines(text):
    return text.splitlines()


def test_verifier_refuses_an_action_that_does_not_apply(snake):
    t, text = snake
    lines = _lines(text)
    lines[1], lines[2] = lines[2].replace("1 ", "0 ", 1), lines[1].replace("0 ", "1 ", 1)  # swap two actions
    v = verify_hddl_plan(t, "\n".join(lines))
    assert not v.ok and "precondition does not hold" in v.error


def test_verifier_refuses_a_method_of_another_task(snake):
    t, text = snake
    bad = text.replace("-> move-base", "-> hunt_done", 1)
    v = verify_hddl_plan(t, bad)
    assert not v.ok and "method hunt_done is for (hunt)" in v.error


def test_verifier_refuses_an_unknown_method(snake):
    t, text = snake
    v = verify_hddl_plan(t, text.replace("-> move-base", "-> move-nowhere", 1))
    assert not v.ok and "no method move-nowhere" in v.error


def test_verifier_refuses_an_action_outside_the_decomposition(snake):
    t, text = snake
    lines = _lines(text)
    root = next(i for i, ln in enumerate(lines) if ln.startswith("root"))
    n = root - 1
    lines.insert(root, f"{n + 100} strike viper px1y0 px0y0")  # not in the tree (and not applicable)
    v = verify_hddl_plan(t, "\n".join(lines))
    assert not v.ok


def test_verifier_refuses_a_wrong_root(snake):
    t, text = snake
    lines = _lines(text)
    root = next(i for i, ln in enumerate(lines) if ln.startswith("root"))
    first_decomp = lines[root + 1].split()[0]
    second = next(ln for ln in lines[root + 2 :] if ln.split()[1] == "hunt").split()[0]
    lines[root] = f"root {first_decomp} {second}"  # two roots: the problem's network is one (hunt)
    v = verify_hddl_plan(t, "\n".join(lines))
    assert not v.ok


def test_verifier_refuses_a_subtask_that_does_not_match(snake):
    t, text = snake
    lines = _lines(text)
    i = next(k for k, ln in enumerate(lines) if "-> move-long-snake" in ln)
    words = lines[i].split()
    words[3] = "px4y4"  # the task's arguments no longer match its action's
    lines[i] = " ".join(words)
    v = verify_hddl_plan(t, "\n".join(lines))
    assert not v.ok


def test_verifier_reads_pandas_own_top_lines(snake):
    t, text = snake
    lines = _lines(text)
    root = next(i for i, ln in enumerate(lines) if ln.startswith("root"))
    roots = lines[root].split()[1:]
    lines[root : root + 1] = ["root 999", "999 __top -> __top_method " + " ".join(roots)]
    assert verify_hddl_plan(t, "\n".join(lines)).ok


def test_a_malformed_plan_file_is_a_message_not_a_traceback(snake):
    t, _ = snake
    for bad in ("", "==>\nx move\n<==", "==>\n0 strike a\nroot 0\n0 hunt -> hunt_all\n<=="):
        v = verify_hddl_plan(t, bad)
        assert not v.ok and v.error


# -------------------------------------------------------------------------------- partial order

PO_DOMAIN = """(define (domain po)
  (:requirements :hierarchy :typing :negative-preconditions :conditional-effects)
  (:types thing)
  (:predicates (did ?x - thing) (ready ?x - thing) (unlocks ?x ?y - thing))
  (:task pair :parameters (?a ?b - thing))
  (:method m-pair
    :parameters (?a ?b - thing)
    :task (pair ?a ?b)
    :precondition (not (= ?a ?b))
    :subtasks (and (s1 (do ?a)) (s2 (do ?b)))
    :ordering (and (< s1 s2)))
  (:action do
    :parameters (?x - thing)
    :precondition (and (not (did ?x)) (ready ?x))
    :effect (and (did ?x) (forall (?y - thing) (when (unlocks ?x ?y) (ready ?y))))))
"""
# a2 is ready only after b1 is done, b2 only after a1: the two pairs must interleave
PO_PROBLEM = """(define (problem p) (:domain po)
  (:objects a1 a2 b1 b2 - thing)
  (:htn :parameters () :subtasks (and (t1 (pair a1 a2)) (t2 (pair b1 b2))))
  (:init (ready a1) (ready b1) (unlocks b1 a2) (unlocks a1 b2))
  (:goal (and (did a2) (did b2))))
"""


def test_partial_order_plans_need_interleaving_and_verify():
    t = load(PO_DOMAIN, PO_PROBLEM, "po.hddl", "p.hddl")
    (m,) = t.domain.methods
    assert m.branches[0].tasks.ordered  # s1 < s2
    assert t.problem.tasks.ordered and not t.problem.tasks.items[0].ordered  # (unordered pairs), then the goal
    plan, text = plan_text(t)
    steps = [s.call() for s in plan.steps if s.name != "!__goal"]
    assert {s[1] for s in steps[:2]} == {"a1", "b1"} and {s[1] for s in steps[2:]} == {"a2", "b2"}
    verdict = verify_hddl_plan(t, text)
    assert verdict.ok, verdict.error
    # one pair entirely before the other is not executable; a pair's second action first breaks s1 < s2
    lines = text.splitlines()
    root = next(i for i, ln in enumerate(lines) if ln.startswith("root"))
    acts = {ln.split()[2]: ln.split()[0] for ln in lines[1:root]}
    decomps = "\n".join(lines[root:])

    def with_order(*names):
        ids = {acts[n]: str(k) for k, n in enumerate(names)}
        body = [f"{k} do {n}" for k, n in enumerate(names)]
        tail = []
        for ln in decomps.splitlines():
            if "->" in ln:
                head, kids = ln.split("->")
                words = kids.split()
                tail.append(f"{head}-> {words[0]} " + " ".join(ids.get(w, w) for w in words[1:]))
            else:
                tail.append(ln)
        return "\n".join(["==>", *body, *tail])

    assert verify_hddl_plan(t, with_order("a1", "b1", "a2", "b2")).ok
    assert verify_hddl_plan(t, with_order("b1", "a1", "b2", "a2")).ok
    v = verify_hddl_plan(t, with_order("a1", "a2", "b1", "b2"))
    assert not v.ok and "precondition does not hold" in v.error
    # in the wrong order within a pair, but executable: swap the roles by a domain where all are ready
    free = load(
        PO_DOMAIN,
        PO_PROBLEM.replace("(ready a1) (ready b1)", "(ready a1) (ready b1) (ready a2) (ready b2)"),
        "po.hddl",
        "p.hddl",
    )
    v = verify_hddl_plan(free, with_order("a2", "a1", "b1", "b2"))
    assert not v.ok and "orders s1 before s2" in v.error


def test_the_goal_must_hold_at_the_end():
    t = load(PO_DOMAIN, PO_PROBLEM.replace("(did b2))", "(did b2) (not (did a1)))"), "po.hddl", "p.hddl")
    result = find_plans(t.domain, t.problem, cpu_limit=30)
    assert not result.plans and result.limit is None  # no plan reaches that goal
    _, text = plan_text(load(PO_DOMAIN, PO_PROBLEM, "po.hddl", "p.hddl"))
    v = verify_hddl_plan(t, text)
    assert not v.ok and ":goal" in v.error


def test_orderings_that_give_a_total_order_become_an_ordered_list():
    problem = PO_PROBLEM.replace(
        ":subtasks (and (t1 (pair a1 a2)) (t2 (pair b1 b2))))",
        ":subtasks (and (t1 (pair a1 a2)) (t2 (pair b1 b2))) :ordering (and (< t2 t1)))",
    )
    t = load(PO_DOMAIN, problem, "po.hddl", "p.hddl")
    assert t.problem.tasks == TaskList(
        True, (TaskAtom("pair", ("b1", "b2")), TaskAtom("pair", ("a1", "a2")), TaskAtom("!__goal", ()))
    )
    result = find_plans(t.domain, t.problem, cpu_limit=30)
    assert not result.plans  # b2 needs a1 first: with t2 before t1 there is no plan


def test_htn_parameters_and_method_constraints():
    domain = PO_DOMAIN.replace(":precondition (not (= ?a ?b))", ":constraints (not (= ?a ?b))")
    problem = PO_PROBLEM.replace(
        ":parameters () :subtasks (and (t1 (pair a1 a2)) (t2 (pair b1 b2))))",
        ":parameters (?z - thing) :subtasks (and (t1 (pair a1 a2)) (t2 (pair b1 ?z))))",
    )
    t = load(domain, problem, "po.hddl", "p.hddl")
    plan, text = plan_text(t)
    assert ("!do", "b2") in [s.call() for s in plan.steps]  # ?z = b2, the goal says
    verdict = verify_hddl_plan(t, text)
    assert verdict.ok, verdict.error
    assert text.splitlines()[5].startswith("root ")  # the :htn's parameters leave no task of their own


N_SHAPED = """(define (domain n) (:requirements :hierarchy)
  (:task top :parameters ())
  (:method m :parameters () :task (top)
    :subtasks (and (a (x)) (b (x)) (c (x)) (d (x)))
    :ordering (and (< a c) (< b c) (< b d)))
  (:action x :parameters ()))
"""


def test_a_partial_order_that_is_not_series_parallel_is_refused_with_its_line():
    with pytest.raises(ShopSyntaxError) as err:
        load(N_SHAPED, "(define (problem p) (:domain n) (:htn :subtasks (top)))", "n.hddl", "p.hddl")
    assert err.value.source == "n.hddl" and err.value.line == 3
    assert "not series-parallel" in err.value.message


def test_a_cyclic_ordering_is_refused():
    cyclic = N_SHAPED.replace("(< a c) (< b c) (< b d)", "(< a b) (< b a)")
    with pytest.raises(ShopSyntaxError, match="cycle"):
        load(cyclic, "(define (problem p) (:domain n) (:htn :subtasks (top)))", "n.hddl", "p.hddl")


# ---------------------------------------------------------------------------------- bad input

M_HEAD = "(define (domain d)\n (:task t :parameters ())\n (:method m :parameters () :task (t)\n"
BAD = [
    ("(define (domain d) (:action a :parameters (?x - ) :effect ()))", 1, "'-' must"),
    ("(define (domain d)\n (:method m :parameters (?x) :subtasks ()))", 2, ":task (name args...) is missing"),
    ("(define (domain d)\n (:task t :parameters ())\n (:bogus x))", 3, "unknown or unsupported domain item :bogus"),
    ("(define (domain d)\n (:action a :parameters () :frobnicate ()))", 2, "unknown keyword :frobnicate"),
    ("(define (domain d) (:task t :parameters ())", 1, ""),  # unbalanced parentheses
    ("(domain d)", 1, "no (define (domain NAME)"),
    (
        M_HEAD + "  :subtasks (and (s1 (t)) (s1 (t)))))",
        3,
        "used twice",
    ),
    (
        M_HEAD + "  :subtasks (and (s1 (t))) :ordering (< s1 s9)))",
        3,
        "s9",
    ),
    (
        M_HEAD + "  :ordered-subtasks (nope)))",
        3,
        "neither a task nor an action",
    ),
    (
        "(define (domain d)\n (:task t :parameters (?a))\n"
        " (:method m :parameters () :task (t ?a)\n  :ordered-subtasks ()))",
        3,
        "?a is not among its :parameters",
    ),
    ("(define (domain d)\n (:action a :parameters () :effect (increase (fuel) 2)))", 2, "numeric effect"),
]


@pytest.mark.parametrize("text,line,message", BAD)
def test_malformed_hddl_names_file_and_line(text, line, message):
    problem = "(define (problem p) (:domain d) (:htn :subtasks ()))"
    with pytest.raises(ShopError) as err:
        load(text, problem, "bad.hddl", "p.hddl")
    assert err.value.source == "bad.hddl"
    assert err.value.line == line
    assert message in err.value.message


def test_a_problem_with_a_bad_item_names_its_line():
    domain = (HDDL / "Snake" / "domain.hddl").read_text()
    with pytest.raises(ShopError) as err:
        load(domain, "(define (problem p) (:domain snake)\n (:init (at ?x)))", "d.hddl", "p.hddl")
    assert (err.value.source, err.value.line) == ("p.hddl", 2) and "not ground" in err.value.message


def test_truncated_real_files_give_shop_errors_only():
    """Every prefix (cut at a line end) of a real domain either loads or raises a ShopError: never an
    internal exception."""
    dom = (HDDL / "Factories-simple" / "domain.hddl").read_text()
    prob = (HDDL / "Factories-simple" / "pfile01.hddl").read_text()
    lines = dom.splitlines(keepends=True)
    for k in range(0, len(lines), 3):
        text = "".join(lines[:k]) + ")" * (k % 4)
        try:
            load(text, prob, "d.hddl", "p.hddl")
        except ShopError as exc:
            assert exc.source in ("d.hddl", "p.hddl")
    plines = prob.splitlines(keepends=True)
    for k in range(0, len(plines)):
        try:
            load(dom, "".join(plines[:k]) + ")" * (k % 3), "d.hddl", "p.hddl")
        except ShopError as exc:
            assert exc.source in ("d.hddl", "p.hddl")


RUNAWAY = """(define (domain loop) (:requirements :hierarchy)
  (:task spin :parameters ())
  (:method again :parameters () :task (spin) :ordered-subtasks (and (tick) (spin)))
  (:action tick :parameters ()))
"""


def test_runaway_recursion_stops_at_a_limit():
    t = load(RUNAWAY, "(define (problem p) (:domain loop) (:htn :subtasks (spin)))", "loop.hddl", "p.hddl")
    result = find_plans(t.domain, t.problem, max_depth=500, cpu_limit=30, explain=False)
    assert not result.plans and result.limit == "depth"


# ------------------------------------------------------- the validator: forall effects and assign

FORALL = """(defdomain lights (
  (:operator (!switch-off ?room)
    ((room ?room) (assign ?n (+ 1 1)) (eval (= ?n 2)))
    ((forall (?l) ((light ?l ?room) (on ?l)) ((on ?l))))
    ((dark ?room)))
  (:operator (!read ?room) ((on ?l) (light ?l ?room)) () ((read ?room)))))
"""


def test_validator_expands_forall_effects_and_binds_assign():
    from planner.shop import parse_domain, parse_problems

    d = parse_domain(FORALL)
    (p,) = parse_problems(
        "(defproblem p lights ((room k) (room h) (light l1 k) (light l2 k) (light l3 h) (on l1) (on l2) (on l3)) "
        "((!switch-off k)))"
    )
    v = validate_plan(d, p, [("!switch-off", "k")])
    assert v.ok and ("on", "l3") in v.final_state and ("on", "l1") not in v.final_state
    assert ("dark", "k") in v.final_state
    assert validate_plan(d, p, [("!switch-off", "k"), ("!read", "h")]).ok
    bad = validate_plan(d, p, [("!switch-off", "k"), ("!read", "k")])  # the forall turned k's lights off
    assert not bad.ok and "step 1" in bad.error
    wrong_sum = parse_domain(FORALL.replace("(= ?n 2)", "(= ?n 3)"))
    assert not validate_plan(wrong_sum, p, [("!switch-off", "k")]).ok
