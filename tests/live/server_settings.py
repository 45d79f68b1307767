"""Settings of the real ASGI server (daphne) the live tests start: the test settings on the test
database (DATABASE_URL), in-process jobs in threads (the embedded default) unless the worker phase
gives a real broker, static files served from the source folders."""

from roboearth_web.settings.test import *  # noqa: F403

WHITENOISE_USE_FINDERS = True
WHITENOISE_AUTOREFRESH = True
JOBS_IN_PROCESS_THREADS = True
# as a deployment names its hosts: a websocket opened from another site's page is refused
ALLOWED_HOSTS = ["127.0.0.1", "localhost"]
