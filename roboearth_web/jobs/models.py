"""A job is one background run (planning, simulation, validation) and everything the dashboard shows
about it. Status and progress live here, in our own rows, not only in Celery's result backend: the
in-process mode keeps Celery results per process, and a dashboard must survive worker restarts.

A running job proves it is alive by its heartbeat (written by the process running it every few
seconds); a job whose heartbeat stops is failed by the reaper (``services.jobs_reap``), so no job stays
"running" without a live worker."""

from __future__ import annotations

from django.conf import settings
from django.db import models


class Job(models.Model):
    class Status(models.TextChoices):
        QUEUED = "queued", "Queued"
        RUNNING = "running", "Running"
        SUCCEEDED = "succeeded", "Succeeded"
        FAILED = "failed", "Failed"
        CANCELLED = "cancelled", "Cancelled"

    FINISHED = (Status.SUCCEEDED, Status.FAILED, Status.CANCELLED)

    kind = models.CharField(max_length=64, db_index=True)
    status = models.CharField(max_length=16, choices=Status.choices, default=Status.QUEUED, db_index=True)
    params = models.JSONField(default=dict, blank=True)
    result = models.JSONField(null=True, blank=True)
    error = models.TextField(blank=True)
    progress = models.FloatField(default=0.0, help_text="0..1")
    progress_message = models.CharField(max_length=255, blank=True)
    cancel_requested = models.BooleanField(default=False)
    celery_task_id = models.CharField(max_length=255, blank=True)
    worker = models.CharField(max_length=255, blank=True, help_text="host:pid that ran the job")
    # Slugs of the knowledge-base documents the job reads: who may see the job is who may read them all
    # (the same rule as for the plan runs it makes). Empty: only its creator and staff see it.
    documents = models.JSONField(default=list, blank=True)
    time_limit = models.PositiveIntegerField(null=True, blank=True, help_text="seconds; the worker stops it then")
    attempts = models.PositiveSmallIntegerField(default=0, help_text="runs started (a lost worker's job runs again)")
    heartbeat_at = models.DateTimeField(null=True, blank=True, help_text="last sign of life of the running job")
    created_by = models.ForeignKey(
        settings.AUTH_USER_MODEL, null=True, blank=True, on_delete=models.SET_NULL, related_name="jobs"
    )
    created_at = models.DateTimeField(auto_now_add=True)
    started_at = models.DateTimeField(null=True, blank=True)
    finished_at = models.DateTimeField(null=True, blank=True)

    class Meta:
        ordering = ["-created_at", "-id"]

    def __str__(self) -> str:
        return f"job {self.pk} {self.kind} ({self.status})"

    @property
    def is_finished(self) -> bool:
        return self.status in self.FINISHED

    @property
    def links(self) -> list[list[str]]:
        """[label, url] pairs to what the job made (set by the app that owns the job's kind)."""
        links = (self.result or {}).get("links") if isinstance(self.result, dict) else None
        return [list(link) for link in links or [] if isinstance(link, list | tuple) and len(link) == 2]

    @property
    def shown_result(self):
        """The result as the job's page prints it (its links are buttons there)."""
        if isinstance(self.result, dict) and "links" in self.result:
            return {k: v for k, v in self.result.items() if k != "links"}
        return self.result
