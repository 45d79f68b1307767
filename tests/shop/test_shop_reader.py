"""The reader and loader: SHOP files as they are found in the wild (SHOP2 manual, section 3:
"Domain and problem definitions"), and the errors a domain author gets for malformed input."""

import pytest
import shop_cases

from planner.shop import ShopSyntaxError, find_plans, parse_domain, parse_plan, parse_problems
from planner.shop.model import TaskAtom, TaskList
from planner.shop.sexpr import DottedList, read_all
from planner.shop.terms import Var, format_term


def test_symbols_are_case_insensitive_numbers_stay_numbers_and_nil_is_the_empty_list():
    """Lisp reader rules SHOP relies on: symbols fold to one case, nil == ()."""
    (form,) = read_all('(On-Table B1 ?X 3 -2 .1 15.0 1/2 nil () |MixedCase| "A string")')
    assert form[:3] == ("on-table", "b1", Var("?x"))
    assert form[3:8] == (3, -2, 0.1, 15.0, 0.5)
    assert form[8] == () and form[9] == ()
    assert form[10] == "MixedCase"
    assert form[11] == "A string" and type(form[11]).__name__ == "LispString"


def test_comments_quotes_and_dotted_lists():
    """; line comments, nested #| |# block comments, 'quote, #'function, (a . ?rest) patterns."""
    forms = read_all("""
        ; a comment
        #| outer #| nested |# still comment |#
        '(a b) #'< (?g . ?rest) (a . (b c))
    """)
    assert forms[0] == ("quote", ("a", "b"))
    assert forms[1] == ("function", "<")
    assert forms[2] == DottedList((Var("?g"),), Var("?rest"))
    assert forms[3] == ("a", "b", "c")


@pytest.mark.parametrize(
    "text, line, column, fragment",
    [
        ("(defdomain d (\n  (:operator (!a) () () ())", 1, 14, "never closed"),
        ("(a b))", 1, 6, "unbalanced ')'"),
        ("(a\n  #| never closed", 2, 3, "unterminated #|"),
        ("(a . b c)", 1, 4, "exactly one form"),
    ],
)
def test_malformed_input_reports_file_line_and_column(text, line, column, fragment):
    """Reader errors point at the innermost unclosed list / the stray character."""
    with pytest.raises(ShopSyntaxError) as err:
        read_all(text, "broken.lisp")
    e = err.value
    assert (e.source, e.line, e.column) == ("broken.lisp", line, column)
    assert fragment in e.message
    assert str(e).startswith(f"broken.lisp:{line}:{column}: ")


def test_defdomain_inside_defun_and_let_is_found():
    """block2.lisp wraps (defdomain (blocks-normal :redefine-ok t) ...) in defun + let."""
    d = shop_cases.domain("blocks/block2.lisp")
    assert d.name == "blocks-normal"
    assert [o.name for o in d.operators] == ["!pickup", "!putdown", "!stack", "!unstack", "!!assert", "!!remove"]
    assert len(d.methods) == 12 and len(d.axioms) == 4


def test_shop1_style_operators_without_precondition():
    """SHOP3 still accepts (:operator head delete add [cost]); logistics and blocks use it."""
    d = shop_cases.domain("logistic/logistic.lisp")
    load = d.operator("!load-truck")
    assert load.precondition == ()
    assert load.delete == (
        ("obj-at", Var("?obj"), Var("?loc")),
        (":protection", ("truck-at", Var("?truck"), Var("?loc"))),
    )
    assert d.operator("!add-protection").cost == 0
    assert shop_cases.domain("blocks/block2.lisp").operator("!!assert").add == Var("?g")


def test_method_branch_names_and_if_then_else_branches():
    """SHOP2 manual 4.3: (:method head [name1] pre1 tail1 [name2] pre2 tail2 ...)."""
    d = shop_cases.domain("logistic/logistic.lisp")
    (m,) = d.methods_for("in-city-delivery")
    assert [b.name for b in m.branches] == ["package-already-there", "truck-across-town"]
    assert m.branches[0].tasks == TaskList(True, ())
    tasks = m.branches[1].tasks
    assert tasks.ordered
    assert tasks.items[1] == TaskAtom("!load-truck", (Var("?obj"), Var("?truck"), Var("?loc-from")), True)
    unnamed = shop_cases.domain("toy/basic-example.lisp").methods_for("swap")[0]
    assert [b.name for b in unnamed.branches] == [None, None]


def test_axioms_with_named_branches():
    """SHOP2 manual 4.4: (:- head [name1] tail1 [name2] tail2 ...)."""
    d = shop_cases.domain("features/axiom-else-bug.lisp")
    (ax,) = d.axioms_for("check-constraint")
    assert [b.name for b in ax.branches] == ["arg1-unbound", "arg2-unbound", "tested"]
    (same,) = shop_cases.domain("logistic/logistic.lisp").axioms_for("same")
    assert same.head == ("same", Var("?x"), Var("?x")) and same.branches[0].precondition == ()


def test_defproblem_shop2_and_shop3_forms_and_make_problem():
    """defproblem with and without a domain name; make-problem with quoted arguments."""
    logistics = shop_cases.problems("logistic/Log_ran_problems_15.lisp")
    assert list(logistics)[:2] == ["log-ran-15-1", "log-ran-15-2"] and len(logistics) == 10
    p = logistics["log-ran-15-1"]
    assert p.domain_name == "logistics" and ("airplane", "plane1") in p.state
    assert p.tasks.ordered is False and len(p.tasks.items) == 15
    no_domain = shop_cases.problems("features/apply-operator-bug.lisp")["this-plan-should-fail"]
    assert no_domain.domain_name is None and no_domain.tasks.items[0].name == "should-fail"
    made = shop_cases.problems("blocks/problem100.lisp")["bw_ran_100_1"]
    assert made.domain_name == "blocks-normal" and ("arm-empty",) in made.state
    assert made.tasks.items[0].name == "achieve-goals"
    bare = shop_cases.problems("toy/ordering-example.lisp")["p1"]  # a bare task, not a list of tasks
    assert bare.tasks == TaskList(True, (TaskAtom("a-and-b", ("smurf",)),))


def test_no_defdomain_is_a_clear_error():
    """Shape errors name the form and what a correct one looks like."""
    with pytest.raises(ShopSyntaxError, match="no \\(defdomain"):
        parse_domain("(in-package :shop-user) (defun f () nil)", "empty.lisp")
    with pytest.raises(ShopSyntaxError, match="unsupported domain item ':pddl-action'"):
        parse_domain("(defdomain d ((:pddl-action (a) () ())))", "d.lisp")
    with pytest.raises(ShopSyntaxError, match="must start with '!'"):
        parse_domain("(defdomain d ((:operator (move) () () ())))", "d.lisp")
    with pytest.raises(ShopSyntaxError, match="3 or 4 arguments"):
        parse_problems("(defproblem p)", "p.lisp")


def test_parse_plan_reads_shop_output_forms():
    """A plan as SHOP prints it, our CLI's one call per line, and SHOP3's result records."""
    a = parse_plan("((!drop banjo) 1.0 (!pickup kiwi) 2.5)")
    b = parse_plan("(!drop banjo) 1.0\n(!pickup kiwi) 2.5\n")
    assert a == b and a.cost == 3.5 and a.steps[1].args == ("kiwi",)
    first_of_many = parse_plan("(((!DROP BANJO) 1.0 (!PICKUP KIWI) 2.5) ((!other) 1.0))")
    assert first_of_many == a
    pairs = parse_plan("(((!drop banjo) 1.0) ((!pickup kiwi) 2.5))")
    assert pairs == a
    ref = parse_plan((shop_cases.BENCH / "expected/logistic/log-ran-15-1.plan.sexp").read_text())
    assert len(ref.steps) == 124 and ref.steps[10].args == (("truck-at", "truck6-1", "loc6-3"),)
    with pytest.raises(ShopSyntaxError):
        parse_plan("((drop banjo))")


def test_shop3_keyword_operators():
    """SHOP3's (:op head :precond P :delete D :add A :cost C), every keyword optional."""
    d = parse_domain(
        """(defdomain sar (
       (:op (!move-to ?agent ?location ?destination)
        :add ((in ?agent ?destination))
        :delete ((in ?agent ?location))
        :precond (in ?agent ?location))
       (:op (!!assert ?fact) :add (?fact))
       (:op (!rest) :cost 0.5)))""",
        "sar.lisp",
    )
    move = d.operator("!move-to")
    assert move.precondition == ("in", Var("?agent"), Var("?location"))
    assert move.delete == (("in", Var("?agent"), Var("?location")),) and move.cost == 1.0
    assert d.operator("!!assert").add == (Var("?fact"),) and d.operator("!rest").cost == 0.5
    with pytest.raises(ShopSyntaxError, match="unknown keyword ':effect'"):
        parse_domain("(defdomain x ((:op (!a) :effect ())))", "x.lisp")


def test_nesting_thousands_deep_is_a_located_error_not_a_crash():
    """Issue 9: a domain nested 2,000 parentheses deep exhausted Python's stack (a RecursionError).
    The reader keeps no Python stack per level and refuses forms nested deeper than its limit, at the
    parenthesis that goes too deep; domains, problems and plan files alike."""
    head = "(defdomain d ((:method (m) () "  # three lists open
    deep = head + "(" * 2000 + ")" * 2000 + ")))"
    with pytest.raises(ShopSyntaxError, match="nested more than 128 levels") as err:
        parse_domain(deep, "deep.lisp")
    # the 126th '(' of the run opens the 129th level
    assert (err.value.source, err.value.line, err.value.column) == ("deep.lisp", 1, len(head) + 126)
    with pytest.raises(ShopSyntaxError, match="nested more than"):
        parse_problems("(defproblem p d () (" + "'" * 5000 + "x))", "p.lisp")
    with pytest.raises(ShopSyntaxError, match="nested more than") as err:
        parse_plan("\n" + "(" * 3000 + "(!a)" + ")" * 3000, "plan.lisp")
    assert err.value.line == 2
    # within the limit, deep nesting reads and plans (SHOP's own files nest about ten levels)
    nested = "(" * 100 + "x" + ")" * 100
    d = parse_domain("(defdomain d ((:operator (!keep ?v) ((box ?v)) () ()) (:method (m) ((box ?v)) ((!keep ?v)))))")
    (p,) = parse_problems(f"(defproblem p d ((box {nested})) ((m)))")
    (step,) = find_plans(d, p).plans[0].steps
    assert format_term(step.args[0]) == nested
