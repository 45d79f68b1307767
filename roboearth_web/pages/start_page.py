"""What the start page shows: the four kinds of knowledge (and the ontologies they build on) with their
counts, and the latest changes, among the documents a visitor may see. A fixed number of queries."""

from __future__ import annotations

from dataclasses import dataclass

from django.db.models import Count

from roboearth_web.knowledge import selectors
from roboearth_web.knowledge.models import KIND_CHOICES, Revision

# what each kind is, in the words of the paper (Di Marco et al., "A Deliberation Layer ...")
KIND_TEXT = {
    "recipe": "Action recipes: what a task is made of, in KnowRob's action classes (subActions, ordering).",
    "environment": "Semantic maps: the objects and places of an environment, and where they are.",
    "robot": "Robot descriptions (SRDL): components and the capabilities they give a robot.",
    "annotation": "HTN annotations: how abstract actions decompose into a robot's operators.",
    "ontology": "Ontologies the knowledge builds on: KnowRob, SRDL and the RoboEarth language.",
}


@dataclass(frozen=True)
class KindCount:
    kind: str
    label: str
    text: str
    count: int


def kind_counts(*, user) -> list[KindCount]:
    documents = selectors.document_list(user=user).order_by()
    counts = dict(documents.values_list("kind").annotate(n=Count("pk")).values_list("kind", "n"))
    return [KindCount(kind, label, KIND_TEXT.get(kind, ""), counts.get(kind, 0)) for kind, label in KIND_CHOICES]


def recent_changes(*, user, limit: int = 8) -> list[Revision]:
    """The latest revisions of the documents ``user`` may see, newest first."""
    visible = selectors.document_list(user=user).order_by().values("pk")
    return list(
        Revision.objects.filter(document__in=visible)
        .select_related("document", "author")
        .defer("source", "added_triples", "removed_triples")
        .order_by("-created_at", "-pk")[:limit]
    )
