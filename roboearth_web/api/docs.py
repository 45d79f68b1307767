"""ReDoc, served from the site (drf-spectacular-sidecar): the API reference works without internet."""

from __future__ import annotations

from csp.decorators import csp_update
from django.utils.decorators import method_decorator
from drf_spectacular.views import SpectacularRedocView


# ReDoc styles itself with inline <style> elements and renders search in a blob: worker; everything
# it loads still comes from this site.
@method_decorator(csp_update({"style-src": ["'unsafe-inline'"], "worker-src": ["blob:"]}), name="dispatch")
class RedocView(SpectacularRedocView):
    template_name = "api/redoc.html"
