"""REST API routes (included at /api/). Documents are addressed by slug, revisions by number."""

from django.urls import path

from . import views

app_name = "api"

urlpatterns = [
    # robots trade a username and password for the token they send as "Authorization: Token <key>"
    path("auth/token/", views.TokenApi.as_view(), name="auth-token"),
    path("documents/", views.DocumentListApi.as_view(), name="document-list"),
    path("documents/create/", views.DocumentCreateApi.as_view(), name="document-create"),
    path("documents/<slug:slug>/", views.DocumentDetailApi.as_view(), name="document-detail"),
    path("documents/<slug:slug>/source/", views.DocumentSourceApi.as_view(), name="document-source"),
    path("documents/<slug:slug>/diff/", views.DocumentDiffApi.as_view(), name="document-diff"),
    path("documents/<slug:slug>/revert/", views.RevisionRevertApi.as_view(), name="revision-revert"),
    path("documents/<slug:slug>/revisions/", views.RevisionListApi.as_view(), name="revision-list"),
    path("documents/<slug:slug>/revisions/create/", views.RevisionCreateApi.as_view(), name="revision-create"),
    path("documents/<slug:slug>/revisions/<int:number>/", views.RevisionDetailApi.as_view(), name="revision-detail"),
    path(
        "documents/<slug:slug>/revisions/<int:number>/source/",
        views.RevisionSourceApi.as_view(),
        name="revision-source",
    ),
]
