"""Errors a knowledge author or a caller of the pipeline can cause, each with a message a person can
act on: what is wrong, where (document, IRI), and what to do about it."""

from __future__ import annotations

from typing import Any


class DeliberationError(Exception):
    """Base class: anything the deliberation layer refuses because of its input. ``report`` is the
    capability verdict (a ``CapabilityReport``) when it was computed before the refusal, so that a caller
    can show it first either way."""

    report: Any = None


class KnowledgeSourceError(DeliberationError):
    """A document could not be read (unknown format, malformed RDF: the message carries line/column)."""


class UnknownIdentifierError(DeliberationError):
    """A task, robot, environment or parameter IRI names nothing in the loaded knowledge."""


class MapGeometryError(DeliberationError):
    """The map's geometry cannot be read: a pose matrix entry that is not a finite number."""


class RecipeStructureError(DeliberationError):
    """A recipe's sub-actions cannot be ordered: a cycle, or an ordering constraint that names an
    action which is not a sub-action of the recipe."""


class AnnotationError(DeliberationError):
    """An HTN annotation in the plan ontology is incomplete or malformed (missing head, an operand
    that is neither a predicate nor an expression, a variable mapping without a target...)."""


class TimingError(DeliberationError):
    """Time-aware planning cannot proceed: an operator without a duration, a duration that is negative or
    not a number, a door with a button but no window (``core:staysOpenFor``), a region without a pose to
    compute a drive from. The message names the element and how to fix it."""


class ParameterError(DeliberationError):
    """Task parameters that are missing (the annotations need them, the map has no single individual
    that fits) or wrong (not of the type the recipe's restrictions require): ``problems`` has one line
    for each, all in one error, each listing the map's candidates."""

    def __init__(self, message: str, problems: tuple[str, ...] = ()) -> None:
        super().__init__(message)
        self.problems = problems or (message,)

    @classmethod
    def of(cls, problems: list[str]) -> ParameterError:
        if len(problems) == 1:
            return cls("task parameter: " + problems[0], tuple(problems))
        lines = "".join(f"\n  - {p}" for p in problems)
        return cls(f"{len(problems)} task parameter problems:{lines}", tuple(problems))


class UnannotatedActionsError(AnnotationError):
    """Recipe actions with no HTN method and no sub-actions: all of them, named in one message."""

    def __init__(self, recipe: str, actions: list[str]) -> None:
        self.recipe = recipe
        self.actions = tuple(actions)
        names = ", ".join(a.rsplit("#", 1)[-1] for a in actions)
        super().__init__(
            f"recipe {recipe}: {len(actions)} action class(es) have no HTN method (no plan:Method decomposes them "
            f"or a superclass) and no sub-actions of their own: {names}; annotate each, e.g. 'plan:decomposes "
            f"{actions[0].rsplit('#', 1)[-1]}' on a method, or a KnowRob superclass the shipped annotations decompose"
        )
