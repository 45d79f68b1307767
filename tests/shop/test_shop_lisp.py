"""The safe Lisp subset for eval/call/assign/costs (SHOP2 manual, "eval" and "call" expressions):
what SHOP would compute after substituting variable values, and nothing outside the fixed set."""

import pytest

from planner.shop import LispEvaluationError, UnsupportedFunctionError
from planner.shop.lisp import UNBOUND, LispCompiler
from planner.shop.sexpr import read_one
from planner.shop.terms import Var

SLOTS = {Var("?x"): 0, Var("?y"): 1, Var("?l"): 2}


def ev(text, x=UNBOUND, y=UNBOUND, lst=UNBOUND):
    fn = LispCompiler(lambda v: SLOTS[v], " in test").compile(read_one(text))
    return fn([x, y, lst])


@pytest.mark.parametrize(
    "text, expected",
    [
        ("(+ 1 2 3)", 6),
        ("(- 5)", -5),
        ("(* .1 200)", 20.0),
        ("(/ 6 3)", 2),
        ("(/ 1 4)", 0.25),
        ("(1+ ?x)", 4),
        ("(max ?x 7 -1)", 7),
        ("(abs -2)", 2),
        ("(< 1 2 3)", "t"),
        ("(>= 1 2)", ()),
        ("(eq 'a 'a)", "t"),
        ("(eq '?y 'b)", "t"),
        ("(not (eq '?y 'c))", "t"),
        ("(equal '(a b) '(a b))", "t"),
        ("(member 'b '(a b c))", ("b", "c")),
        ("(length '?l)", 3),
        ("(if (> ?x 2) 'big 'small)", "big"),
        ("(and t (= ?x 3))", "t"),
        ("(or nil 5)", 5),
        ("(cons 'a '(b))", ("a", "b")),
        ("(car '?l)", 1),
        ("(variablep '?x)", ()),
        ("(list ?x '?y)", (3, "b")),
    ],
)
def test_safe_functions(text, expected):
    """SHOP2 manual, eval/call: arithmetic, comparison, eq/equal/member/length, quoted symbols."""
    assert ev(text, x=3, y="b", lst=(1, 2, 3)) == expected


def test_quoted_unbound_variable_is_a_variable():
    """apply-operator-bug.lisp's check: (variablep '?x) is true while ?x has no value."""
    assert ev("(variablep '?x)") == "t"


def test_unquoted_symbol_value_is_an_unbound_lisp_variable():
    """sort-example p4: a symbol value reaching Lisp unquoted is SHOP3's 'variable ... is unbound'."""
    with pytest.raises(LispEvaluationError, match="preferred is unbound"):
        ev("(cons ?y ?x)", x=1, y="preferred")


@pytest.mark.parametrize(
    "text, name",
    [('(run-program "ls")', "run-program"), ("(funcall #'eval 1)", "eval"), ("(sort '(3 1) #'my-less)", "sort")],
)
def test_anything_else_is_refused_by_name(text, name):
    """Issue 3: any function outside the safe set is a clear error naming it, never a Python eval."""
    with pytest.raises(UnsupportedFunctionError, match=f"'{name}'"):
        ev(text)


def test_type_errors_are_reported_not_crashes():
    """A wrong argument is a LispEvaluationError a domain author can read."""
    with pytest.raises(LispEvaluationError, match="not a number"):
        ev("(+ 'a 1)")
    with pytest.raises(LispEvaluationError, match="division by zero"):
        ev("(/ 1 0)")
