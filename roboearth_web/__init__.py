"""The Django project: knowledge base, jobs, REST API and pages.

It is the only layer that knows about HTTP, the database and Celery; ``planner`` and ``simulator``
are plain libraries it calls.
"""

from .celery import app as celery_app

__all__ = ("celery_app",)
