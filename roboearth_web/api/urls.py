"""REST API routes (included at /api/). Documents are addressed by slug, revisions by number."""

from django.urls import path

from . import planning, tokens, views

app_name = "api"

urlpatterns = [
    # robots trade a username and password for the token they send as "Authorization: Token <key>"
    path("auth/token/", views.TokenApi.as_view(), name="auth-token"),
    # a user's robot tokens (named, hashed, revocable): listed, made and revoked by their owner
    path("tokens/", tokens.TokenListApi.as_view(), name="token-list"),
    path("tokens/create/", tokens.TokenCreateApi.as_view(), name="token-create"),
    path("tokens/<str:key>/", tokens.TokenRevokeApi.as_view(), name="token-revoke"),
    # planning: a plan request is a job (202 + Location); its plan run, simulations and execution reports
    path("plans/", planning.PlanCreateApi.as_view(), name="plan-create"),
    path("plans/<int:pk>/", planning.PlanDetailApi.as_view(), name="plan-detail"),
    path("plans/<int:pk>/cpl", planning.PlanCplApi.as_view(), name="plan-cpl"),
    path("plans/<int:pk>/shop/domain", planning.PlanShopDomainApi.as_view(), name="plan-shop-domain"),
    path("plans/<int:pk>/shop/problem", planning.PlanShopProblemApi.as_view(), name="plan-shop-problem"),
    path("plans/<int:pk>/simulations/", planning.PlanSimulateApi.as_view(), name="plan-simulate"),
    path("plans/<int:pk>/reports/", planning.PlanReportCreateApi.as_view(), name="plan-report"),
    path("jobs/<int:pk>/", planning.JobApi.as_view(), name="job"),
    path("simulations/<int:pk>/", planning.SimulationDetailApi.as_view(), name="simulation-detail"),
    path("recipes/<slug:slug>/feasibility/", planning.RecipeFeasibilityApi.as_view(), name="recipe-feasibility"),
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
