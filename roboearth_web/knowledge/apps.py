from __future__ import annotations

from django.apps import AppConfig


class KnowledgeConfig(AppConfig):
    name = "roboearth_web.knowledge"
    verbose_name = "Knowledge base"

    def ready(self) -> None:
        from django.db.models.signals import post_delete

        from .models import Document

        post_delete.connect(_document_deleted, sender=Document, dispatch_uid="knowledge-imports-after-delete")


def _document_deleted(sender, instance, **kwargs) -> None:
    """Stored import resolutions stay true when a document is deleted (the admin can delete)."""
    from .services import imports_reresolve_after_delete

    imports_reresolve_after_delete(instance)
