"""Errors a domain author can cause, each with the place it happened (file, line, column) and a
message that says what to do: the planner reads hand-written Lisp, so a bare traceback is useless."""

from __future__ import annotations

from types import TracebackType


class ShopError(Exception):
    """Base class for every problem in a SHOP domain, problem or plan that a person can fix."""

    def __init__(
        self, message: str, *, source: str | None = None, line: int | None = None, column: int | None = None
    ) -> None:
        self.message = message
        self.source = source
        self.line = line
        self.column = column
        super().__init__(self.__str__())

    def where(self) -> str:
        parts = [self.source or "<input>"]
        if self.line is not None:
            parts.append(str(self.line))
            if self.column is not None:
                parts.append(str(self.column))
        return ":".join(parts)

    def __str__(self) -> str:
        if self.source is None and self.line is None:
            return self.message
        return f"{self.where()}: {self.message}"

    def to_dict(self) -> dict[str, str | int | None]:
        return {
            "error": type(self).__name__,
            "message": self.message,
            "source": self.source,
            "line": self.line,
            "column": self.column,
        }


class ShopSyntaxError(ShopError):
    """The text is not a well-formed s-expression, or a form has the wrong shape."""


class UnknownTaskError(ShopError):
    """A task names neither an operator (``!name``) nor a method of the domain."""


class UnboundVariableError(ShopError):
    """A variable is used where it must have a value (an effect, an ``eval``) but has none."""


class UnsupportedFunctionError(ShopError):
    """``eval``/``call``/``assign`` names a Lisp function outside the safe set the planner knows."""


class LispEvaluationError(ShopError):
    """A safe Lisp expression failed when evaluated (e.g. an unquoted symbol, a type error)."""


class located:
    """Context manager: errors raised inside get this file and line unless they already have one
    (compiled clauses know their text, not where it came from)."""

    def __init__(self, source: str | None, line: int | None) -> None:
        self.source, self.line = source, line

    def __enter__(self) -> located:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if isinstance(exc, ShopError):
            if exc.source is None:
                exc.source = self.source
            if exc.line is None:
                exc.line = self.line
