"""URL routes: pages, REST API (with its OpenAPI schema), admin and accounts."""

from django.contrib import admin
from django.contrib.auth import views as auth_views
from django.urls import include, path
from drf_spectacular.views import SpectacularAPIView, SpectacularSwaggerSplitView

from roboearth_web.api.docs import RedocView
from roboearth_web.pages.views.tokens import token_list
from roboearth_web.sparql.views import SparqlApi

urlpatterns = [
    path("admin/", admin.site.urls),
    path("accounts/login/", auth_views.LoginView.as_view(), name="login"),
    path("accounts/logout/", auth_views.LogoutView.as_view(), name="logout"),
    path("api/schema/", SpectacularAPIView.as_view(), name="api-schema"),
    # the split view serves Swagger UI's start-up script as a file: no inline script under the CSP
    path("api/docs/", SpectacularSwaggerSplitView.as_view(url_name="api-schema"), name="api-docs"),
    path("api/redoc/", RedocView.as_view(url_name="api-schema"), name="api-redoc"),
    # a user's robot tokens (named, hashed, revocable)
    path("accounts/tokens/", token_list, name="token-list"),
    path("api/sparql/", SparqlApi.as_view(), name="api-sparql"),
    path("api/", include("roboearth_web.api.urls")),
    path("sparql/", include("roboearth_web.sparql.urls")),
    path("jobs/", include("roboearth_web.jobs.urls")),
    path("live/", include("roboearth_web.live.urls")),
    path("plan/", include("roboearth_web.planning.urls")),
    path("", include("roboearth_web.accounts.urls")),  # sign-up, profile, watching, recent changes
    path("", include("roboearth_web.pages.urls")),
]

# JSON for unknown API paths (a slug that is not a slug, a revision that is not a number), pages elsewhere
handler404 = "roboearth_web.api.views.not_found"
