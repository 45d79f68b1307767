"""A small, safe evaluator for the Lisp expressions SHOP domains put in ``eval``, ``call``,
``assign``, ``:sort-by`` and operator costs.

SHOP substitutes variable values into the expression and hands it to Common Lisp's ``eval``.  We do
the same with a fixed table of pure functions (arithmetic, comparison, ``eq``/``equal``/``member``,
list access ...) and nothing else: an unknown function is an :class:`UnsupportedFunctionError` naming
it, never a Python ``eval``.  Lisp truth is kept: ``nil`` is the empty tuple, true is the symbol ``t``.
Expressions are compiled once into closures over an environment (a list of variable slots).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from fractions import Fraction
from typing import Any, TypeAlias

from .errors import LispEvaluationError, UnsupportedFunctionError
from .terms import DottedList, LispString, Var, format_term, make_list

T = "t"
NIL: tuple[()] = ()


class _Unbound:
    """The value of a variable slot that has no value yet (one instance: :data:`UNBOUND`)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "<unbound>"


UNBOUND: Any = _Unbound()

LispFunction: TypeAlias = Callable[..., Any]
Evaluator: TypeAlias = Callable[[Sequence[Any]], Any]  # a compiled expression: env -> value


def truthy(value: Any) -> bool:
    return value != () and value is not None and value is not False


def _b(flag: bool) -> Any:
    return T if flag else NIL


def _num(x: Any, fname: str) -> Any:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise LispEvaluationError(f"{fname}: {format_term(x) if not isinstance(x, Var) else x} is not a number")
    return x


def _arith(fname: str, op: Callable[[Any, Any], Any], unit: int) -> LispFunction:
    def f(*given: Any) -> Any:
        args = [_num(a, fname) for a in given]
        if not args:
            return unit
        acc = args[0]
        if len(args) == 1 and fname == "-":
            return -acc
        if len(args) == 1 and fname == "/":
            return _div(1, acc)
        for a in args[1:]:
            acc = op(acc, a)
        return acc

    return f


def _div(a: Any, b: Any) -> Any:
    if b == 0:
        raise LispEvaluationError("/: division by zero")
    if isinstance(a, int) and isinstance(b, int):
        q = Fraction(a, b)
        return int(q) if q.denominator == 1 else float(q)
    return a / b


def _compare(fname: str, op: Callable[[Any, Any], bool]) -> LispFunction:
    def f(*given: Any) -> Any:
        args = [_num(a, fname) for a in given]
        return _b(all(op(x, y) for x, y in zip(args, args[1:])))

    return f


def _eql(a: Any, b: Any) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return type(a) is type(b) and a == b
    if isinstance(a, tuple) and isinstance(b, tuple):
        return a == () and b == ()  # only nil is eq to nil; other lists are distinct conses
    return type(a) is type(b) and a == b


def _equal(a: object, b: object) -> bool:
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return type(a) is type(b) and a == b
    return a == b


def _as_list(x: Any, fname: str) -> tuple[Any, ...]:
    if isinstance(x, tuple):
        return x
    raise LispEvaluationError(f"{fname}: {format_term(x)} is not a list")


def _member(item: Any, lst: Any, *keys: Any) -> Any:
    test: Callable[[Any, Any], bool] = _eql
    if keys:
        if len(keys) == 2 and keys[0] == ":test":
            fn = keys[1]
            test = (lambda a, b: truthy(fn(a, b))) if callable(fn) else _eql
        else:
            raise LispEvaluationError("member: only the :test keyword is supported")
    lst = _as_list(lst, "member")
    for i, x in enumerate(lst):
        if test(item, x):
            return lst[i:]
    return NIL


def _cons(a: Any, b: Any) -> Any:
    return make_list((a,), b)


def _car(x: Any) -> Any:
    if x == ():
        return NIL
    if isinstance(x, tuple):
        return x[0]
    if isinstance(x, DottedList):
        return x.items[0]
    raise LispEvaluationError(f"car: {format_term(x)} is not a list")


def _cdr(x: Any) -> Any:
    if x == ():
        return NIL
    if isinstance(x, tuple):
        return x[1:]
    if isinstance(x, DottedList):
        return x.items[1:] if len(x.items) > 1 else x.tail
    raise LispEvaluationError(f"cdr: {format_term(x)} is not a list")


def _nth(n: Any, lst: Any) -> Any:
    lst = _as_list(lst, "nth")
    return lst[n] if 0 <= n < len(lst) else NIL


def _error(*args: Any) -> Any:
    raise LispEvaluationError(
        "domain called (error ...): " + " ".join(str(a) if isinstance(a, LispString) else format_term(a) for a in args)
    )


def _rem(a: Any, b: Any) -> Any:
    if b == 0:
        raise LispEvaluationError("rem: division by zero")
    r = math.fmod(a, b)
    return int(r) if isinstance(a, int) and isinstance(b, int) else r


# an integer power with more bits than this is refused: (expt 10 (expt 10 9)) would take Python
# minutes and gigabytes, and no planning domain needs such a number
_MAX_EXPT_BITS = 100_000


def _expt(a: Any, b: Any) -> Any:
    if isinstance(a, int) and isinstance(b, int) and b > 0 and abs(a) > 1 and b * abs(a).bit_length() > _MAX_EXPT_BITS:
        raise LispEvaluationError(f"expt: ({a} ^ {b}) has more than {_MAX_EXPT_BITS} bits")
    result = a**b
    if isinstance(result, complex):
        raise LispEvaluationError(f"expt: ({a} ^ {b}) is a complex number")
    return result


def _round_half_even(x: float) -> int:
    return round(x)


FUNCTIONS: dict[str, LispFunction] = {
    "+": _arith("+", lambda a, b: a + b, 0),
    "-": _arith("-", lambda a, b: a - b, 0),
    "*": _arith("*", lambda a, b: a * b, 1),
    "/": _arith("/", _div, 1),
    "=": _compare("=", lambda a, b: a == b),
    "/=": _compare("/=", lambda a, b: a != b),
    "<": _compare("<", lambda a, b: a < b),
    ">": _compare(">", lambda a, b: a > b),
    "<=": _compare("<=", lambda a, b: a <= b),
    ">=": _compare(">=", lambda a, b: a >= b),
    "1+": lambda x: _num(x, "1+") + 1,
    "1-": lambda x: _num(x, "1-") - 1,
    "max": lambda *a: max(_num(x, "max") for x in a),
    "min": lambda *a: min(_num(x, "min") for x in a),
    "abs": lambda x: abs(_num(x, "abs")),
    "mod": lambda a, b: _num(a, "mod") % _num(b, "mod"),
    "rem": lambda a, b: _rem(_num(a, "rem"), _num(b, "rem")),
    "floor": lambda a, b=1: math.floor(_div(_num(a, "floor"), b)),
    "ceiling": lambda a, b=1: math.ceil(_div(_num(a, "ceiling"), b)),
    "truncate": lambda a, b=1: math.trunc(_div(_num(a, "truncate"), b)),
    "round": lambda a, b=1: _round_half_even(_div(_num(a, "round"), b)),
    "sqrt": lambda x: math.sqrt(_num(x, "sqrt")),
    "expt": lambda a, b: _expt(_num(a, "expt"), _num(b, "expt")),
    "float": lambda x, *_: float(_num(x, "float")),
    "zerop": lambda x: _b(_num(x, "zerop") == 0),
    "plusp": lambda x: _b(_num(x, "plusp") > 0),
    "minusp": lambda x: _b(_num(x, "minusp") < 0),
    "evenp": lambda x: _b(_num(x, "evenp") % 2 == 0),
    "oddp": lambda x: _b(_num(x, "oddp") % 2 == 1),
    "numberp": lambda x: _b(isinstance(x, (int, float)) and not isinstance(x, bool)),
    "integerp": lambda x: _b(isinstance(x, int) and not isinstance(x, bool)),
    "floatp": lambda x: _b(isinstance(x, float)),
    "symbolp": lambda x: _b(x == () or (isinstance(x, str) and not isinstance(x, LispString))),
    "stringp": lambda x: _b(isinstance(x, LispString)),
    "listp": lambda x: _b(isinstance(x, (tuple, DottedList))),
    "consp": lambda x: _b((isinstance(x, tuple) and x != ()) or isinstance(x, DottedList)),
    "atom": lambda x: _b(not ((isinstance(x, tuple) and x != ()) or isinstance(x, DottedList))),
    "null": lambda x: _b(x == ()),
    "not": lambda x: _b(x == ()),
    "eq": lambda a, b: _b(_eql(a, b)),
    "eql": lambda a, b: _b(_eql(a, b)),
    "equal": lambda a, b: _b(_equal(a, b)),
    "equalp": lambda a, b: _b(a == b),
    "member": _member,
    "length": lambda x: len(_as_list(x, "length")),
    "list-length": lambda x: len(_as_list(x, "list-length")),
    "list": lambda *a: tuple(a),
    "cons": _cons,
    "car": _car,
    "first": _car,
    "cdr": _cdr,
    "rest": _cdr,
    "second": lambda x: _nth(1, x),
    "third": lambda x: _nth(2, x),
    "nth": _nth,
    "append": lambda *lists: tuple(y for x in lists for y in _as_list(x, "append")),
    "reverse": lambda x: tuple(reversed(_as_list(x, "reverse"))),
    "identity": lambda x: x,
    "variablep": lambda x: _b(isinstance(x, Var)),
    "error": _error,
}


_DIRECTIVE = re.compile(r"~(?:[0-9,]*)([aAsSdD%&~])")


def format_message(control: str, values: Sequence[Any]) -> str:
    """Common Lisp's ``format`` for the directives messages use: ``~a ~s ~d`` take the next value,
    ``~% ~&`` are line breaks, ``~~`` is a tilde; values left over are appended."""
    rest = list(values)

    def one(m: re.Match[str]) -> str:
        d = m.group(1).lower()
        if d in "%&":
            return "\n"
        if d == "~":
            return "~"
        if not rest:
            return m.group(0)
        v = rest.pop(0)
        if d == "s" and isinstance(v, LispString):
            return '"' + str(v) + '"'
        return str(v) if isinstance(v, LispString) else format_term(v)

    text = _DIRECTIVE.sub(one, control)
    return text + "".join(" " + (str(v) if isinstance(v, LispString) else format_term(v)) for v in rest)


class LispCompiler:
    """Compiles expressions whose variables live in slots given by ``slot_of(var) -> int``."""

    def __init__(self, slot_of: Callable[[Var], int], where: str = "") -> None:
        self.slot_of = slot_of
        self.where = where

    def unsupported(self, name: object) -> UnsupportedFunctionError:
        return UnsupportedFunctionError(
            f"Lisp function {name!r} is not in the planner's safe set{self.where}; supported: "
            + ", ".join(sorted(FUNCTIONS))
            + " (plus quote, function, if, and, or, when, unless)"
        )

    def compile(self, form: Any) -> Evaluator:
        """``fn(env) -> value`` that evaluates ``form`` as SHOP would after substitution."""
        if isinstance(form, Var):
            slot = self.slot_of(form)

            name = form.name

            def var(env: Sequence[Any]) -> Any:
                value = env[slot]
                if value is UNBOUND:
                    raise LispEvaluationError(
                        f"the variable {name} has no value when the expression is evaluated{self.where}"
                    )
                return eval_value(value)

            return var
        if isinstance(form, (LispString, int, float)) or form == T or (isinstance(form, str) and form.startswith(":")):
            return _constant(form)
        if isinstance(form, str):
            sym = form

            def unbound(_env: Sequence[Any]) -> Any:
                raise LispEvaluationError(
                    f"the Lisp variable {sym} is unbound{self.where}: quote symbols that are data, e.g. '{sym}"
                )

            return unbound
        if isinstance(form, DottedList):
            raise LispEvaluationError(f"cannot evaluate the dotted list {form!r}{self.where}")
        if not form:
            return _constant(NIL)
        head, args = form[0], form[1:]
        if head == "quote":
            return self.template(args[0])
        if head == "function":
            name = args[0]
            if name not in FUNCTIONS:
                raise self.unsupported(name)
            return _constant(FUNCTIONS[name])
        if head == "if":
            test = self.compile(args[0])
            then = self.compile(args[1]) if len(args) > 1 else _constant(NIL)
            other = self.compile(args[2]) if len(args) > 2 else _constant(NIL)
            return lambda env: then(env) if truthy(test(env)) else other(env)
        if head in ("and", "or", "when", "unless"):
            parts = [self.compile(a) for a in args]
            if head == "and":

                def land(env: Sequence[Any]) -> Any:
                    value: Any = T
                    for p in parts:
                        value = p(env)
                        if not truthy(value):
                            return NIL
                    return value

                return land
            if head == "or":

                def lor(env: Sequence[Any]) -> Any:
                    for p in parts:
                        value = p(env)
                        if truthy(value):
                            return value
                    return NIL

                return lor
            test, body = parts[0], parts[1:]
            want = head == "when"

            def guarded(env: Sequence[Any]) -> Any:
                if truthy(test(env)) == want:
                    value: Any = NIL
                    for p in body:
                        value = p(env)
                    return value
                return NIL

            return guarded
        if head in ("call", "funcall") and args:
            # SHOP3's (call f args...) is a macro for (funcall #'f args...): f is a function name,
            # written bare, quoted or as #'f
            fn_name = args[0]
            if isinstance(fn_name, tuple) and len(fn_name) == 2 and fn_name[0] in ("function", "quote"):
                fn_name = fn_name[1]
            if isinstance(fn_name, str) and not isinstance(fn_name, LispString):
                return self.compile((fn_name, *args[1:]))
        if not isinstance(head, str):
            raise LispEvaluationError(
                f"cannot call {format_term(head) if not isinstance(head, Var) else head}"
                f"{self.where}: the head of a call must be a function name"
            )
        if head not in FUNCTIONS:
            raise self.unsupported(head)
        fn = FUNCTIONS[head]
        arguments = [self.compile(a) for a in args]
        fname = head

        def call(env: Sequence[Any]) -> Any:
            values = [p(env) for p in arguments]
            try:
                return fn(*values)
            except TypeError as exc:
                raise LispEvaluationError(f"{fname}: wrong arguments ({exc}){self.where}") from None
            except (ArithmeticError, ValueError) as exc:
                # (mod 1 0), (sqrt -1), (max), (expt 0 -1): a domain error, never a traceback
                call_text = "(" + " ".join([fname, *(format_term(a) for a in values)]) + ")"
                raise LispEvaluationError(f"{head}: cannot evaluate {call_text}: {exc}{self.where}") from None

        return call

    def template(self, term: Any) -> Evaluator:
        """``fn(env) -> term`` with variables replaced by their values (unbound ones stay Vars)."""
        if isinstance(term, Var):
            slot = self.slot_of(term)

            def value_of(env: Sequence[Any]) -> Any:
                value = env[slot]
                return term if value is UNBOUND else value

            return value_of
        if isinstance(term, tuple):
            if not any_var(term):
                return _constant(strip(term))
            parts = [self.template(t) for t in term]
            return lambda env: tuple(p(env) for p in parts)
        if isinstance(term, DottedList):
            items = [self.template(t) for t in term.items]
            tail = self.template(term.tail)
            return lambda env: make_list(tuple(p(env) for p in items), tail(env))
        return _constant(term)


def _constant(value: Any) -> Evaluator:
    return lambda _env: value


def any_var(term: Any) -> bool:
    if isinstance(term, Var):
        return True
    if isinstance(term, tuple):
        return any(any_var(t) for t in term)
    if isinstance(term, DottedList):
        return any(any_var(t) for t in term.items) or any_var(term.tail)
    return False


def strip(term: Any) -> Any:
    """A reader list (with positions) as a plain tuple, recursively."""
    if isinstance(term, tuple):
        return tuple(strip(t) for t in term)
    if isinstance(term, DottedList):
        return DottedList(tuple(strip(t) for t in term.items), strip(term.tail))
    return term


def _no_variables(var: Var) -> int:
    raise LispEvaluationError(f"the variable {var.name} has no value when the expression is evaluated")


def eval_value(value: Any) -> Any:
    """Evaluate a substituted value as Lisp would: numbers and strings are themselves, keywords and
    ``t`` too, ``nil`` is nil; any other symbol is an unbound Lisp variable; a list is a call."""
    if isinstance(value, (int, float, LispString)) or value == ():
        return value
    if isinstance(value, str):
        if value == T or value.startswith(":"):
            return value
        raise LispEvaluationError(
            f"the Lisp variable {value} is unbound: a variable's value is "
            f"evaluated as Lisp, so quote it ('?var) when it is a symbol"
        )
    if isinstance(value, Var):
        raise LispEvaluationError(f"the variable {value.name} has no value when the expression is evaluated")
    if isinstance(value, tuple):
        return LispCompiler(_no_variables).compile(value)([])
    raise LispEvaluationError(f"cannot evaluate {value!r}")
