"""meshcat's own browser viewer (``main.min.js`` from the meshcat package the simulator records with),
served from the site for the live viewer: no CDN, the same file the recorded replays inline."""

from __future__ import annotations

from django.http import FileResponse, Http404, HttpRequest, HttpResponse, JsonResponse
from django.views.decorators.cache import cache_control, never_cache
from django.views.decorators.http import require_GET


@require_GET
@cache_control(public=True, max_age=24 * 3600)
def meshcat_viewer_js(request: HttpRequest) -> HttpResponse:
    from simulator.replay import VIEWER_JS

    return FileResponse(VIEWER_JS.open("rb"), content_type="text/javascript; charset=utf-8")


@require_GET
@never_cache
def job_scene(request: HttpRequest, job_id: int) -> HttpResponse:
    """A running simulation's scene (meshcat commands, msgpack, base64), as its live page fetches it: too
    big for a websocket message once a real robot's meshes are in it. Who may see the job may read it;
    404 for anyone else and once the run's scene has expired from the store."""
    from roboearth_web.jobs import selectors
    from roboearth_web.jobs.models import Job
    from roboearth_web.knowledge.permissions import can_view_job

    from .publish import store

    try:
        job = selectors.job_get(job_id)
    except Job.DoesNotExist:
        raise Http404("no such job") from None
    if not can_view_job(request.user, job):
        raise Http404("no such job")
    scene = store.get(job.pk, "scene")
    if not scene:
        raise Http404("this job has no live scene (not a simulation, or it ended over an hour ago)")
    return JsonResponse({"job": job.pk, "commands": scene})


# meshcat's viewer adds two <style> elements when it starts: an empty one it fills through the CSSOM
# (sha256 of ""), and dat.gui's panel style. The pages showing the live viewer allow exactly these two
# by hash, no other inline style (the site's CSP otherwise stays as it is; tests/live check the viewer
# starts with no CSP violation, so a meshcat upgrade that changes them is noticed).
LIVE_VIEWER_CSP = {
    "style-src": [
        "'sha256-47DEQpj8HBSa+/TImW+5JCeuQeRkm5NMpJWZG3hSuFU='",
        "'sha256-K7kXOYqP8pf16L5/PaLZ4u9Lt5q3nTyjCvyGtO/Af2k='",
    ]
}
