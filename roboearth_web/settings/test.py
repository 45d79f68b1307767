"""Tests: whatever DATABASE_URL/REDIS_URL the environment gives (CI: PostgreSQL and Redis),
otherwise SQLite and the in-process worker. Fast password hashing."""

import os

from .base import *  # noqa: F403

DEBUG = False
PASSWORD_HASHERS = ["django.contrib.auth.hashers.MD5PasswordHasher"]
STORAGES = {
    "default": {"BACKEND": "django.core.files.storage.FileSystemStorage"},
    "staticfiles": {"BACKEND": "django.contrib.staticfiles.storage.StaticFilesStorage"},
}
ALLOWED_HOSTS = ["*"]

# Only the worker phase of the test run (ROBOEARTH_TEST_PHASE=worker, see ./dev) talks to a real
# broker; every other test runs jobs in-process so that it never waits for a worker.
if os.environ.get("ROBOEARTH_TEST_PHASE") != "worker":
    CELERY_BROKER_URL = "memory://"
    CELERY_RESULT_BACKEND = "cache+memory://"
    CELERY_TASK_ALWAYS_EAGER = True
    CELERY_TASK_STORE_EAGER_RESULT = True
    CELERY_TASK_EAGER_PROPAGATES = True
    CHANNEL_LAYERS = {"default": {"BACKEND": "channels.layers.InMemoryChannelLayer", "CONFIG": {"capacity": 1000}}}
# in-process jobs run inside the request that submits them, unless a test (tests/live) asks for threads
JOBS_IN_PROCESS_THREADS = env_bool("JOBS_IN_PROCESS_THREADS", False)  # noqa: F405
# The site's own tests simulate on the stand-in models (a third of the time); the tests of the real
# models ask for "urdf" (tests/planning/test_simulation_model.py) or run the simulator on the URDFs.
SIMULATION_MODEL = os.environ.get("SIMULATION_MODEL", "box")  # noqa: F405

# The embedded SPARQL store (RocksDB) admits one process: each test process gets its own scratch copy
# (tests/sparql gives each of its tests a fresh one).
import tempfile  # noqa: E402

SPARQL_STORE_DIR = Path(tempfile.mkdtemp(prefix="roboearth-sparql-")) / "store"  # noqa: F405
