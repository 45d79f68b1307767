"""meshcat's own browser viewer (``main.min.js`` from the meshcat package the simulator records with),
served from the site for the live viewer: no CDN, the same file the recorded replays inline."""

from __future__ import annotations

from django.http import FileResponse, HttpRequest, HttpResponse
from django.views.decorators.cache import cache_control
from django.views.decorators.http import require_GET


@require_GET
@cache_control(public=True, max_age=24 * 3600)
def meshcat_viewer_js(request: HttpRequest) -> HttpResponse:
    from simulator.replay import VIEWER_JS

    return FileResponse(VIEWER_JS.open("rb"), content_type="text/javascript; charset=utf-8")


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
