# The whole platform at scale: web (gunicorn), a Celery worker, Redis and PostgreSQL.
#   docker compose up --build
# then open http://127.0.0.1:8000 (demo knowledge is loaded on first start).
x-app: &app
  build:
    context: .
    dockerfile_inline: |
      FROM python:3.11-slim
      WORKDIR /app
      COPY pyproject.toml requirements.lock README.md ./
      COPY roboearth_web roboearth_web
      COPY planner planner
      COPY simulator simulator
      RUN pip install --no-cache-dir -c requirements.lock .
      COPY . .
  environment:
    DATABASE_URL: postgres://roboearth:roboearth@db:5432/roboearth
    REDIS_URL: redis://redis:6379/0
    DJANGO_SETTINGS_MODULE: roboearth_web.settings.production
    DJANGO_SECRET_KEY: ${DJANGO_SECRET_KEY:-change-me-in-production}
    DJANGO_ALLOWED_HOSTS: "127.0.0.1,localhost,web"
    DJANGO_CSRF_TRUSTED_ORIGINS: "http://127.0.0.1:8000,http://localhost:8000"
    ROBOEARTH_SHARED: /shared
  volumes:
    - ../shared:/shared:ro
  depends_on:
    db:
      condition: service_healthy
    redis:
      condition: service_started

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
  web:
    <<: *app
    command: >
      sh -c "python manage.py migrate --noinput && python manage.py collectstatic --noinput &&
             python manage.py load_demo && gunicorn roboearth_web.wsgi -b 0.0.0.0:8000 -w 3 --timeout 120"
    ports:
      - "8000:8000"
  worker:
    <<: *app
    command: celery -A roboearth_web worker --loglevel=INFO --concurrency=2

volumes:
  pgdata:
