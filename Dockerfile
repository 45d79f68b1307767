# One image for the web and the worker containers of docker-compose.yml.
FROM python:3.11-slim
ENV PYTHONDONTWRITEBYTECODE=1 PYTHONUNBUFFERED=1
WORKDIR /app
# Dependencies first (pinned with hashes), so a code change does not reinstall them.
COPY requirements.lock ./
RUN pip install --no-cache-dir --require-hashes -r requirements.lock
COPY . .
RUN pip install --no-cache-dir --no-deps . \
    && python tools/vendor_js.py \
    && DJANGO_SETTINGS_MODULE=roboearth_web.settings.base python manage.py collectstatic --noinput -v 0
EXPOSE 8000
