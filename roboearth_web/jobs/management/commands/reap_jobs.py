"""python manage.py reap_jobs: fail every running job whose worker is gone (no heartbeat for
JOBS_HEARTBEAT_TIMEOUT seconds, or its process on this host no longer exists). The dashboard, the job
pages, every worker at start and every running job do the same; this is for cron or an operator."""

from __future__ import annotations

from django.core.management.base import BaseCommand

from roboearth_web.jobs.services import jobs_reap


class Command(BaseCommand):
    help = "Fail the running jobs whose worker is gone (lost heartbeat or dead process)."

    def handle(self, *args, **opts):
        reaped = jobs_reap()
        if reaped:
            self.stdout.write(f"failed {len(reaped)} job(s) whose worker was gone: " + ", ".join(map(str, reaped)))
        else:
            self.stdout.write("no running job without a live worker")
