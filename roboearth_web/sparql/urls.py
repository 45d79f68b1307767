"""The SPARQL page (included at /sparql/); the protocol endpoint is /api/sparql/ (roboearth_web/urls.py)."""

from django.urls import path

from . import views

app_name = "sparql"

urlpatterns = [path("", views.sparql_page, name="page")]
