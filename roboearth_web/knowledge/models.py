"""The knowledge base's data: versioned OWL documents and what people say about them.

A Document is a stable name (slug) for a line of immutable Revisions; the current revision is
what the site and the planner read by default, and a plan always names the revisions it used.
Models hold data and integrity rules only; every write goes through ``services.py``.
"""

from __future__ import annotations

from django.conf import settings
from django.db import models
from django.urls import reverse

from planner.owl.formats import FORMATS

KIND_CHOICES = [
    ("recipe", "Action recipe"),
    ("environment", "Environment (semantic map)"),
    ("robot", "Robot (SRDL)"),
    ("annotation", "HTN annotations"),
    ("ontology", "Ontology"),
]
KINDS = tuple(k for k, _ in KIND_CHOICES)
FORMAT_CHOICES = [(f.name, f.label) for f in FORMATS]
ENTITY_KIND_CHOICES = [("class", "Class"), ("individual", "Individual"), ("property", "Property")]
ROLE_CHOICES = [("owner", "Owner"), ("editor", "Editor"), ("viewer", "Viewer")]
ROLES = tuple(r for r, _ in ROLE_CHOICES)
THREAD_STATUS_CHOICES = [("open", "Open"), ("closed", "Closed")]
IRI_LENGTH = 2000


class ImmutableRevisionError(Exception):
    """A revision was about to be changed after it was stored; make a new revision instead."""


class Document(models.Model):
    slug = models.SlugField(max_length=120, unique=True)
    kind = models.CharField(max_length=20, choices=KIND_CHOICES, db_index=True)
    title = models.CharField(max_length=300)
    description = models.TextField(blank=True, default="")
    owner = models.ForeignKey(settings.AUTH_USER_MODEL, on_delete=models.PROTECT, related_name="owned_documents")
    ontology_iri = models.CharField(max_length=IRI_LENGTH, blank=True, default="", db_index=True)
    # The last path segment of ontology_iri, lower-cased ("knowrob.owl"): imports written as
    # package:// or file:// paths resolve by it.
    file_name = models.CharField(max_length=255, blank=True, default="", db_index=True)
    is_public = models.BooleanField(default=True)
    # Archived: hidden from lists and planning choices, kept with every revision, still readable by URL.
    archived_at = models.DateTimeField(null=True, blank=True, db_index=True)
    current_revision = models.ForeignKey("Revision", null=True, blank=True, on_delete=models.SET_NULL, related_name="+")
    created_at = models.DateTimeField(auto_now_add=True)
    updated_at = models.DateTimeField(auto_now=True)

    class Meta:
        ordering = ["title", "slug"]

    def __str__(self) -> str:
        return f"{self.title} ({self.slug})"

    def get_absolute_url(self) -> str:
        return reverse("pages:document-detail", args=[self.slug])


class Revision(models.Model):
    """One immutable state of a document: the source exactly as uploaded, and what it changed."""

    document = models.ForeignKey(Document, on_delete=models.CASCADE, related_name="revisions")
    number = models.PositiveIntegerField()
    parent = models.ForeignKey("self", null=True, blank=True, on_delete=models.CASCADE, related_name="children")
    author = models.ForeignKey(
        settings.AUTH_USER_MODEL, null=True, blank=True, on_delete=models.SET_NULL, related_name="revisions"
    )
    message = models.CharField(max_length=500, blank=True, default="")
    created_at = models.DateTimeField(auto_now_add=True)
    source = models.TextField()
    # The encoding the uploaded bytes were in; source.encode(source_encoding) gives them back.
    source_encoding = models.CharField(max_length=40, default="utf-8")
    format = models.CharField(max_length=10, choices=FORMAT_CHOICES)
    sha256 = models.CharField(max_length=64, db_index=True)
    triple_count = models.PositiveIntegerField()
    added_count = models.PositiveIntegerField(default=0)
    removed_count = models.PositiveIntegerField(default=0)
    added_triples = models.TextField(blank=True, default="")  # N-Triples
    removed_triples = models.TextField(blank=True, default="")  # N-Triples

    class Meta:
        ordering = ["document_id", "-number"]
        constraints = [models.UniqueConstraint(fields=["document", "number"], name="revision_number_unique")]

    def __str__(self) -> str:
        return f"{self.document.slug}@{self.number}"

    def save(self, *args, **kwargs):
        if not self._state.adding:
            raise ImmutableRevisionError(
                f"revision {self.document_id}@{self.number} is immutable; create a new revision instead"
            )
        super().save(*args, **kwargs)

    @property
    def source_bytes(self) -> bytes:
        return self.source.encode(self.source_encoding)


class DefinedEntity(models.Model):
    """A class, individual or property a revision defines: what search finds documents by."""

    document = models.ForeignKey(Document, on_delete=models.CASCADE, related_name="entities")
    revision = models.ForeignKey(Revision, on_delete=models.CASCADE, related_name="entities")
    iri = models.CharField(max_length=IRI_LENGTH, db_index=True)
    entity_kind = models.CharField(max_length=12, choices=ENTITY_KIND_CHOICES)
    label = models.CharField(max_length=500, blank=True, default="")

    class Meta:
        ordering = ["entity_kind", "iri"]
        indexes = [models.Index(fields=["revision", "entity_kind"])]

    def __str__(self) -> str:
        return self.iri


class OntologyImport(models.Model):
    """An owl:imports of a revision and the document it resolved to (None: not in the knowledge base)."""

    revision = models.ForeignKey(Revision, on_delete=models.CASCADE, related_name="imports")
    iri = models.CharField(max_length=IRI_LENGTH)
    resolved_document = models.ForeignKey(
        Document, null=True, blank=True, on_delete=models.SET_NULL, related_name="imported_by"
    )
    resolved_by = models.CharField(max_length=20, blank=True, default="")  # "iri" or "file name"

    class Meta:
        ordering = ["iri"]

    def __str__(self) -> str:
        return self.iri


class DocumentRole(models.Model):
    document = models.ForeignKey(Document, on_delete=models.CASCADE, related_name="roles")
    user = models.ForeignKey(settings.AUTH_USER_MODEL, on_delete=models.CASCADE, related_name="document_roles")
    role = models.CharField(max_length=10, choices=ROLE_CHOICES)
    granted_by = models.ForeignKey(
        settings.AUTH_USER_MODEL, null=True, blank=True, on_delete=models.SET_NULL, related_name="+"
    )
    created_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        constraints = [models.UniqueConstraint(fields=["document", "user"], name="one_role_per_user")]

    def __str__(self) -> str:
        return f"{self.user} {self.role} of {self.document.slug}"


class DiscussionThread(models.Model):
    document = models.ForeignKey(Document, on_delete=models.CASCADE, related_name="threads")
    entity_iri = models.CharField(max_length=IRI_LENGTH, blank=True, default="")
    title = models.CharField(max_length=300)
    status = models.CharField(max_length=10, choices=THREAD_STATUS_CHOICES, default="open")
    author = models.ForeignKey(settings.AUTH_USER_MODEL, on_delete=models.PROTECT, related_name="threads")
    created_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        ordering = ["-created_at", "-id"]

    def __str__(self) -> str:
        return self.title


class Comment(models.Model):
    thread = models.ForeignKey(DiscussionThread, on_delete=models.CASCADE, related_name="comments")
    author = models.ForeignKey(settings.AUTH_USER_MODEL, on_delete=models.PROTECT, related_name="comments")
    body = models.TextField()
    created_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        ordering = ["created_at", "id"]

    def __str__(self) -> str:
        return f"comment {self.pk} on {self.thread_id}"
