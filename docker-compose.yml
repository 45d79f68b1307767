# The whole platform at scale: web (daphne: pages, API and the live pages' websockets), a Celery worker,
# Redis (the Celery broker and the channel layer that carries the workers' live frames to every web
# process) and PostgreSQL.
#   docker compose up --build        then open http://127.0.0.1:8000
# The web container migrates and loads the demo knowledge on start, and on its first start generates
# the secret key into the `secrets` volume (or set DJANGO_SECRET_KEY yourself). The password of the
# `demo` account is printed in the web container's log (`docker compose logs web`).
x-app: &app
  image: roboearth-deliberation:local
  environment: &app-env
    DATABASE_URL: postgres://roboearth:roboearth@db:5432/roboearth
    REDIS_URL: redis://redis:6379/0
    DJANGO_SETTINGS_MODULE: roboearth_web.settings.production
    DJANGO_SECRET_KEY_FILE: /run/roboearth/secret_key
    DJANGO_ALLOWED_HOSTS: "127.0.0.1,localhost,web"
    DJANGO_CSRF_TRUSTED_ORIGINS: "http://127.0.0.1:8000,http://localhost:8000"
    # Plain HTTP on localhost: cookies without the Secure flag, no HTTPS redirect. Behind TLS set both to 1.
    DJANGO_SECURE_COOKIES: "0"
    DJANGO_SSL_REDIRECT: "0"
  volumes:
    - secrets:/run/roboearth

services:
  db:
    image: postgres:15
    environment:
      POSTGRES_USER: roboearth
      POSTGRES_PASSWORD: roboearth
      POSTGRES_DB: roboearth
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U roboearth"]
      interval: 2s
      retries: 30
  redis:
    image: redis:7
    command: ["redis-server", "--save", "", "--appendonly", "no"]
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 2s
      retries: 30
  web:
    <<: *app
    build: .
    command: >
      sh -c "python -c 'import os, secrets; p = os.environ[\"DJANGO_SECRET_KEY_FILE\"];
             os.path.exists(p) or open(p, \"w\").write(secrets.token_urlsafe(50))' &&
             python manage.py migrate --noinput && python manage.py load_demo &&
             exec daphne -b 0.0.0.0 -p 8000 --proxy-headers --http-timeout 120 roboearth_web.asgi:application"
    ports:
      - "8000:8000"
    depends_on:
      db:
        condition: service_healthy
      redis:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/', timeout=5)"]
      interval: 5s
      start_period: 120s
      retries: 10
  worker:
    <<: *app
    pull_policy: never  # the image web builds
    command: celery -A roboearth_web worker --loglevel=INFO --concurrency=2
    depends_on:
      web:
        condition: service_healthy
    healthcheck:
      test: ["CMD-SHELL", "celery -A roboearth_web inspect ping -d celery@$$HOSTNAME --timeout 5"]
      interval: 30s
      start_period: 30s
      retries: 3

volumes:
  pgdata:
  secrets:
