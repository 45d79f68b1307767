"""WSGI entry point (gunicorn roboearth_web.wsgi)."""

import os

from django.core.wsgi import get_wsgi_application

os.environ.setdefault("DJANGO_SETTINGS_MODULE", "roboearth_web.settings.local")
application = get_wsgi_application()
