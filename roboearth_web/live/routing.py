"""Websocket routes of the live pages (roboearth_web/asgi.py serves them)."""

from django.urls import path, re_path

from . import consumers

websocket_urlpatterns = [
    path("ws/jobs/", consumers.DashboardConsumer.as_asgi()),
    path("ws/jobs/<int:job_id>/", consumers.JobConsumer.as_asgi()),
    re_path(r"", consumers.NotFoundConsumer.as_asgi()),
]
