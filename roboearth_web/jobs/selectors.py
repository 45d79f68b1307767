"""Job reads for the dashboard and the job pages: only the jobs the reader may see."""

from __future__ import annotations

from roboearth_web.knowledge.permissions import visible_jobs

from .models import Job


def job_list(*, user, kind: str | None = None, status: str | None = None, limit: int = 200) -> list[Job]:
    """The most recent jobs (at most ``limit`` are looked at) that ``user`` may see."""
    jobs = Job.objects.select_related("created_by")
    if kind:
        jobs = jobs.filter(kind=kind)
    if status:
        jobs = jobs.filter(status=status)
    return visible_jobs(user, list(jobs[:limit]))


def job_get(pk: int) -> Job:
    """The job ``pk`` (``Job.DoesNotExist`` when there is none); who may see it is the caller's check."""
    return Job.objects.select_related("created_by").get(pk=pk)
