"""The import map of the vendored JavaScript packages: ``{% load vendor_js %}{% vendor_importmap %}``.

``static/vendor/packages.json`` (pinned and vendored by ``tools/vendor_js.py``) says which file each bare
specifier (``@codemirror/view``, ``@codemirror/legacy-modes/mode/turtle``, ...) resolves to; the tag
turns that into ``<script type="importmap">`` with the request's CSP nonce (the only inline script the
site has; it is JSON, not code). Put it before the first ``<script type="module">`` of the page, and
only on pages that are never served from the anonymous page cache (``page_cache.py``): a cached nonce
would not match the next response's header.
"""

from __future__ import annotations

import json
from functools import lru_cache
from pathlib import Path

from django import template
from django.conf import settings
from django.templatetags.static import static
from django.utils.html import format_html
from django.utils.safestring import mark_safe

register = template.Library()


def packages_file() -> Path:
    return Path(settings.BASE_DIR) / "static" / "vendor" / "packages.json"


@lru_cache(maxsize=4)
def _imports(path: Path, mtime_ns: int) -> dict[str, str]:  # noqa: ARG001 (the cache key)
    document = json.loads(path.read_text(encoding="utf-8"))
    imports: dict[str, str] = {}
    for package in document["packages"]:
        for specifier, file in package["imports"].items():
            imports[specifier] = static(f"vendor/{package['name']}/{file}")
    return imports


def import_map() -> dict[str, dict[str, str]]:
    path = packages_file()
    return {"imports": _imports(path, path.stat().st_mtime_ns)}


@register.simple_tag(takes_context=True)
def vendor_importmap(context) -> str:
    request = context.get("request")
    # request.csp_nonce is lazy (django-csp adds the nonce to the header once it is read); its bool() is
    # False until then, so test for presence, not truth
    nonce = getattr(request, "csp_nonce", None) if request is not None else None
    # "<" escaped so that no "</script>" can end the element early
    body = json.dumps(import_map(), sort_keys=True).replace("<", "\\u003c")
    if nonce is not None:
        return format_html('<script type="importmap" nonce="{}">{}</script>', str(nonce), mark_safe(body))
    return format_html('<script type="importmap">{}</script>', mark_safe(body))
