"""Keep the SPARQL store in step with the knowledge base: after the transaction that changed a document
commits (a new revision, a revert, an import, a metadata change, a delete), its graph is brought up to
date. Privacy needs nothing here: who may read a graph is decided per query, from the database."""

from __future__ import annotations

from functools import partial

from django.db import transaction
from django.db.models.signals import post_delete, post_save
from django.dispatch import receiver

from roboearth_web.knowledge.models import Document

from . import services


@receiver(post_save, sender=Document, dispatch_uid="sparql-document-saved")
def document_saved(sender, instance: Document, created: bool, update_fields=None, **kwargs) -> None:
    if update_fields is not None and "current_revision" not in update_fields:
        return  # a kind, title or visibility change: the graph's content is the same
    if created and instance.current_revision_id is None:
        return  # its first revision follows in the same transaction
    transaction.on_commit(partial(services.document_sync, instance.pk))


@receiver(post_delete, sender=Document, dispatch_uid="sparql-document-deleted")
def document_deleted(sender, instance: Document, **kwargs) -> None:
    transaction.on_commit(partial(services.document_sync, instance.pk, instance.slug))
