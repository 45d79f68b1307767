"""The deliberation layer of the paper (Fig. 3): OWL knowledge (recipe, semantic map, SRDL, HTN
annotations) -> capability check -> initial state -> SHOP2 domain and problem -> plans (the shortest
wins) -> a CRAM plan. Pure Python; the site and ``python -m planner instantiate`` call `instantiate`."""

from .errors import (
    AnnotationError,
    DeliberationError,
    KnowledgeSourceError,
    ParameterError,
    RecipeStructureError,
    UnknownIdentifierError,
)
from .pipeline import Deliberation, InstantiationResult, PlanSummary, as_sources, instantiate
from .sources import Source, sources_from_paths

__all__ = [
    "instantiate",
    "Deliberation",
    "InstantiationResult",
    "PlanSummary",
    "Source",
    "as_sources",
    "sources_from_paths",
    "DeliberationError",
    "KnowledgeSourceError",
    "UnknownIdentifierError",
    "RecipeStructureError",
    "AnnotationError",
    "ParameterError",
]
