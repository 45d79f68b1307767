"""Production: secrets and hosts must come from the environment; secure cookies, HSTS, SSL redirect and
the proxy header by environment variable."""

import os

from .base import *  # noqa: F403
from .base import env_bool

# The secret comes from DJANGO_SECRET_KEY, or from the file DJANGO_SECRET_KEY_FILE names (docker compose
# generates one on first start and keeps it in a volume); never from a default.
_key_file = os.environ.get("DJANGO_SECRET_KEY_FILE")
if os.environ.get("DJANGO_SECRET_KEY"):
    SECRET_KEY = os.environ["DJANGO_SECRET_KEY"]
elif _key_file and os.path.isfile(_key_file):
    with open(_key_file, encoding="utf-8") as _f:
        SECRET_KEY = _f.read().strip()
else:
    raise RuntimeError("production needs DJANGO_SECRET_KEY, or DJANGO_SECRET_KEY_FILE naming a file that holds it")
if len(SECRET_KEY) < 32:
    raise RuntimeError("the production secret key must be at least 32 characters long")
DEBUG = False
CSRF_TRUSTED_ORIGINS = [o for o in os.environ.get("DJANGO_CSRF_TRUSTED_ORIGINS", "").split(",") if o]

# Behind TLS (see README, "Deployment behind TLS"). Cookies are secure-only unless DJANGO_SECURE_COOKIES=0
# (docker compose on plain HTTP); HSTS is off until DJANGO_HSTS_SECONDS is set (start small, e.g. 300).
SESSION_COOKIE_SECURE = CSRF_COOKIE_SECURE = env_bool("DJANGO_SECURE_COOKIES", True)
SECURE_HSTS_SECONDS = int(os.environ.get("DJANGO_HSTS_SECONDS", "0"))
SECURE_HSTS_INCLUDE_SUBDOMAINS = env_bool("DJANGO_HSTS_INCLUDE_SUBDOMAINS", False)
SECURE_HSTS_PRELOAD = env_bool("DJANGO_HSTS_PRELOAD", False)
SECURE_SSL_REDIRECT = env_bool("DJANGO_SSL_REDIRECT", False)
# a proxy that terminates TLS says so in this header: DJANGO_SECURE_PROXY_SSL_HEADER=X-Forwarded-Proto
_proxy_header = os.environ.get("DJANGO_SECURE_PROXY_SSL_HEADER", "").strip()
if _proxy_header:
    SECURE_PROXY_SSL_HEADER = ("HTTP_" + _proxy_header.upper().replace("-", "_"), "https")
SECURE_REFERRER_POLICY = "same-origin"
SECURE_CONTENT_TYPE_NOSNIFF = True
