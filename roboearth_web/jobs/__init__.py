"""Background jobs (planning, simulation): their rows, Celery tasks and services."""
