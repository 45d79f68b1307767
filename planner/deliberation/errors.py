"""Errors a knowledge author or a caller of the pipeline can cause, each with a message a person can
act on: what is wrong, where (document, IRI), and what to do about it."""

from __future__ import annotations


class DeliberationError(Exception):
    """Base class: anything the deliberation layer refuses because of its input."""


class KnowledgeSourceError(DeliberationError):
    """A document could not be read (unknown format, malformed RDF: the message carries line/column)."""


class UnknownIdentifierError(DeliberationError):
    """A task, robot, environment or parameter IRI names nothing in the loaded knowledge."""


class RecipeStructureError(DeliberationError):
    """A recipe's sub-actions cannot be ordered: a cycle, or an ordering constraint that names an
    action which is not a sub-action of the recipe."""


class AnnotationError(DeliberationError):
    """An HTN annotation in the plan ontology is incomplete or malformed (missing head, an operand
    that is neither a predicate nor an expression, a variable mapping without a target...)."""


class ParameterError(DeliberationError):
    """A task parameter the annotations need is not given and cannot be inferred from the map."""
