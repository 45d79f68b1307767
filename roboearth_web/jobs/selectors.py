"""Job reads for the dashboard and the API."""

from django.db.models import QuerySet

from .models import Job


def job_list(*, kind: str | None = None, status: str | None = None, limit: int = 200) -> QuerySet[Job]:
    jobs = Job.objects.select_related("created_by")
    if kind:
        jobs = jobs.filter(kind=kind)
    if status:
        jobs = jobs.filter(status=status)
    return jobs[:limit]


def job_get(*, job_id: int) -> Job:
    return Job.objects.get(pk=job_id)
