"""Settings shared by every environment. Configuration comes from environment variables."""

import os
from datetime import timedelta
from pathlib import Path

import dj_database_url
from csp.constants import NONCE

BASE_DIR = Path(__file__).resolve().parent.parent.parent


def env_bool(name: str, default: bool) -> bool:
    value = os.environ.get(name)
    if value is None:
        return default
    return value.strip().lower() in {"1", "true", "yes", "on"}


SECRET_KEY = os.environ.get("DJANGO_SECRET_KEY", "dev-only-insecure-key-change-me")
DEBUG = env_bool("DJANGO_DEBUG", False)
ALLOWED_HOSTS = [h for h in os.environ.get("DJANGO_ALLOWED_HOSTS", "127.0.0.1,localhost").split(",") if h]

INSTALLED_APPS = [
    "daphne",  # first: `manage.py runserver` serves the ASGI application (pages and the live websockets)
    "django.contrib.admin",
    "django.contrib.auth",
    "django.contrib.contenttypes",
    "django.contrib.sessions",
    "django.contrib.messages",
    "whitenoise.runserver_nostatic",
    "django.contrib.staticfiles",
    "rest_framework",
    "rest_framework.authtoken",
    "knox",  # robot tokens, stored hashed (roboearth_web.api.models.RobotToken)
    "drf_spectacular",
    "drf_spectacular_sidecar",  # Swagger UI served from static files: /api/docs/ works offline, under the CSP
    "axes",
    "csp",
    "roboearth_web.knowledge",
    "roboearth_web.jobs",
    "roboearth_web.pages",
    "roboearth_web.api",
    "roboearth_web.planning",
    "roboearth_web.sparql",
    "channels",
    "roboearth_web.live",
    "roboearth_web.accounts",
]

MIDDLEWARE = [
    "django.middleware.security.SecurityMiddleware",
    "csp.middleware.CSPMiddleware",
    "django.middleware.gzip.GZipMiddleware",
    "whitenoise.middleware.WhiteNoiseMiddleware",
    "django.contrib.sessions.middleware.SessionMiddleware",
    "django.middleware.common.CommonMiddleware",
    "django.middleware.csrf.CsrfViewMiddleware",
    "django.contrib.auth.middleware.AuthenticationMiddleware",
    "django.contrib.messages.middleware.MessageMiddleware",
    "django.middleware.clickjacking.XFrameOptionsMiddleware",
    # last: turns a locked-out login into the 429 answer (with Retry-After)
    "axes.middleware.AxesMiddleware",
]

# django-axes watches every login (the login page, the admin, the API's token endpoint): after
# AXES_FAILURE_LIMIT wrong passwords for one username from one address, that pair is locked out for
# AXES_COOLOFF_MINUTES and gets 429 with Retry-After. Attempts are stored in the database, so every
# web process sees the same count.
AUTHENTICATION_BACKENDS = [
    "axes.backends.AxesStandaloneBackend",
    "django.contrib.auth.backends.ModelBackend",
]
AXES_FAILURE_LIMIT = int(os.environ.get("AXES_FAILURE_LIMIT", "5"))
AXES_COOLOFF_TIME = timedelta(minutes=float(os.environ.get("AXES_COOLOFF_MINUTES", "15")))
AXES_LOCKOUT_PARAMETERS = [["username", "ip_address"]]
AXES_RESET_ON_SUCCESS = True
AXES_HTTP_RESPONSE_CODE = 429
AXES_LOCKOUT_CALLABLE = "roboearth_web.api.throttling.lockout_response"
AXES_VERBOSE = False

ROOT_URLCONF = "roboearth_web.urls"
WSGI_APPLICATION = "roboearth_web.wsgi.application"
ASGI_APPLICATION = "roboearth_web.asgi.application"
# `manage.py test` runs the pytest suite (roboearth_web/test_runner.py)
TEST_RUNNER = "roboearth_web.test_runner.PytestTestRunner"

TEMPLATES = [
    {
        "BACKEND": "django.template.backends.django.DjangoTemplates",
        "DIRS": [BASE_DIR / "roboearth_web" / "templates"],
        "APP_DIRS": True,
        "OPTIONS": {
            "context_processors": [
                "django.template.context_processors.request",
                "django.contrib.auth.context_processors.auth",
                "django.contrib.messages.context_processors.messages",
                "roboearth_web.accounts.context.accounts",
            ],
        },
    },
]

# SQLite file by default; DATABASE_URL (e.g. postgres://user@host:5432/name) at scale.
DATABASES = {
    "default": dj_database_url.parse(
        os.environ.get("DATABASE_URL", f"sqlite:///{BASE_DIR / 'db.sqlite3'}"),
        conn_max_age=int(os.environ.get("DATABASE_CONN_MAX_AGE", "0")),
    )
}
if DATABASES["default"]["ENGINE"].endswith("sqlite3"):
    # the embedded default runs jobs in threads beside the requests: writers wait for each other (up to
    # 20 s) instead of failing with "database is locked", and a transaction takes its write lock at once
    # (a read lock upgraded later is what deadlocks under SQLite)
    DATABASES["default"].setdefault("OPTIONS", {}).update({"timeout": 20, "transaction_mode": "IMMEDIATE"})
DEFAULT_AUTO_FIELD = "django.db.models.BigAutoField"

AUTH_PASSWORD_VALIDATORS = [
    {"NAME": "django.contrib.auth.password_validation.MinimumLengthValidator"},
]

LANGUAGE_CODE = "en-us"
TIME_ZONE = "UTC"
USE_I18N = True
USE_TZ = True

STATIC_URL = "static/"
STATICFILES_DIRS = [BASE_DIR / "static"]
STATIC_ROOT = Path(os.environ.get("DJANGO_STATIC_ROOT", BASE_DIR / "staticfiles"))
STORAGES = {
    "default": {"BACKEND": "django.core.files.storage.FileSystemStorage"},
    "staticfiles": {"BACKEND": "whitenoise.storage.CompressedStaticFilesStorage"},
}

LOGIN_URL = "login"
LOGIN_REDIRECT_URL = "/"
LOGOUT_REDIRECT_URL = "/"

# Knowledge base limits.
# Who may make an account: "open" (anyone), "approval" (inactive until staff approve it), "closed".
KB_SIGNUP = os.environ.get("KB_SIGNUP", "open")
KB_MAX_UPLOAD_BYTES = int(os.environ.get("KB_MAX_UPLOAD_BYTES", str(5 * 1024 * 1024)))
KB_MAX_TRIPLES = int(os.environ.get("KB_MAX_TRIPLES", "500000"))

# SPARQL (roboearth_web/sparql): the embedded pyoxigraph store in SPARQL_STORE_DIR, or any SPARQL 1.1 store over
# the protocol when SPARQL_ENDPOINT names its query URL (SPARQL_UPDATE_ENDPOINT: its update URL, by default
# .../query -> .../update as Oxigraph and Fuseki have it). Every query is bounded in time, rows and size.
SPARQL_ENDPOINT = os.environ.get("SPARQL_ENDPOINT", "")
SPARQL_UPDATE_ENDPOINT = os.environ.get("SPARQL_UPDATE_ENDPOINT", "")
SPARQL_STORE_DIR = Path(os.environ.get("SPARQL_STORE_DIR", BASE_DIR / "var" / "sparql"))
SPARQL_TIMEOUT = float(os.environ.get("SPARQL_TIMEOUT", "10"))
SPARQL_MAX_ROWS = int(os.environ.get("SPARQL_MAX_ROWS", "10000"))
SPARQL_MAX_RUNNING = int(os.environ.get("SPARQL_MAX_RUNNING", "2"))
SPARQL_MAX_QUERY_BYTES = int(os.environ.get("SPARQL_MAX_QUERY_BYTES", str(64 * 1024)))

# Django's cache keeps what the site derives from immutable revisions (summaries, other formats, the
# rendered parts of document pages, recipe feasibility) and the API's throttle counters: local memory
# per process by default; DJANGO_CACHE_URL=redis://... shares one between processes.
_CACHE_URL = os.environ.get("DJANGO_CACHE_URL", "")
CACHES = {
    "default": (
        {"BACKEND": "django.core.cache.backends.redis.RedisCache", "LOCATION": _CACHE_URL}
        if _CACHE_URL
        else {
            "BACKEND": "django.core.cache.backends.locmem.LocMemCache",
            "LOCATION": "roboearth",
            "OPTIONS": {"MAX_ENTRIES": 2000},
        }
    )
}
KB_DERIVED_CACHE_SECONDS = int(os.environ.get("KB_DERIVED_CACHE_SECONDS", str(24 * 3600)))
DATA_UPLOAD_MAX_MEMORY_SIZE = KB_MAX_UPLOAD_BYTES + 1024 * 1024
FILE_UPLOAD_MAX_MEMORY_SIZE = KB_MAX_UPLOAD_BYTES + 1024 * 1024

# Celery: Redis when REDIS_URL is set, otherwise in-process eager execution with stored results.
REDIS_URL = os.environ.get("REDIS_URL", "")
if REDIS_URL:
    CELERY_BROKER_URL = REDIS_URL
    CELERY_RESULT_BACKEND = REDIS_URL
    CELERY_TASK_ALWAYS_EAGER = False
else:
    # task_always_eager alone is not enough: update_state() still talks to the result backend.
    CELERY_BROKER_URL = "memory://"
    CELERY_RESULT_BACKEND = "cache+memory://"
    CELERY_TASK_ALWAYS_EAGER = True
    CELERY_TASK_STORE_EAGER_RESULT = True
    CELERY_TASK_EAGER_PROPAGATES = True
# Live pages (roboearth_web/live): websockets through Django Channels. The channel layer carries what jobs
# publish (job events, a simulation's scene and frames) to the sockets: Redis when REDIS_URL is set, so
# that workers reach every ASGI server; otherwise the in-memory layer of the one process that serves the
# site and runs the jobs in threads. LIVE_FRAME_RATE: frames per simulated second sent to live viewers.
CHANNEL_LAYERS = {
    "default": (
        {
            "BACKEND": "channels_redis.core.RedisChannelLayer",
            "CONFIG": {"hosts": [os.environ.get("CHANNELS_REDIS_URL", REDIS_URL)], "capacity": 1000, "expiry": 30},
        }
        if REDIS_URL
        else {"BACKEND": "channels.layers.InMemoryChannelLayer", "CONFIG": {"capacity": 1000, "expiry": 30}}
    )
}
LIVE_ENABLED = env_bool("LIVE_ENABLED", True)
LIVE_FRAME_RATE = float(os.environ.get("LIVE_FRAME_RATE", "12"))
# SIMULATION_MODEL: what simulations run a robot on by default: "urdf" (the URDF its robot document
# names, core:urdfModel, from the corpus' robots folder, meshes and all) or "box" (the project's faster
# stand-in models). A simulate request may ask for either.
SIMULATION_MODEL = os.environ.get("SIMULATION_MODEL", "urdf")
# In-process jobs (no REDIS_URL) run in a pool of threads of the web process, off the request thread: a
# submit answers at once and the job's page follows it live. JOBS_IN_PROCESS_THREADS=0 runs them inside
# the request instead (the test settings do, so that a test sees the job done when its POST returns).
JOBS_IN_PROCESS_THREADS = env_bool("JOBS_IN_PROCESS_THREADS", True)
JOBS_IN_PROCESS_WORKERS = int(os.environ.get("JOBS_IN_PROCESS_WORKERS", "2"))
CELERY_TASK_DEFAULT_QUEUE = os.environ.get("CELERY_TASK_DEFAULT_QUEUE", "celery")
CELERY_TASK_TRACK_STARTED = True
CELERY_TASK_SERIALIZER = "json"
CELERY_RESULT_SERIALIZER = "json"
CELERY_ACCEPT_CONTENT = ["json"]
CELERY_WORKER_HIJACK_ROOT_LOGGER = False
# A job is acknowledged when it ends, not when it starts: a worker process killed mid-job gives the job
# back to the queue (it runs once more, then fails: roboearth_web.jobs.services). One job per process.
CELERY_TASK_ACKS_LATE = True
CELERY_TASK_REJECT_ON_WORKER_LOST = True
CELERY_WORKER_PREFETCH_MULTIPLIER = 1
# Time limits, enforced by the worker: at the soft limit a job stops with "exceeded the time limit of N s",
# at the hard limit the worker kills the process running it. JOBS_TIME_LIMITS ("simulate=600,plan=120")
# lowers the soft limit per kind of job; a job may ask for less still (Job.time_limit).
CELERY_TASK_TIME_LIMIT = int(os.environ.get("CELERY_TASK_TIME_LIMIT", "900"))
CELERY_TASK_SOFT_TIME_LIMIT = int(
    os.environ.get("CELERY_TASK_SOFT_TIME_LIMIT", str(CELERY_TASK_TIME_LIMIT - min(30, CELERY_TASK_TIME_LIMIT // 10)))
)
JOBS_TIME_LIMITS = {
    kind.strip(): int(seconds)
    for kind, seconds in (
        item.split("=", 1) for item in os.environ.get("JOBS_TIME_LIMITS", "").split(",") if "=" in item
    )
}
# A running job writes a heartbeat every JOBS_HEARTBEAT_INTERVAL s; one silent for JOBS_HEARTBEAT_TIMEOUT s
# has lost its worker and is failed (on dashboard reads, at worker start, by `manage.py reap_jobs`).
JOBS_HEARTBEAT_INTERVAL = float(os.environ.get("JOBS_HEARTBEAT_INTERVAL", "5"))
JOBS_HEARTBEAT_TIMEOUT = float(os.environ.get("JOBS_HEARTBEAT_TIMEOUT", "60"))
# An unreachable broker is an answer within 2 s ("the job service is unavailable"), not a 19 s hang:
# short connect timeouts, one publish retry; results are never awaited (job state lives in our rows).
CELERY_BROKER_CONNECTION_TIMEOUT = 0.75
CELERY_BROKER_CONNECTION_RETRY_ON_STARTUP = True  # a worker started before Redis waits for it
CELERY_TASK_PUBLISH_RETRY = True
CELERY_TASK_PUBLISH_RETRY_POLICY = {"max_retries": 1, "interval_start": 0.2, "interval_step": 0.2, "interval_max": 0.2}
CELERY_BROKER_TRANSPORT_OPTIONS = {
    "socket_connect_timeout": 0.75,
    "socket_timeout": 10.0,
    # a delivered job comes back to the queue only after this; longer than any job may run
    "visibility_timeout": max(3600, 2 * CELERY_TASK_TIME_LIMIT),
}
CELERY_REDIS_SOCKET_CONNECT_TIMEOUT = 0.75
CELERY_REDIS_SOCKET_TIMEOUT = 10.0
CELERY_RESULT_BACKEND_TRANSPORT_OPTIONS = {"retry_policy": {"max_retries": 1, "interval_start": 0.2}}

REST_FRAMEWORK = {
    "DEFAULT_AUTHENTICATION_CLASSES": [
        # "Authorization: Token <key>": a named robot token (django-rest-knox, stored hashed), or a key
        # issued before those existed (DRF's authtoken table), which keeps working
        "roboearth_web.api.authentication.RobotTokenAuthentication",
        "rest_framework.authentication.TokenAuthentication",
        "rest_framework.authentication.SessionAuthentication",
    ],
    "DEFAULT_PERMISSION_CLASSES": ["rest_framework.permissions.IsAuthenticatedOrReadOnly"],
    "DEFAULT_SCHEMA_CLASS": "drf_spectacular.openapi.AutoSchema",
    "DEFAULT_PAGINATION_CLASS": "rest_framework.pagination.LimitOffsetPagination",
    "PAGE_SIZE": 50,
    # 429 with Retry-After past these rates (roboearth_web/api/throttling.py): token requests per
    # client address, writes per user; reads are not throttled.
    "DEFAULT_THROTTLE_RATES": {
        "auth-token": os.environ.get("API_THROTTLE_AUTH_TOKEN", "10/minute"),
        "writes": os.environ.get("API_THROTTLE_WRITES", "120/minute"),
    },
}
# Robot tokens: one per robot or device, named, stored as a SHA-512 digest; no expiry unless asked for.
KNOX_TOKEN_MODEL = "api.RobotToken"
# knox's own migrations would create its (swapped-out) table anyway, which PostgreSQL then cannot truncate
MIGRATION_MODULES = {"knox": None}
REST_KNOX = {"TOKEN_TTL": None, "AUTH_HEADER_PREFIX": "Token"}
SPECTACULAR_SETTINGS = {
    "TITLE": "RoboEarth deliberation API",
    "DESCRIPTION": "Robot knowledge in OWL (recipes, maps, SRDL robots, HTN annotations) and planning jobs.",
    "VERSION": "0.1.0",
    "SERVE_INCLUDE_SCHEMA": False,
    "SWAGGER_UI_DIST": "SIDECAR",
    "SWAGGER_UI_FAVICON_HREF": "SIDECAR",
    "REDOC_DIST": "SIDECAR",
}

# Content-Security-Policy (django-csp) for every page: scripts, styles and everything else from the
# site itself only; no inline script or style anywhere (static/js/kb.js does what pages script). The only
# inline elements are the code editor's import map (JSON, not code) and CodeMirror's <style> element,
# which carry the request's nonce; NONCE is dropped from the header on pages that use none.
CONTENT_SECURITY_POLICY = {
    "DIRECTIVES": {
        "default-src": ["'self'"],
        "script-src": ["'self'", NONCE],
        "style-src": ["'self'", NONCE],
        "img-src": ["'self'", "data:"],
        "font-src": ["'self'"],
        "connect-src": ["'self'"],
        "frame-src": ["'self'"],
        "frame-ancestors": ["'self'"],
        "object-src": ["'none'"],
        "base-uri": ["'self'"],
        "form-action": ["'self'"],
    }
}
# A recorded simulation replay is a self-contained page with meshcat's viewer inline (it is also a file
# people save). It runs sandboxed -- an opaque origin without cookies or access to the site -- so inline
# script is allowed for that response alone (planning/views.py, simulation_replay).
REPLAY_CONTENT_SECURITY_POLICY = {
    "default-src": ["'none'"],
    "script-src": ["'unsafe-inline'", "'unsafe-eval'"],
    "style-src": ["'unsafe-inline'"],
    "img-src": ["data:", "blob:"],
    "connect-src": ["data:", "blob:"],
    "worker-src": ["blob:"],
    "sandbox": ["allow-scripts"],
}

LOGGING = {
    "version": 1,
    "disable_existing_loggers": False,
    "handlers": {"console": {"class": "logging.StreamHandler"}},
    "root": {"handlers": ["console"], "level": os.environ.get("LOG_LEVEL", "INFO")},
}
