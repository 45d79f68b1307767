"""The Celery application.

With ``REDIS_URL`` set, tasks go to Redis and real workers run them
(``celery -A roboearth_web worker``). Without it, the site runs jobs in-process: tasks execute eagerly
at ``delay()`` with their results kept in memory, so job status and progress still work with no
broker. Job state the dashboard shows lives in our own database rows either way.
"""

import os

from celery import Celery

os.environ.setdefault("DJANGO_SETTINGS_MODULE", "roboearth_web.settings.local")

app = Celery("roboearth_web")
app.config_from_object("django.conf:settings", namespace="CELERY")
app.autodiscover_tasks()
