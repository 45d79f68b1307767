"""Production: secrets and hosts must come from the environment; secure cookies."""

import os

from .base import *  # noqa: F403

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
SESSION_COOKIE_SECURE = True
CSRF_COOKIE_SECURE = True
CSRF_TRUSTED_ORIGINS = [o for o in os.environ.get("DJANGO_CSRF_TRUSTED_ORIGINS", "").split(",") if o]
