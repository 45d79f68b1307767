"""Job reads for the dashboard and the job pages: only the jobs the reader may see."""

from __future__ import annotations

from typing import Any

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


# --------------------------------------------------------------------------------------------
# what the dashboard, the job page and their live updates show about a job

# Parameters (IRIs) that say what a job is about; the app that creates a job of a kind puts them in its
# params (planning: the recipe, the robot, the environment).
SUBJECT_PARAMS = (("task", "recipe"), ("robot", "robot"), ("environment", "environment"))


def _subject_iris(job: Job) -> list[tuple[str, str]]:
    params = job.params if isinstance(job.params, dict) else {}
    return [(role, params[key]) for key, role in SUBJECT_PARAMS if isinstance(params.get(key), str) and params[key]]


def subject_labels(jobs: list[Job], user=None) -> dict[str, str]:
    """The labels (``rdfs:label`` from documents ``user`` may read) of what ``jobs`` are about: one query."""
    from roboearth_web.pages.names import iri_labels

    return iri_labels({iri for job in jobs for _, iri in _subject_iris(job)}, user=user)


def job_subjects(job: Job, labels: dict[str, str] | None = None) -> list[dict[str, str]]:
    """[{"role": "recipe", "name": ..., "iri": ...}, ...]: what the job is about, by the names people read
    (``labels`` from ``subject_labels``, else local names)."""
    from roboearth_web.pages.names import iri_name

    return [{"role": role, "name": iri_name(iri, labels), "iri": iri} for role, iri in _subject_iris(job)]


_LABELS = {
    "plan_run": "plan run",
    "simulation_run": "simulation run",
    "sim_time": "simulated time (s)",
    "failed_step": "failed step",
    "executable": "executable",
    "chosen": "chosen plan",
    "verified": "verified in the simulator",
}


def _label(key: str) -> str:
    return _LABELS.get(key, key.replace("_", " "))


def _text(key: str, value: Any) -> str:
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if key == "chosen" and isinstance(value, int):
        return f"plan {value + 1}"
    if isinstance(value, float):
        return f"{value:.2f}"
    if key == "failed_step" and isinstance(value, dict):
        step = value.get("step")
        step_text = "(" + " ".join(map(str, step)) + ")" if isinstance(step, list | tuple) else str(step)
        reason = value.get("reason") or value.get("error") or ""
        return f"{step_text}: {reason}" if reason else step_text
    if isinstance(value, list | tuple):
        return ", ".join(_text(key, v) for v in value) if value else "none"
    if isinstance(value, dict):
        return "; ".join(f"{_label(k)}: {_text(k, v)}" for k, v in value.items())
    return str(value)


def job_result_rows(job: Job) -> list[tuple[str, str]]:
    """The job's result as (label, text) rows for a table; links and the replay are shown apart."""
    result = job.shown_result
    if result is None:
        return []
    if not isinstance(result, dict):
        return [("result", _text("result", result))]
    rows: list[tuple[str, str]] = []
    for key, value in result.items():
        if key == "replay":
            continue
        if isinstance(value, dict) and key != "failed_step":  # one level down: its own rows
            rows.extend((f"{_label(key)}: {_label(k)}", _text(k, v)) for k, v in value.items())
        else:
            rows.append((_label(key), _text(key, value)))
    return rows


def job_replay_url(job: Job) -> str:
    """The recorded replay of the simulation the job ran (a ``"replay"`` URL in its result), or ''."""
    result = job.result if isinstance(job.result, dict) else {}
    replay = result.get("replay")
    return replay if isinstance(replay, str) and replay.startswith("/") else ""


def job_error_shown(job: Job, user) -> str:
    """A job's error as ``user`` may see it: a bug's traceback (server paths, code) is for staff."""
    from .services import INTERNAL_ERROR

    if job.error.startswith(INTERNAL_ERROR) and not getattr(user, "is_staff", False):
        return INTERNAL_ERROR + " (an administrator can see the details on this job's page)"
    return job.error


def job_summary(job: Job, user, labels: dict[str, str] | None = None) -> dict[str, Any]:
    """A job as its page, the dashboard and their live updates show it to ``user`` (who may see it);
    ``labels``: ``subject_labels`` of a list of jobs this one is in (else read for this job)."""
    from django.urls import reverse

    from roboearth_web.knowledge.permissions import can_see_job_worker

    error = job_error_shown(job, user)
    data: dict[str, Any] = {
        "id": job.pk,
        "url": reverse("jobs:detail", args=[job.pk]),
        "kind": job.kind,
        "status": job.status,
        "finished": job.is_finished,
        "progress": job.progress,
        "progress_message": job.progress_message,
        "error": error,
        "result": job.result,
        "result_rows": job_result_rows(job),
        "links": job.links,
        "replay": job_replay_url(job),
        "subjects": job_subjects(job, subject_labels([job], user) if labels is None else labels),
        "created_by": job.created_by.get_username() if job.created_by else None,
        "created_at": job.created_at.isoformat(),
        "started_at": job.started_at.isoformat() if job.started_at else None,
        "finished_at": job.finished_at.isoformat() if job.finished_at else None,
        "attempts": job.attempts,
        "time_limit": job.time_limit,
    }
    if can_see_job_worker(user):
        data["worker"] = job.worker
        data["heartbeat_at"] = job.heartbeat_at.isoformat() if job.heartbeat_at else None
    return data
