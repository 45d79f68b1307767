"""Browser pages of the knowledge base (included at the site root)."""

from django.urls import path

from .views import (
    discussions,
    document_settings,
    documents,
    entities,
    map_facts,
    recipe_editor,
    revisions,
    roles,
    start,
)

app_name = "pages"

urlpatterns = [
    path("", start.start, name="start"),
    path("documents/", documents.document_list, name="document-list"),
    path("documents/new/", documents.document_upload, name="document-upload"),
    path("documents/<slug:slug>/", documents.document_detail, name="document-detail"),
    path("documents/<slug:slug>/download/", documents.document_download, name="document-download"),
    path("documents/<slug:slug>/derived-facts/save/", map_facts.map_facts_save, name="map-facts-save"),
    path("documents/<slug:slug>/edit/", revisions.revision_edit, name="revision-edit"),
    path("documents/<slug:slug>/history/", revisions.revision_history, name="revision-history"),
    path("documents/<slug:slug>/diff/", revisions.revision_diff, name="revision-diff"),
    path("documents/<slug:slug>/revisions/<int:number>/", revisions.revision_detail, name="revision-detail"),
    path(
        "documents/<slug:slug>/revisions/<int:number>/download/", documents.document_download, name="revision-download"
    ),
    path("documents/<slug:slug>/revisions/<int:number>/revert/", revisions.revision_revert, name="revision-revert"),
    path("documents/<slug:slug>/settings/", document_settings.document_settings, name="document-settings"),
    path("documents/<slug:slug>/roles/", roles.document_roles, name="document-roles"),
    path("documents/<slug:slug>/roles/revoke/", roles.document_role_revoke, name="document-role-revoke"),
    path("documents/<slug:slug>/entity/", entities.entity_detail, name="entity-detail"),
    path("documents/<slug:slug>/entity/edit/", entities.entity_edit, name="entity-edit"),
    path("documents/<slug:slug>/classes/", entities.class_tree, name="class-tree"),
    path("documents/<slug:slug>/recipe/edit/", recipe_editor.recipe_edit, name="recipe-edit"),
    path("documents/<slug:slug>/recipe/verdict/", recipe_editor.recipe_verdict, name="recipe-verdict"),
    path(
        "documents/<slug:slug>/recipe/action-classes/",
        recipe_editor.recipe_action_classes,
        name="recipe-action-classes",
    ),
    path("documents/<slug:slug>/discussions/", discussions.thread_list, name="thread-list"),
    path("documents/<slug:slug>/discussions/<int:thread_id>/", discussions.thread_detail, name="thread-detail"),
    path("documents/<slug:slug>/discussions/<int:thread_id>/status/", discussions.thread_status, name="thread-status"),
]
