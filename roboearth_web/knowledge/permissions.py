"""Who may do what with a document, and with what is made from documents (plan runs, jobs).

Anonymous people read public documents; viewers also read private ones; editors and owners
write; owners (and the document's ``owner``) manage roles. Superusers may do everything, because
the admin site must be able to repair anything.
"""

from __future__ import annotations

from collections.abc import Iterable

from django.core.exceptions import PermissionDenied

from .models import Document, DocumentRole

_WRITE_ROLES = ("owner", "editor")


def role_of(user, document: Document) -> str | None:
    """The user's role on the document: "owner", "editor", "viewer" or None."""
    if user is None or not user.is_authenticated:
        return None
    if document.owner_id == user.pk:
        return "owner"
    cache = getattr(document, "_role_cache", None)
    if cache is None:
        cache = document._role_cache = {}
    if user.pk not in cache:
        cache[user.pk] = (
            DocumentRole.objects.filter(document=document, user=user).values_list("role", flat=True).first()
        )
    return cache[user.pk]


def can_view(user, document: Document) -> bool:
    if document.is_public:
        return True
    return bool(user is not None and user.is_authenticated and (user.is_superuser or role_of(user, document)))


def can_edit(user, document: Document) -> bool:
    if user is None or not user.is_authenticated:
        return False
    return user.is_superuser or role_of(user, document) in _WRITE_ROLES


def can_admin(user, document: Document) -> bool:
    if user is None or not user.is_authenticated:
        return False
    return user.is_superuser or role_of(user, document) == "owner"


def check_can_view(user, document: Document) -> None:
    if not can_view(user, document):
        raise PermissionDenied(f"document {document.slug!r} is private; ask its owner for a viewer role")


def check_can_edit(user, document: Document) -> None:
    if not can_edit(user, document):
        if user is None or not user.is_authenticated:
            raise PermissionDenied("log in to change documents")
        raise PermissionDenied(f"you may not change {document.slug!r}; ask its owner for an editor role")


def check_can_admin(user, document: Document) -> None:
    if not can_admin(user, document):
        raise PermissionDenied(f"only owners of {document.slug!r} may manage its roles")


# --------------------------------------------------------------------------------------------
# What is made from documents (plan runs, their simulations, jobs): visible to whoever may read every
# document it read. Duck-typed (a run has ``revisions``, a job ``documents`` and ``created_by_id``), so
# the knowledge base does not import the apps that build on it. Refusals are 404s elsewhere: whether a
# private run or job exists is not told.


def readable_slugs(user, slugs: Iterable[str]) -> set[str]:
    """The slugs among ``slugs`` of documents ``user`` may read (``can_view``), in at most two queries. A
    slug of no document is not readable."""
    wanted = {s for s in slugs if s}
    if not wanted:
        return set()
    rows = list(Document.objects.filter(slug__in=wanted).values_list("slug", "is_public", "owner_id"))
    if user is not None and user.is_authenticated and user.is_superuser:
        return {slug for slug, _, _ in rows}
    readable = {slug for slug, public, _ in rows if public}
    if user is not None and user.is_authenticated:
        readable |= {slug for slug, _, owner in rows if owner == user.pk}
        hidden = {slug for slug, _, _ in rows} - readable
        if hidden:
            readable |= set(
                DocumentRole.objects.filter(user=user, document__slug__in=hidden).values_list(
                    "document__slug", flat=True
                )
            )
    return readable


def run_document_slugs(run) -> set[str]:
    """The slugs of the documents a plan run read (its ``revisions``)."""
    return {r["slug"] for r in run.revisions or [] if isinstance(r, dict) and r.get("slug")}


def can_view_plan_run(user, run, *, readable: set[str] | None = None) -> bool:
    """A plan run shows (and its downloads contain) the knowledge of every document it read."""
    if user is not None and user.is_authenticated and user.is_superuser:
        return True
    slugs = run_document_slugs(run)
    return slugs <= (readable if readable is not None else readable_slugs(user, slugs))


def can_view_job(user, job, *, readable: set[str] | None = None) -> bool:
    """A job on knowledge-base documents: as the plan runs it makes (every document readable). A job on
    no document (an OWL text to check): its creator and staff."""
    if user is not None and user.is_authenticated and user.is_superuser:
        return True
    slugs = set(job.documents or [])
    if slugs:
        return slugs <= (readable if readable is not None else readable_slugs(user, slugs))
    return bool(
        user is not None
        and user.is_authenticated
        and (user.is_staff or (job.created_by_id is not None and job.created_by_id == user.pk))
    )


def can_see_job_worker(user) -> bool:
    """Which host and process ran a job is for operators."""
    return bool(user is not None and user.is_authenticated and (user.is_staff or user.is_superuser))


def can_cancel_job(user, job) -> bool:
    """Who started a job may cancel it, and so may staff (an operator stopping a runaway job), if they
    may see it."""
    return bool(
        user is not None
        and user.is_authenticated
        and (user.is_staff or user.is_superuser or (job.created_by_id is not None and job.created_by_id == user.pk))
        and can_view_job(user, job)
    )


def visible_plan_runs(user, runs: list) -> list:
    readable = readable_slugs(user, {slug for run in runs for slug in run_document_slugs(run)})
    return [run for run in runs if can_view_plan_run(user, run, readable=readable)]


def visible_jobs(user, jobs: list) -> list:
    readable = readable_slugs(user, {slug for job in jobs for slug in job.documents or []})
    return [job for job in jobs if can_view_job(user, job, readable=readable)]


def check_can_view_plan_run(user, run) -> None:
    if not can_view_plan_run(user, run):
        raise PermissionDenied("this plan run was made from documents you may not read")


def check_can_view_job(user, job) -> None:
    if not can_view_job(user, job):
        raise PermissionDenied("this job reads documents you may not read")
