"""Language features, each pinned to the SHOP2 manual case it implements, and SHOP3's own results
for its toy and feature examples (expected/toy-and-features.sexp).  How fast limits stop a search is
measured by ``bench/planner.py``; here they are pinned by where the search stops."""

import time

import pytest
import shop_cases
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planner.shop import (
    ShopError,
    UnboundVariableError,
    UnknownTaskError,
    UnsupportedFunctionError,
    find_plans,
    parse_domain,
    parse_problems,
    validate_plan,
)


def plans_of(result):
    return [(p.cost, [s.call() for s in p.steps]) for p in result.plans]


def _records():
    out = []
    for rec in shop_cases.expected_toy_results():
        which, opt = rec["which"], rec["optimize"]
        # Not part of this planner's API: SHOP3's :all-shallowest, its :all + :optimize-cost filtering,
        # and :shallowest + :optimize-cost t (shallowest, then cheapest).  :shallowest alone or with a
        # cost bound is compared with our "shortest" (fewest actions): on these problems the
        # shallowest decomposition is also the one with fewest actions.
        if (
            which == ":all-shallowest"
            or (which == ":all" and opt is not None)
            or (which == ":shallowest" and opt == "t")
        ):
            continue
        out.append(pytest.param(rec, id=f"{rec['file'].rsplit('/', 1)[-1]}:{rec['problem']}:{which}:{opt}"))
    return out


@pytest.mark.parametrize("rec", _records())
def test_shop3_toy_and_feature_results(rec):
    """SHOP2 manual "find-plans": :which :first / :all, :optimize-cost t (cheapest) and N (bound)."""
    rel = shop_cases.file_for(rec["file"])
    domain = shop_cases.domain(rel)
    problem = shop_cases.problems(rel)[rec["problem"]]
    kwargs = {"which": {":all": "all", ":shallowest": "shortest"}.get(rec["which"], "first")}
    if rec["optimize"] == "t":
        kwargs["which"] = "cheapest"
    elif isinstance(rec["optimize"], (int, float)):
        kwargs["cost_bound"] = rec["optimize"]
    if rec["error"]:
        # p4: an unquoted symbol reaches a Lisp function; SHOP3 fails with an unbound variable, we
        # refuse the user-defined comparison function #'test-compare first.  Both are errors.
        with pytest.raises(ShopError):
            find_plans(domain, problem, **kwargs)
        return
    if rec["file"].endswith("sort-example.lisp") and rec["problem"] == "p5":
        with pytest.raises(UnsupportedFunctionError, match="test-compare"):
            find_plans(domain, problem, **kwargs)
        return
    result = find_plans(domain, problem, **kwargs)
    assert plans_of(result) == rec["plans"]
    assert len(result.plans) == rec["n"]


def test_if_then_else_method_branches():
    """SHOP2 manual, methods: branches are if-then-else; only the first applicable one is used."""
    d = shop_cases.domain("toy/basic-example.lisp")
    (p1,) = parse_problems("(defproblem p basic-example ((have kiwi)) ((swap banjo kiwi)))")
    result = find_plans(d, p1, which="all")
    assert plans_of(result) == [(2.0, [("!drop", "kiwi"), ("!pickup", "banjo")])]
    tree = result.plans[0].tree.roots[0]
    assert tree.method == "swap" and tree.branch == "branch-2"


DOMAIN = """
(defdomain feats (
  (:operator (!visit ?x) () () ((visited ?x)))
  (:operator (!!mark ?x) () () ((marked ?x)) 0)
  (:operator (!noop) () () () 0)
  (:method (first-only) (:first (item ?x)) ((!visit ?x)))
  (:method (all-items) ((item ?x)) ((!visit ?x)))
  (:method (forall-test) ((forall (?x) ((item ?x)) ((ok ?x)))) ((!noop)))
  (:method (exists-test) ((exists (?x) ((item ?x)) ((ok ?x)))) ((!noop)))
  (:method (imply-test ?y) ((imply (item ?y) (ok ?y))) ((!visit ?y)))
  (:method (or-test) ((or (missing ?x) (item ?x))) ((!visit ?x)))
  (:method (not-test) ((item ?x) (not (ok ?x))) ((!visit ?x)))
  (:method (setof-test) ((setof ?x (item ?x) ?all) (assign ?n (length '?all))) ((!visit ?n)))
  (:method (arith ?a ?b) ((assign ?s (+ ?a ?b)) (call < ?s 10) (eval (member '?a '(1 2 3))))
           ((!visit ?s)))
  (:method (above-test ?x ?y) ((above ?x ?y)) ((!visit ?x)))
  (:method (internal) () ((!!mark a) (!visit a)))
  (:operator (!check ?x) ((ok ?x)) () ())
  (:method (deep) ((item ?x)) ((!check ?x)))
  (:- (above ?x ?y) direct ((on ?x ?y)))
  (:- (above ?x ?y) indirect ((on ?x ?z) (above ?z ?y)))))
"""
STATE = "((item a) (item b) (item c) (ok a) (ok b) (on a b) (on b c) (on c d))"


def run(tasks, which="first", state=STATE, **kw):
    d = parse_domain(DOMAIN, "feats.lisp")
    (p,) = parse_problems(f"(defproblem p feats {state} {tasks})", "p.lisp")
    return find_plans(d, p, which=which, **kw)


def test_first_takes_only_the_first_satisfier():
    """SHOP2 manual, logical precondition (:first ...): only the first satisfier is used."""
    assert plans_of(run("((first-only))", "all")) == [(1.0, [("!visit", "c")])]  # newest fact first
    # method preconditions otherwise give every satisfier, in SHOP3's order (as written here)
    assert [p[1][0][1] for p in plans_of(run("((all-items))", "all"))] == ["a", "b", "c"]


def test_forall_exists_imply_or_not():
    """SHOP2 manual, logical expressions: forall, exists, imply, or, not (negation as failure)."""
    assert not run("((forall-test))").plans  # (ok c) is missing
    assert run("((forall-test))", state="((item a) (ok a))").plans
    assert run("((exists-test))").plans
    assert plans_of(run("((imply-test c))")) == []  # (item c) holds, (ok c) does not
    assert run("((imply-test z))").plans  # antecedent false: implication holds
    # SHOP3's or gathers each disjunct's answers and then prepends each one's continuations, so a
    # method sees (item ?x) answers newest fact first here -- unlike a plain (item ?x) precondition
    assert [p[1][0][1] for p in plans_of(run("((or-test))", "all"))] == ["c", "b", "a"]
    assert plans_of(run("((not-test))", "all")) == [(1.0, [("!visit", "c")])]


# ---------------------------------------------- quantifiers that reuse a variable name: SHOP3's scoping
#
# SHOP3 gives a quantifier's variable list no scope of its own: its prover substitutes every binding
# made so far into the goals still to prove (``apply-substitution``, a plain tree walk), and
# ``standard-satisfiers-for-forall``/``-exists`` never read the list.  An inner ``(exists (?x) ...)``
# under an outer ``?x`` therefore tests the outer value; it does not shadow it.  The expected results
# below are SHOP3 4.3.1's on SBCL 2.2.9 (``find-plans :which :first``, run 2026-12-16 on this machine
# kind); the property compares the planner with a substitution evaluator written here.

QUANT_STATE = "((p a) (p b) (q c))"
QUANT_CASES = [
    # (precondition, SHOP3 plans it, what a logic with shadowing would say)
    ("((forall (?x) ((p ?x)) ((exists (?x) ((q ?x)) ((q ?x))))))", False, True),
    ("((exists (?x) ((p ?x)) ((exists (?x) ((q ?x)) ((q ?x))))))", False, True),
    ("((p ?x) (exists (?x) ((q ?x)) ((q ?x))))", False, True),
    ("((forall (?x) ((p ?x)) ((forall (?x) ((q ?x)) ((p ?x))))))", True, False),
    # the quantifier's binding is undone after it: ?x is free again for (p ?x)
    ("((exists (?x) ((q ?x)) ((q ?x))) (p ?x))", True, True),
]


def _quant_plans(precondition, state, subtask="(!ok done)", which="first"):
    d = parse_domain(
        f"(defdomain quant ((:operator (!ok ?v) () () ()) (:method (t) {precondition} ({subtask}))))",
        "quant.lisp",
    )
    (p,) = parse_problems(f"(defproblem pq quant {state} ((t)))", "pq.lisp")
    return find_plans(d, p, which=which).plans


def _read(text):
    """A tiny s-expression reader for the reference: nested tuples of lower-case strings."""
    stack: list[list] = [[]]
    for tok in text.replace("(", " ( ").replace(")", " ) ").split():
        if tok == "(":
            stack.append([])
        elif tok == ")":
            done = tuple(stack.pop())
            stack[-1].append(done)
        else:
            stack[-1].append(tok.lower())
    (form,) = stack[0]
    return form


@pytest.mark.parametrize(("pre", "shop3", "shadowing"), QUANT_CASES)
def test_a_reused_quantifier_variable_is_substituted_as_shop3_does(pre, shop3, shadowing):
    assert bool(_quant_plans(pre, QUANT_STATE)) is shop3
    assert bool(_ref_sat(_read(pre), {}, _read(QUANT_STATE))) is shop3
    # the cases tell the two readings apart (but the last, where both agree)
    assert bool(_ref_sat(_read(pre), {}, _read(QUANT_STATE), shadow=True)) is shadowing


def test_the_quantifier_binding_does_not_leak():
    pre = "((exists (?x) ((q ?x)) ((q ?x))) (p ?x))"
    assert sorted(p.steps[0].call()[1] for p in _quant_plans(pre, QUANT_STATE, "(!ok ?x)", "all")) == ["a", "b"]


def _ref_sat(goal, b, facts, shadow=False):
    """Every binding (a dict) that proves ``goal`` from ``facts`` extending ``b``, by substitution:
    quantifier variable lists are ignored, as in SHOP3's prover (``shadow``: a quantifier's variables
    are new ones inside it, the reading SHOP3 does not have)."""
    if not goal:
        return [b]
    if isinstance(goal[0], tuple):  # a goal list: prove goal by goal
        out = []
        for b1 in _ref_sat(goal[0], b, facts, shadow):
            out += _ref_sat(goal[1:], b1, facts, shadow)
        return out
    head = goal[0]
    if head == "and":
        return _ref_sat(goal[1:], b, facts, shadow)
    if head == "or":
        return [b1 for g in goal[1:] for b1 in _ref_sat(g, b, facts, shadow)]
    if head == "not":
        return [] if _ref_sat(goal[1], b, facts, shadow) else [b]
    if head in ("forall", "exists"):
        inner = {k: v for k, v in b.items() if k not in goal[1]} if shadow else b
        cases = [bool(_ref_sat(goal[3], b2, facts, shadow)) for b2 in _ref_sat(goal[2], inner, facts, shadow)]
        return [b] if (all(cases) if head == "forall" else any(cases)) else []
    out = []
    for fact in facts:
        if len(fact) != len(goal) or fact[0] != head:
            continue
        b1 = dict(b)
        for arg, val in zip(goal[1:], fact[1:]):
            arg = b1.get(arg, arg)
            if arg.startswith("?"):
                b1[arg] = val
            elif arg != val:
                break
        else:
            out.append(b1)
    return out


_VARS = ("?x", "?y")
_ARG = st.sampled_from([*_VARS, "a", "b"])
_ATOM = st.one_of(
    st.builds(lambda a: f"(p {a})", _ARG),
    st.builds(lambda a: f"(q {a})", _ARG),
    st.builds(lambda a, c: f"(r {a} {c})", _ARG, _ARG),
)
_FORMULA = st.recursive(
    _ATOM,
    lambda sub: st.one_of(
        st.builds(lambda f: f"(not {f})", sub),
        st.builds(lambda f, g: f"(and {f} {g})", sub, sub),
        st.builds(lambda f, g: f"(or {f} {g})", sub, sub),
        st.builds(
            lambda q, v, f, g: f"({q} ({v}) ({f}) ({g}))",
            st.sampled_from(["forall", "exists"]),
            st.sampled_from(_VARS),
            sub,
            sub,
        ),
    ),
    max_leaves=6,
)
_FACT = st.one_of(
    st.builds(lambda c: f"(p {c})", st.sampled_from("abc")),
    st.builds(lambda c: f"(q {c})", st.sampled_from("abc")),
    st.builds(lambda c, e: f"(r {c} {e})", st.sampled_from("abc"), st.sampled_from("abc")),
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(formula=_FORMULA, facts=st.lists(_FACT, max_size=6, unique=True), outer=st.booleans())
def test_nested_quantifiers_agree_with_a_substitution_evaluator(formula, facts, outer):
    """Random nested quantifiers over ?x and ?y, reusing the names, under an outer binding of ?x
    (``(p ?x)`` first: the values of ?x planned with are those the reference proves) or none (a plan
    exactly when the reference proves the formula)."""
    state = "(" + " ".join(facts) + ")"
    if outer:
        pre = f"((p ?x) {formula})"
        got = {p.steps[0].call()[1] for p in _quant_plans(pre, state, "(!ok ?x)", "all")}
        assert got == {b["?x"] for b in _ref_sat(_read(pre), {}, _read(state))}
    else:
        pre = f"({formula})"
        assert bool(_quant_plans(pre, state)) == bool(_ref_sat(_read(pre), {}, _read(state)))


def test_setof_assign_call_eval():
    """SHOP2 manual: (assign ?v expr), (call f args), (eval expr); SHOP3's setof."""
    assert plans_of(run("((setof-test))")) == [(1.0, [("!visit", 3)])]
    assert plans_of(run("((arith 2 3))")) == [(1.0, [("!visit", 5)])]
    assert not run("((arith 4 3))").plans  # 4 is not a member of (1 2 3)
    assert not run("((arith 2 9))").plans  # 11 is not < 10


def test_recursive_axioms():
    """SHOP2 manual, axioms: recursive axioms with named branches (SHOP's if-then-else cut)."""
    assert plans_of(run("((above-test a d))")) == [(1.0, [("!visit", "a")])]
    assert not run("((above-test d a))").plans


def test_axiom_branches_cut_like_if_then_else():
    """SHOP3 features/axiom-else-bug.lisp: once an axiom branch holds, later branches are not tried."""
    d = shop_cases.domain("features/axiom-else-bug.lisp")
    ps = shop_cases.problems("features/axiom-else-bug.lisp")
    assert plans_of(find_plans(d, ps["is-domain-ok"])) == [(1.0, [("!operator",)])]
    assert plans_of(find_plans(d, ps["testing-labeled-axioms"])) == [(1.0, [("!operator",)])]
    assert find_plans(d, ps["testing-check-constraint"]).plans == ()
    assert plans_of(find_plans(d, ps["this-should-work-if-patch-is-ok"])) == [
        (2.0, [("!establish-bad-axiom",), ("!check-bad-axiom",)])
    ]


def test_internal_operators_are_not_actions():
    """SHOP2 manual, internal operators: !!name steps are in the plan but are not actions."""
    plan = run("((internal))").plans[0]
    assert [s.name for s in plan.steps] == ["!!mark", "!visit"]
    assert [s.name for s in plan.actions] == ["!visit"] and plan.cost == 1.0


PROTECTIONS = shop_cases.BENCH / "features" / "protection-test.lisp"


@pytest.mark.parametrize(
    "tasks, plannable",
    [
        ("((!positive-op) (!add-protect) (!negative-op))", False),  # item three
        ("((!add-neg-protect) (!positive-op))", False),
        ("((!positive-op) (!add-protect) (!remove-protect) (!negative-op))", True),  # items four, five
        ("((!add-neg-protect) (!remove-neg-protect) (!positive-op))", True),
        ("((!positive-op) (!add-protect) (!add-protect) (!remove-protect) (!negative-op))", False),  # six
        ("((!positive-op) (!add-protect) (!add-protect) (!remove-protect) (!remove-protect) (!negative-op))", True),
        ("((!remove-protect) (!positive-op) (!negative-op))", True),  # removing an absent protection is a no-op
    ],
)
def test_protections_and_protection_arithmetic(tasks, plannable):
    """SHOP2 manual, protections: (:protection a) in add/delete lists; counts add up (protection-test.lisp)."""
    d = parse_domain(PROTECTIONS.read_text(), str(PROTECTIONS))
    (p,) = parse_problems(f"(defproblem p protection-test-domain () {tasks})")
    assert bool(find_plans(d, p).plans) == plannable


def test_adding_a_violated_protection_is_an_error():
    """SHOP3 signals an error when an operator protects a condition that does not hold."""
    d = parse_domain(PROTECTIONS.read_text(), str(PROTECTIONS))
    (p,) = parse_problems("(defproblem p protection-test-domain () ((!add-protect)))")
    with pytest.raises(ShopError, match="does not hold"):
        find_plans(d, p)


SEARCH_DOMAIN = """
(defdomain modes (
  (:operator (!step ?x) () () () 1)
  (:operator (!pricey ?x) () () () 10)
  (:method (go) long () ((!step a) (!step b) (!step c)))
  (:method (go) () ((!step x) (!step y)))
  (:method (go) () ((!pricey z)))
  (:method (go) () ((!step p) (!step q)))
  (:method (forever) () ((!step r) (forever)))))
"""


def _modes(tasks):
    d = parse_domain(SEARCH_DOMAIN, "modes.lisp")
    (p,) = parse_problems(f"(defproblem p modes () {tasks})")
    return d, p


def test_search_modes_first_all_shortest_cheapest():
    """SHOP2 manual find-plans :which; shortest = fewest actions, ties to the first found."""
    d, p = _modes("((go))")
    assert plans_of(find_plans(d, p)) == [(3.0, [("!step", "a"), ("!step", "b"), ("!step", "c")])]
    assert len(find_plans(d, p, which="all").plans) == 4
    assert plans_of(find_plans(d, p, which="shortest")) == [(10.0, [("!pricey", "z")])]
    assert plans_of(find_plans(d, p, which="cheapest")) == [(2.0, [("!step", "x"), ("!step", "y")])]


def test_limits_return_what_was_found_and_never_hang():
    """Unbounded recursion hits the depth limit; node and time limits stop the search too."""
    d, p = _modes("((forever))")
    r = find_plans(d, p, max_depth=200)
    assert r.limit == "depth" and r.plans == () and r.stats.nodes_expanded == 200
    r = find_plans(d, p, max_nodes=500)
    assert r.limit == "nodes" and r.stats.nodes_expanded == 500
    r = find_plans(d, p, time_limit=0.2, max_depth=10**9)
    assert r.limit == "time" and r.plans == () and r.stats.nodes_expanded > 0
    d, p = _modes("((go))")
    r = find_plans(d, p, which="all", max_nodes=5)
    assert r.limit == "nodes" and len(r.plans) == 1  # the plan found before the limit is kept


def test_progress_reports_nodes_expanded():
    """The progress callback gets the number of nodes expanded, increasing, and a final count."""
    d, p = _modes("((forever))")
    seen = []
    find_plans(d, p, max_depth=5000, progress=seen.append)
    assert seen and seen == sorted(seen) and seen[-1] >= 4000


def test_plan_tree_and_stats():
    """Every plan carries its decomposition tree: task -> method + branch -> subtasks -> steps."""
    d = shop_cases.domain("logistic/logistic.lisp")
    p = shop_cases.problems("logistic/Log_ran_problems_15.lisp")["log-ran-15-1"]
    r = find_plans(d, p)
    plan = r.plans[0]
    roots = plan.tree.roots
    assert len(roots) == 15 and roots[0].task == ("obj-at", "package1", "loc8-1")
    assert roots[0].method == "obj-at" and roots[0].branch == "same-city-deliver"
    step_indexes = []

    def walk(n):
        if n.step is not None:
            step_indexes.append(n.step)
            assert plan.steps[n.step].call() == n.task
        for c in n.children:
            walk(c)

    for root in roots:
        walk(root)
    assert sorted(step_indexes) == list(range(len(plan.steps)))
    assert r.stats.nodes_expanded > len(plan.steps)
    assert plan.tree.to_dict()["roots"][0]["children"][0]["task"][0] == "in-city-delivery"


def test_explanation_names_the_first_failing_literal():
    """A failed search says, per top task, which method branches were tried and where they failed."""
    d = parse_domain(DOMAIN, "feats.lisp")
    (p,) = parse_problems("(defproblem p feats ((item a)) ((deep) (!visit b)))")
    r = find_plans(d, p)
    assert r.plans == ()
    report = r.explanation.to_dict()["tasks"][0]
    assert report["task"] == "(deep)"
    assert report["branches"] == [
        {
            "method": "deep",
            "branch": "branch-1",
            "outcome": "applicable",
            "failed_literal": None,
            "line": report["branches"][0]["line"],
        }
    ]
    (p,) = parse_problems("(defproblem p feats ((item a) (ok a)) ((not-test)))")
    text = find_plans(d, p).explanation.to_text()
    assert "not-test / branch-1" in text and "fails at (not (ok ?x))" in text


def test_explanation_reports_the_deepest_dead_end_in_its_state():
    """Where the search got furthest: the steps done, and why the next task could not be done there."""
    d = parse_domain(
        """(defdomain deliver (
      (:operator (!move ?from ?to) ((at ?from) (road ?from ?to)) ((at ?from)) ((at ?to)))
      (:operator (!drop ?p ?where) ((at ?where) (holding ?p)) ((holding ?p)) ((delivered ?p)))
      (:method (deliver ?p ?to) () ((go ?to) (!drop ?p ?to)))
      (:method (go ?to) here ((at ?to)) () step ((at ?x) (road ?x ?to)) ((!move ?x ?to)))))""",
        "d.lisp",
    )
    (p,) = parse_problems(
        "(defproblem p deliver ((at a) (road a b) (holding parcel)) ((!move a b) (deliver parcel c)))"
    )
    r = find_plans(d, p)
    deepest = r.explanation.to_dict()["deepest"]
    assert deepest["steps_done"] == 1 and deepest["last_steps"] == ["(!move a b)"]
    (go,) = deepest["pending"]
    assert go["task"] == "(go c)"
    assert [(b["branch"], b["failed_literal"]) for b in go["branches"]] == [("here", "(at c)"), ("step", "(road ?x c)")]


def test_unknown_task_unbound_effect_and_unsupported_function_errors():
    """Domain author errors are typed, located and name the culprit."""
    with pytest.raises(UnknownTaskError, match="unknown task fly") as e:
        d = parse_domain(DOMAIN, "feats.lisp")
        (p,) = parse_problems("(defproblem p feats () ((fly)))", "p.lisp")
        find_plans(d, p)
    assert e.value.source == "p.lisp"
    bad = parse_domain("(defdomain b ((:operator (!put ?x) () () ((on ?x ?y)))))", "b.lisp")
    (p,) = parse_problems("(defproblem p b () ((!put a)))")
    with pytest.raises(UnboundVariableError, match=r"\?y") as e:
        find_plans(bad, p)
    assert e.value.source == "b.lisp" and e.value.line == 1
    evil = parse_domain(
        '(defdomain e (\n(:method (m) ((eval (run-program "rm"))) ((!a)))\n(:operator (!a) () () ())))', "e.lisp"
    )
    (p,) = parse_problems("(defproblem p e () ((m)))")
    with pytest.raises(UnsupportedFunctionError, match="run-program") as e:
        find_plans(evil, p)
    assert e.value.line == 2


def test_explanation_looks_inside_first():
    """The blocks domain's (:first ...) preconditions: the failing literal is named, not the form."""
    d = parse_domain(
        DOMAIN.replace(
            "(:method (first-only) (:first (item ?x))", "(:method (first-only) (:first (item ?x) (ok ?x) (on ?x ?y))"
        ),
        "f.lisp",
    )
    (p,) = parse_problems("(defproblem p feats ((item a) (ok a)) ((first-only)))")
    text = find_plans(d, p).explanation.to_text()
    assert "fails at (on ?x ?y)" in text


def test_results_and_domains_serialise():
    """Plans go to JSON (API, jobs) and domains survive pickling (worker processes) with no caches."""
    import json
    import pickle

    d = shop_cases.domain("toy/basic-example.lisp")
    p = shop_cases.problems("toy/basic-example.lisp")["problem1"]
    result = find_plans(d, p)
    out = json.loads(json.dumps(result.to_dict(tree=True)))
    assert out["plans"][0]["steps"] == [["!drop", "banjo"], ["!pickup", "kiwi"]]
    assert out["plans"][0]["tree"]["roots"][0]["task"] == ["swap", "banjo", "kiwi"]
    assert out["stats"]["plans_found"] == 1 and out["limit"] is None
    assert d.index.planner is not None  # the planner compiled for it is kept for the next search
    again = pickle.loads(pickle.dumps(d))
    assert again == d and again.index.planner is None and again.index.methods is None
    assert find_plans(again, p).plans[0].steps == result.plans[0].steps


def test_depth_cut_is_not_a_limit_when_a_first_plan_is_found():
    """SHOP's depth cutoff prunes; a first plan found beside a cut branch is a plain success."""
    d = parse_domain(
        """(defdomain dc ((:operator (!tick) () () ())
        (:method (spin) deep () ((!tick) (spin)))
        (:method (spin) () ((!tick)))))""",
        "dc.lisp",
    )
    (p,) = parse_problems("(defproblem p dc () ((spin)))")
    r = find_plans(d, p, max_depth=20)
    assert r.limit is None and len(r.plans[0].steps) == 10
    r = find_plans(d, p, which="all", max_depth=20)
    assert r.limit == "depth" and [len(pl.steps) for pl in r.plans] == list(range(10, 0, -1))


def test_endless_axiom_recursion_is_a_shop_error():
    """SHOP2 manual, axioms: a recursive axiom without a reachable base case is reported, not a crash."""
    d = parse_domain(
        "(defdomain r ((:- (p ?x) ((p ?x))) (:method (m) ((p 1)) ((!a))) (:operator (!a) () () ())))", "r.lisp"
    )
    (p,) = parse_problems("(defproblem pr r () ((m)))")
    with pytest.raises(ShopError, match="recurses without end"):
        find_plans(d, p)


def test_forall_in_delete_and_add_lists():
    """SHOP2 manual, operators: (forall (?v) bounds effects) in delete and add lists, expanded in the
    state before the operator applies."""
    d = parse_domain(
        """(defdomain fe (
        (:operator (!sweep ?room)
                   ()
                   ((forall (?x) ((in ?x ?room)) ((in ?x ?room))))
                   ((forall (?x) ((in ?x ?room)) ((in ?x bin))) (swept ?room)))
        (:operator (!check ?x) ((in ?x bin) (not (in ?x kitchen))) () ())
        (:method (tidy ?r) () ((!sweep ?r) (!check cup) (!check fork)))))""",
        "fe.lisp",
    )
    (p,) = parse_problems("(defproblem p fe ((in cup kitchen) (in fork kitchen) (in sofa hall)) ((tidy kitchen)))")
    r = find_plans(d, p)
    assert [s.call() for s in r.plans[0].steps] == [("!sweep", "kitchen"), ("!check", "cup"), ("!check", "fork")]
    (p,) = parse_problems("(defproblem p fe ((in cup kitchen) (in fork hall)) ((tidy kitchen)))")
    assert find_plans(d, p).plans == ()


NAVIGATION = """
(defdomain nav (
  (:operator (!move-to ?r ?from ?to) ((at ?r ?from) (adjacent ?from ?to) (not (door-between ?from ?to ?d)))
             ((at ?r ?from)) ((at ?r ?to)))
  (:operator (!pass-door ?r ?from ?to ?d) ((at ?r ?from) (door-between ?from ?to ?d) (open ?d))
             ((at ?r ?from)) ((at ?r ?to)))
  (:operator (!press-button ?r ?b ?d) ((at ?r ?where) (button-of ?d ?b ?where)) () ((open ?d)))
  (:operator (!!visit ?x) () () ((visited ?x)) 0)
  (:operator (!!unvisit ?x) () ((visited ?x)) () 0)
  (:method (navigate ?r ?from ?to)
    no-op ((same ?from ?to)) ()
    through-open-door ((door-between ?from ?to ?d) (open ?d)) ((!pass-door ?r ?from ?to ?d))
    through-closed-door ((door-between ?from ?to ?d) (button-of ?d ?b ?from))
      ((!press-button ?r ?b ?d) (!pass-door ?r ?from ?to ?d))
    adjacent ((adjacent ?from ?to)) ((!move-to ?r ?from ?to))
    recurse ((adjacent ?from ?mid) (not (visited ?mid)))
      ((!!visit ?mid) (navigate ?r ?from ?mid) (navigate ?r ?mid ?to) (!!unvisit ?mid)))
  (:- (same ?x ?x) ())
  (:- (adjacent ?x ?y) ((link ?x ?y)) ((link ?y ?x)))))
"""


def test_paper_like_navigation_with_recursion_and_a_door():
    """The paper's navigate annotations in SHOP2 form: no-op, adjacent move, recursion with a visited
    mark (!!internal operators), and a closed door opened by its button."""
    d = parse_domain(NAVIGATION, "nav.lisp")
    (p,) = parse_problems("""(defproblem go nav
      ((at amigo start) (link start cabinet) (link start button-space) (link button-space east)
       (door-between button-space east door1) (door-between east button-space door1)
       (button-of door1 button1 button-space) (link east bed)
       (visited start))
      ((navigate amigo start bed)))""")
    result = find_plans(d, p)
    actions = [s.call() for s in result.plans[0].actions]
    assert actions == [
        ("!move-to", "amigo", "start", "button-space"),
        ("!press-button", "amigo", "button1", "door1"),
        ("!pass-door", "amigo", "button-space", "east", "door1"),
        ("!move-to", "amigo", "east", "bed"),
    ]
    shortest = find_plans(d, p, which="shortest", max_depth=200)
    assert [s.call() for s in shortest.plans[0].actions] == actions
    assert all(validate_plan(d, p, pl.steps).ok for pl in find_plans(d, p, which="all", max_depth=200).plans)


def test_an_empty_task_list_has_the_empty_plan():
    """SHOP2: with no tasks, seek-plans succeeds at once with the empty plan."""
    d = shop_cases.domain("toy/basic-example.lisp")
    (p,) = parse_problems("(defproblem nothing basic-example ((have banjo)) ())")
    r = find_plans(d, p)
    assert len(r.plans) == 1 and r.plans[0].steps == () and r.plans[0].cost == 0.0


def test_time_limit_interrupts_a_long_proof():
    """The time limit holds inside one precondition too: an exponential axiom proof is stopped before
    the first node is done (the search itself looks at the clock only between nodes)."""
    d = parse_domain(
        """(defdomain slow (
      (:- (path ?x ?y) ((edge ?x ?y)) ((edge ?x ?z) (path ?z ?y) (never)))
      (:- (never) ((missing)))
      (:method (m) ((path n0 nowhere)) ((!a)))
      (:operator (!a) () () ())))""",
        "slow.lisp",
    )
    edges = " ".join(f"(edge n{i} n{j})" for i in range(30) for j in range(i + 1, 30))
    (p,) = parse_problems(f"(defproblem p slow ({edges}) ((m)))")
    r = find_plans(d, p, time_limit=0.3)
    assert r.limit == "time" and r.plans == () and r.stats.nodes_expanded == 0 and r.stats.inferences > 1000


GROWING = """(defdomain grow (
  (:operator (!copy-all ?to) () () ((forall (?x) ((fact ?x)) ((?to ?x)))))
  (:method (copy) ((fact ?x) (fact ?y) (never)) ((!copy-all copy))
                  () ((!copy-all copy)))))"""


def _growing(n: int):
    (p,) = parse_problems(f"(defproblem p grow ({' '.join(f'(fact f{i})' for i in range(n))}) ((copy)))")
    return parse_domain(GROWING, "grow.lisp"), p


def test_the_deadline_is_checked_while_facts_are_examined():
    """Issue 9: the deadline holds inside the work of one node, where a big state makes the time go: a
    join over 3000 facts (9 million pairs) and a forall effect over them stop before the first node is
    done, when the deadline has already passed."""
    d, p = _growing(3000)
    r = find_plans(d, p, deadline=time.perf_counter())
    assert r.limit == "time" and r.plans == () and r.stats.nodes_expanded == 0
    # without the join, the first node is the operator whose forall effect copies every fact
    d = parse_domain(GROWING.replace("((fact ?x) (fact ?y) (never)) ((!copy-all copy))", ""), "grow.lisp")
    r = find_plans(d, p, deadline=time.perf_counter())
    assert r.limit == "time" and r.stats.nodes_expanded == 1  # the method's reduction, not the operator
    assert find_plans(*_growing(50)).plans[0].steps[0].call() == ("!copy-all", "copy")


def test_the_explanation_shares_the_deadline_of_the_search():
    """A search stopped by its time limit leaves no time to explain: what would need proving is
    reported as not evaluated, instead of running past the limit to prove it."""
    d = parse_domain(DOMAIN, "feats.lisp")
    (p,) = parse_problems("(defproblem p feats ((item a) (ok a)) ((not-test)))")
    assert find_plans(d, p).explanation.tasks[0].branches[0].outcome == "precondition-failed"
    late = find_plans(d, p, deadline=time.perf_counter() - 1)
    (branch,) = late.explanation.tasks[0].branches
    assert branch.outcome == "not-evaluated" and "time limit ran out" in branch.failed_literal
    assert find_plans(d, p, explain=False).explanation is None


def test_effect_items_given_by_variables():
    """SHOP3 domains assert facts handed over whole: (:op (!!assert ?fact) :add (?fact))."""
    d = parse_domain(
        """(defdomain facts (
       (:op (!!assert ?fact) :add (?fact))
       (:op (!use ?x) :precond ((ready ?x)))
       (:method (prepare-and-use ?x) () ((!!assert (ready ?x)) (!use ?x)))))""",
        "facts.lisp",
    )
    (p,) = parse_problems("(defproblem p facts () ((prepare-and-use cup)))")
    r = find_plans(d, p)
    assert [s.call() for s in r.plans[0].steps] == [("!!assert", ("ready", "cup")), ("!use", "cup")]
