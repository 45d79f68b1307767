"""The admin for every knowledge-base model. Revisions are read-only there, as everywhere."""

from django.contrib import admin

from .models import Comment, DefinedEntity, DiscussionThread, Document, DocumentRole, OntologyImport, Revision


class RoleInline(admin.TabularInline):
    model = DocumentRole
    fk_name = "document"
    extra = 0
    raw_id_fields = ("user", "granted_by")


@admin.register(Document)
class DocumentAdmin(admin.ModelAdmin):
    list_display = ("slug", "title", "kind", "owner", "is_public", "ontology_iri", "updated_at")
    list_filter = ("kind", "is_public")
    search_fields = ("slug", "title", "ontology_iri")
    raw_id_fields = ("owner", "current_revision")
    readonly_fields = ("created_at", "updated_at", "file_name")
    inlines = [RoleInline]


@admin.register(Revision)
class RevisionAdmin(admin.ModelAdmin):
    list_display = (
        "document",
        "number",
        "author",
        "format",
        "triple_count",
        "added_count",
        "removed_count",
        "created_at",
    )
    list_filter = ("format",)
    search_fields = ("document__slug", "message", "sha256")
    list_select_related = ("document", "author")

    def get_readonly_fields(self, request, obj=None):
        return [f.name for f in self.model._meta.fields]

    def has_add_permission(self, request):
        return False  # revisions are made by the services (validated, diffed), never by hand


class DerivedDataAdmin(admin.ModelAdmin):
    """Rows computed from a revision's source: shown, searchable, never edited by hand."""

    def get_readonly_fields(self, request, obj=None):
        return [f.name for f in self.model._meta.fields]

    def has_add_permission(self, request):
        return False


@admin.register(DefinedEntity)
class DefinedEntityAdmin(DerivedDataAdmin):
    list_display = ("iri", "entity_kind", "label", "document", "revision")
    list_filter = ("entity_kind",)
    search_fields = ("iri", "label")
    raw_id_fields = ("document", "revision")


@admin.register(OntologyImport)
class OntologyImportAdmin(DerivedDataAdmin):
    list_display = ("iri", "revision", "resolved_document", "resolved_by")
    search_fields = ("iri",)
    raw_id_fields = ("revision", "resolved_document")


@admin.register(DocumentRole)
class DocumentRoleAdmin(admin.ModelAdmin):
    list_display = ("document", "user", "role", "granted_by", "created_at")
    list_filter = ("role",)
    raw_id_fields = ("document", "user", "granted_by")


class CommentInline(admin.StackedInline):
    model = Comment
    extra = 0
    raw_id_fields = ("author",)


@admin.register(DiscussionThread)
class DiscussionThreadAdmin(admin.ModelAdmin):
    list_display = ("title", "document", "entity_iri", "status", "author", "created_at")
    list_filter = ("status",)
    search_fields = ("title", "entity_iri")
    raw_id_fields = ("document", "author")
    inlines = [CommentInline]


@admin.register(Comment)
class CommentAdmin(admin.ModelAdmin):
    list_display = ("thread", "author", "created_at")
    search_fields = ("body",)
    raw_id_fields = ("thread", "author")
