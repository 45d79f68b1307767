"""Plan runs and simulation runs, at once or as background jobs.

A plan request is resolved and checked once, by ``plan_request_resolve``: which document plays each
role (task, robot, environment), which HTN annotation documents and imports are read, and that the user
may read them all. Each IRI is read from the one document that defines it; when several do, the
request names the one it means (``use``), or the recipe's imports decide, or it is refused with the
candidates listed (a copy of a robot under another slug never silently replaces the original). The
answer is a ``PlanRequest`` naming exact revisions: run at once (``plan_run_create``) or handed to a
worker (``plan_job_create``), which reads those revisions and nothing else, and the plan run records
them with their roles.

Background jobs are the planning app's own Celery tasks (``tasks.py``) calling ``jobs``' lifecycle
(``job_create``, ``job_execute``) with this module's work functions.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from django.conf import settings
from django.urls import reverse

from planner.deliberation.errors import DeliberationError
from planner.deliberation.pipeline import DEFAULT as DELIBERATION
from roboearth_web.jobs.models import Job
from roboearth_web.jobs.services import JobError, Progress, job_create
from roboearth_web.knowledge.models import Document, Revision
from roboearth_web.knowledge.overlays import map_overlay_for
from roboearth_web.knowledge.permissions import can_view, run_document_slugs
from roboearth_web.live.publish import live_simulation

from . import selectors
from .models import ExecutionReport, PlanRun, SimulationRun

StageProgress = Callable[[str, dict], None]
ROLES = ("task", "robot", "environment")
_ROLE_NAMES = {"task": "recipe (task)", "robot": "robot", "environment": "environment (map)"}
_STAGES = {"parse": 0.1, "match": 0.3, "compile": 0.4, "plan": 0.5, "cpl": 0.95}


class PlanRequestError(ValueError):
    """A plan request a person must fix (unknown identifier, ambiguous or unreadable knowledge, bad
    parameter). The message never names a document the requester may not read."""


@dataclass(frozen=True)
class PlanRequest:
    """What a plan request reads, decided once: exact revisions, each with its role ("task", "robot",
    "environment", "overlay" (the map's overlay), "annotation" or "import")."""

    task_iri: str
    robot_iri: str
    environment_iri: str
    params: dict[str, str]
    revisions: tuple[tuple[Revision, str], ...]
    user: Any = None

    @property
    def document_slugs(self) -> list[str]:
        return [revision.document.slug for revision, _ in self.revisions]


# --------------------------------------------------------------------------------------------
# resolving a request


def _candidates_text(readable: Sequence[Document], hidden: int) -> str:
    names = ", ".join(d.slug for d in readable)
    others = f" (and {hidden} document(s) you may not read)" if hidden else ""
    return f"{names}{others}" if names else f"{hidden} document(s) you may not read"


def _choose(user, role: str, iri: str, chosen: str, preferred: set[int]) -> Document:
    """The one document that plays ``role`` for ``iri``."""
    candidates = selectors.documents_defining(iri=iri)
    readable = [d for d in candidates if user is None or can_view(user, d)]
    hidden = len(candidates) - len(readable)
    what = _ROLE_NAMES[role]
    if chosen:
        for document in readable:
            if document.slug == chosen:
                return document
        found = f"; documents that define it: {_candidates_text(readable, hidden)}" if candidates else ""
        raise PlanRequestError(f"the {what} document {chosen!r} you chose does not define {iri}{found}")
    if len(readable) == 1:
        return readable[0]
    if not readable:
        if hidden:
            raise PlanRequestError(
                f"{iri} is defined only in {hidden} document(s) you may not read; ask their owners for a viewer role"
            )
        raise PlanRequestError(
            f"no document in the knowledge base defines {iri}; upload the recipe, robot or map that "
            f"defines it, or check the IRI (search the site for its local name)"
        )
    narrowed = [d for d in readable if d.pk in preferred]
    if len(narrowed) == 1:
        return narrowed[0]
    raise PlanRequestError(
        f"{len(readable)} documents define the {what} {iri}: {_candidates_text(readable, hidden)}; "
        f"say which one to read (the {role} document, e.g. {role}={readable[0].slug})"
    )


def _annotations(user, chosen: Sequence[str] | None) -> list[Document]:
    """The HTN annotation documents a request reads: those it names, or every one the user may read.
    Two of them defining the same IRI is an ambiguity, not a silent merge."""
    if chosen is not None:
        wanted = list(dict.fromkeys(s for s in chosen if s))
        found = selectors.documents_by_slug(wanted)
        missing = [s for s in wanted if s not in found or (user is not None and not can_view(user, found[s]))]
        if missing:
            raise PlanRequestError(
                f"no annotation document {', '.join(map(repr, missing))} that you may read; "
                "name annotation documents by their slugs"
            )
        documents = [found[s] for s in wanted]
    else:
        documents = [d for d in selectors.annotation_documents() if user is None or can_view(user, d)]
    shared = selectors.shared_definitions(documents)
    if shared:
        slugs = sorted({s for owners in shared.values() for s in owners})
        example = next(iter(shared))
        raise PlanRequestError(
            f"the HTN annotation documents {', '.join(slugs)} define {len(shared)} IRI(s) more than once "
            f"(e.g. {example} in {', '.join(shared[example])}); say which annotation documents to read"
        )
    return documents


def parse_use(items: Iterable[str]) -> dict[str, Any]:
    """``["robot=amigo", "annotation=htn-common htn-cob3-4"]`` -> the ``use`` of ``plan_request_resolve``
    (one parser for the plan form and the ``plan`` command). Blank items are skipped; annotation lines add up."""
    use: dict[str, Any] = {}
    for position, item in enumerate(items, start=1):
        if not item.strip():
            continue
        role, sep, value = (part.strip() for part in item.partition("="))
        if not sep or not value or role not in (*ROLES, "annotation"):
            raise PlanRequestError(
                f"document choice {position} {item.strip()!r}: expected ROLE=SLUG with ROLE one of "
                "task, robot, environment, annotation (e.g. robot=amigo)"
            )
        if role == "annotation":
            use.setdefault("annotation", []).extend(value.replace(",", " ").split())
        else:
            use[role] = value
    return use


def plan_request_resolve(
    *,
    task_iri: str,
    robot_iri: str,
    environment_iri: str,
    params: Mapping[str, str] | None = None,
    user=None,
    use: Mapping[str, Any] | None = None,
) -> PlanRequest:
    """Decide and check what a plan request reads (``PlanRequestError`` when it cannot be planned).

    ``use``: explicit choices, ``{"task": slug, "robot": slug, "environment": slug, "annotation":
    [slugs]}``, each optional. With ``user`` (the site, jobs) only knowledge the user may read takes part:
    others' private documents are never candidates, and a request whose documents import one the user
    may not read is refused. Without it (the ``plan`` command, run by an operator) everything is read."""
    use = dict(use or {})
    unknown = sorted(set(use) - {*ROLES, "annotation"})
    if unknown:
        raise PlanRequestError(f"unknown role(s) {', '.join(unknown)}; use task, robot, environment or annotation")
    iris = {"task": task_iri, "robot": robot_iri, "environment": environment_iri}
    task_doc = _choose(user, "task", task_iri, str(use.get("task") or ""), set())
    # a recipe that imports one of the robots or maps defining an IRI decides which one it means
    preferred = selectors.imported_documents([task_doc])
    chosen = {"task": task_doc}
    for role in ("robot", "environment"):
        chosen[role] = _choose(user, role, iris[role], str(use.get(role) or ""), preferred)
    annotation_choice = use.get("annotation")
    if isinstance(annotation_choice, str):
        annotation_choice = [s.strip() for s in annotation_choice.replace(",", " ").split()]
    annotations = _annotations(user, annotation_choice)

    roles: dict[int, str] = {}
    for role in ROLES:
        roles.setdefault(chosen[role].pk, role)
    for document in annotations:
        roles.setdefault(document.pk, "annotation")
    named = list(dict.fromkeys([chosen[r] for r in ROLES] + annotations))
    # the map's overlay (facts measured and derived since it was written) is read with it (overlays.py)
    overlay = map_overlay_for(chosen["environment"])
    if overlay is not None and overlay not in named and (user is None or can_view(user, overlay)):
        roles.setdefault(overlay.pk, "overlay")
        named.append(overlay)
    revisions = selectors.import_closure(named)
    if user is not None:
        private = [r for r in revisions if not can_view(user, r.document)]
        if private:
            raise PlanRequestError(
                f"the documents you named import {len(private)} private document(s) you may not read; "
                "ask their owners for a viewer role"
            )
    return PlanRequest(
        task_iri=task_iri,
        robot_iri=robot_iri,
        environment_iri=environment_iri,
        params=dict(params or {}),
        revisions=tuple((r, roles.get(r.document_id, "import")) for r in revisions),
        user=user,
    )


# --------------------------------------------------------------------------------------------
# plan runs


def plan_request_run(
    request: PlanRequest, *, progress: StageProgress | None = None, time_limit: float | None = 60.0
) -> PlanRun:
    """Run the deliberation pipeline on exactly the request's revisions and store the run. "The robot
    cannot" and "no plan" are stored results; input errors raise ``PlanRequestError`` and store nothing."""
    revisions = [r for r, _ in request.revisions]
    try:
        result = DELIBERATION.instantiate(
            request.task_iri,
            request.robot_iri,
            request.environment_iri,
            selectors.revision_sources(revisions),
            params=request.params,
            progress=progress,
            time_limit=time_limit,
        )
    except DeliberationError as exc:
        raise PlanRequestError(str(exc)) from exc
    user = request.user
    return PlanRun.objects.create(
        task_iri=result.task,
        robot_iri=result.robot,
        environment_iri=result.environment,
        params=request.params,
        revisions=[
            {"slug": r.document.slug, "number": r.number, "sha256": r.sha256, "role": role}
            for r, role in request.revisions
        ],
        executable=result.executable,
        missing=list(result.report.missing),
        result=result.to_dict() | {"tree": result.tree},
        domain_text=result.domain_text,
        problem_text=result.problem_text,
        cpl=result.cpl,
        created_by=user if getattr(user, "pk", None) else None,
    )


def plan_run_create(
    *, progress: StageProgress | None = None, time_limit: float | None = 60.0, **request: Any
) -> PlanRun:
    """Plan now. ``request``: the keyword arguments of ``plan_request_resolve`` (task_iri, robot_iri,
    environment_iri, params, user, use), which decides and checks what is read."""
    return plan_request_run(plan_request_resolve(**request), progress=progress, time_limit=time_limit)


def plan_job_create(
    *, time_limit: int | None = None, verify: bool = False, max_replans: Any = None, **request: Any
) -> Job:
    """Resolve and check the request now (``PlanRequestError``; ``request`` as for ``plan_run_create``),
    then plan it in the background on the revisions resolved here. ``verify``: a "plan-and-verify" job,
    which then simulates the chosen plan, and on a failure replans from what was observed (up to
    ``max_replans`` times, default 3, 0: never) or tries the next plan, until one succeeds
    (``simulator.monitoring.verify_plans``). Raises ``JobServiceUnavailable`` when no worker can be reached."""
    from .tasks import plan_task

    replans = replan_limit(max_replans)
    resolved = plan_request_resolve(**request)
    return job_create(
        kind="plan-and-verify" if verify else "plan",
        task=plan_task,
        user=resolved.user,
        documents=resolved.document_slugs,
        time_limit=time_limit,
        params={
            "task": resolved.task_iri,
            "robot": resolved.robot_iri,
            "environment": resolved.environment_iri,
            "params": resolved.params,
            "read": [[r.pk, role] for r, role in resolved.revisions],
            "verify": bool(verify),
            "max_replans": replans,
        },
    )


def _stage_reporter(progress: Progress) -> StageProgress:
    def report(stage: str, info: dict) -> None:
        nodes = info.get("nodes_expanded")
        progress(_STAGES.get(stage, 0.5), f"{stage}: {nodes} nodes expanded" if nodes is not None else stage)

    return report


def plan_job_work(job: Job, progress: Progress) -> dict[str, Any]:
    """The "plan" job, in a worker: the revisions resolved at submit, not checked again."""
    params = job.params
    read = [(int(pk), str(role)) for pk, role in params.get("read") or []]
    revisions = {r.pk: r for r in selectors.revisions_by_pk([pk for pk, _ in read])}
    if len(revisions) != len(read):
        raise JobError("a document revision this plan request was to read is gone; submit the request again")
    request = PlanRequest(
        task_iri=params["task"],
        robot_iri=params["robot"],
        environment_iri=params["environment"],
        params=dict(params.get("params") or {}),
        revisions=tuple((revisions[pk], role) for pk, role in read),
        user=job.created_by,
    )
    try:
        run = plan_request_run(request, progress=_stage_reporter(progress))
    except PlanRequestError as exc:
        raise JobError(str(exc)) from exc
    result: dict[str, Any] = {
        "plan_run": run.pk,
        "executable": run.executable,
        "plans": len(run.plans),
        "chosen": run.chosen,
        "missing": run.missing,
        "links": [["Open the plan run", reverse("planning:run-detail", args=[run.pk])]],
    }
    if params.get("verify") and run.plans:
        result["verification"] = _verify(run, job, progress)
        if "simulation_run" in result["verification"]:
            sim_url = reverse("planning:simulation-detail", args=[result["verification"]["simulation_run"]])
            result["links"].append(["Open the verifying simulation", sim_url])
            result["replay"] = reverse("planning:simulation-replay", args=[result["verification"]["simulation_run"]])
    return result


def _verify(run: PlanRun, job: Job, progress: Progress) -> dict[str, Any]:
    """Plan and verify, within the plan job (``plan_run_verify``)."""
    return plan_run_verify(
        run,
        user=job.created_by,
        max_replans=job.params.get("max_replans"),
        progress=progress,
        live=lambda: live_simulation(job),
    )


def plan_run_verify(
    run: PlanRun,
    *,
    user=None,
    max_replans: Any = None,
    progress: Progress | None = None,
    live: Callable[[], Any] | None = None,
) -> dict[str, Any]:
    """Plan and verify a plan run: ``simulator.monitoring.verify_plans`` (the loop: the chosen plan, on a
    failure a replan from what was observed or the next plan, until one succeeds) with each attempt
    executed and stored at once as a simulation run here, so nothing is lost if the job dies later. The
    answer says "verified in simulation" with the simulated duration, or why no plan could be verified;
    a plan that cannot be simulated (a robot without a simulator model) is reported, not raised. The plan
    job (``verify``) and ``manage.py plan --verify`` call it."""
    from simulator.monitoring import verify_plans

    limit = replan_limit(max_replans)
    sims: list[SimulationRun] = []

    def attempt(index: int) -> _StoredAttempt:
        def report(k: int, n: int, step) -> None:
            if progress is not None:
                where = f"plan {index + 1}, step {k} of {n}"
                progress(0.95 + 0.05 * (k - 1) / max(n, 1), f"verifying: {where}: ({' '.join(map(str, step))})")

        sim = simulation_run_create(
            plan_run=run,
            plan_index=index,
            progress=report,
            user=user,
            live=live() if live is not None and not sims else None,
            max_replans=limit,
        )
        sims.append(sim)
        return _StoredAttempt(sim)

    try:
        plans = [p["steps"] for p in run.plans]
        verification = verify_plans("", "", plans, chosen=run.chosen, max_replans=limit, attempt=attempt)
    except PlanRequestError as exc:
        return {"verified": False, "error": str(exc), "mark": "not verified", "reason": str(exc)}
    data = verification.to_dict()
    for tried, sim in zip(data["attempts"], sims):
        tried["simulation_run"] = sim.pk
    last = sims[-1] if sims else None
    if last is not None:
        data["simulation_run"] = last.pk
        data["failed_step"] = None if last.success else last.report.get("failed_step")
        for sim in sims:  # each simulation page shows the verdict of the whole verification
            sim.report["verification"] = data | {"this_attempt": sim.pk}
            sim.save(update_fields=["report"])
    return data


@dataclass
class _StoredAttempt:
    """A stored simulation run as ``verify_plans`` sees an attempt."""

    sim: SimulationRun

    @property
    def success(self) -> bool:
        return bool(self.sim.success)

    @property
    def sim_time(self) -> float:
        return float(self.sim.report.get("sim_time") or 0.0)

    @property
    def outcome(self) -> str:
        return "succeeded" if self.sim.success else "failed"

    @property
    def reason(self) -> str:
        return str((self.sim.report.get("monitoring") or {}).get("reason") or "")

    @property
    def replans(self) -> int:
        return int((self.sim.report.get("monitoring") or {}).get("replans") or 0)

    def to_dict(self) -> dict[str, Any]:
        return dict(self.sim.report.get("monitoring") or {})


def replan_limit(value: Any) -> int:
    """How often a simulation may replan after a failed step: ``None`` the default (3), 0 never; a
    negative or non-whole number is a ``PlanRequestError``."""
    from planner.deliberation.replanning import ReplanError, check_replan_limit
    from simulator.monitoring import DEFAULT_REPLANS

    try:
        return check_replan_limit(DEFAULT_REPLANS if value is None or value == "" else value)
    except ReplanError as exc:
        raise PlanRequestError(str(exc)) from exc


def _replanner(plan_run: PlanRun, limit: int):
    """Replanning on exactly the knowledge the plan run read; None when there is nothing to replan
    with (limit 0, or revisions that are gone)."""
    from planner.deliberation.replanning import Replanner

    if limit == 0:
        return None
    revisions = []
    for read in plan_run.revisions:
        revision = Revision.objects.filter(document__slug=read["slug"], number=read["number"]).first()
        if revision is None:
            return None
        revisions.append(revision)
    try:
        return Replanner(
            plan_run.task_iri,
            plan_run.robot_iri,
            plan_run.environment_iri,
            selectors.revision_sources(revisions),
            params=plan_run.params,
            deliberation=DELIBERATION,
        )
    except DeliberationError:
        return None


# --------------------------------------------------------------------------------------------
# simulation runs


def _environment_revision(plan_run: PlanRun) -> Revision:
    revision = selectors.plan_run_revision(run=plan_run, role="environment", iri=plan_run.environment_iri)
    if revision is None:
        raise PlanRequestError(f"plan run {plan_run.pk} read no document that defines {plan_run.environment_iri}")
    return revision


SIMULATION_MODELS = ("urdf", "box")


def simulation_model(model: str | None) -> str:
    """``model``, or the site's default (``settings.SIMULATION_MODEL``); anything but "urdf" or "box"
    is refused."""
    model = model or getattr(settings, "SIMULATION_MODEL", "urdf")
    if model not in SIMULATION_MODELS:
        raise PlanRequestError(f"model must be one of {', '.join(SIMULATION_MODELS)}, not {model!r}")
    return model


def simulation_robot(plan_run: PlanRun, model: str | None = None):
    """What the simulator runs a plan run's robot on: with ``model`` "urdf" (the default,
    ``settings.SIMULATION_MODEL``), the URDF the robot's document names (``core:urdfModel``, as
    ``urdf2srdl`` writes it), found in the corpus' robots folder with its meshes; with "box", or when the
    document names none that is found, the project's stand-in model of the robot, by name. The run's
    report says which model ran."""
    from planner.owl.names import local_name
    from roboearth_web.knowledge.corpus import CorpusNotFound, robots_dir
    from roboearth_web.knowledge.services import revision_graph
    from simulator.srdl_reader import find_urdf, srdl_urdf_model

    model = simulation_model(model)
    name = local_name(plan_run.robot_iri)
    if model == "box":
        return name
    revision = selectors.plan_run_revision(run=plan_run, role="robot", iri=plan_run.robot_iri)
    urdf = srdl_urdf_model(revision_graph(revision, slug=revision.document.slug)) if revision else None
    if not urdf:
        return name
    try:
        folder = robots_dir()
    except CorpusNotFound:
        return name
    return find_urdf(urdf, [folder]) or name


def _simulation_index(plan_run: PlanRun, plan_index: int | None) -> int:
    if not plan_run.plans:
        raise PlanRequestError(f"plan run {plan_run.pk} has no plan to simulate")
    index = plan_run.chosen if plan_index is None else int(plan_index)
    if not 0 <= index < len(plan_run.plans):
        raise PlanRequestError(f"plan run {plan_run.pk} has plans 1..{len(plan_run.plans)}, not {index + 1}")
    return index


def simulation_run_create(
    *,
    plan_run: PlanRun,
    plan_index: int | None = None,
    user=None,
    progress: Callable[[int, int, tuple], None] | None = None,
    live=None,
    max_replans: Any = None,
    model: str | None = None,
) -> SimulationRun:
    """Execute plan ``plan_index`` (default: the chosen one) of ``plan_run`` in PyBullet on the exact
    environment revision it was planned on, and store the outcome. A plan that fails in simulation is a
    stored result; a plan that cannot be simulated at all (no plan, a robot without a simulator model)
    raises ``PlanRequestError``. Execution is monitored (``simulator.monitoring.execute_monitored``): a
    failed step is replanned from what was observed, on the knowledge the plan run read, up to
    ``max_replans`` times (default 3, 0: never); the report's ``monitoring`` lists the original plan,
    each failure with its reason, each new plan and the outcome, in order."""
    from simulator.errors import SimulatorError
    from simulator.execution import RunOptions
    from simulator.learned_facts import resting_sightings
    from simulator.monitoring import execute_monitored
    from simulator.replay import write_replay_html

    from .learned import plan_run_semantic_map

    index = _simulation_index(plan_run, plan_index)
    revision = _environment_revision(plan_run)
    limit = replan_limit(max_replans)
    try:
        monitored = execute_monitored(
            plan_run_semantic_map(plan_run, revision),  # + overlay (learned.py)
            simulation_robot(plan_run, model),  # its URDF, or the stand-in model
            [tuple(s) for s in plan_run.plans[index]["steps"]],
            replanner=_replanner(plan_run, limit),
            max_replans=limit,
            options=RunOptions(
                progress=progress,
                **(live.callbacks() if live is not None else {}),  # the live viewer (roboearth_web/live)
            ),
            plan_label=f"plan {index + 1} of {len(plan_run.plans)}",
        )
        report = monitored.report
    except SimulatorError as exc:
        raise PlanRequestError(f"cannot simulate plan run {plan_run.pk}: {exc}") from exc
    finally:
        if live is not None:
            live.close()
    return SimulationRun.objects.create(
        plan_run=plan_run,
        plan_index=index,
        success=monitored.success,
        report=report.to_dict()
        | {"perceived": resting_sightings(report)}  # what learned facts read
        | {"monitoring": monitored.to_dict(), "failed_step": _failed_step(report)},
        replay_html=write_replay_html(report.recording, title=f"Plan run {plan_run.pk}, plan {index + 1}")
        if report.recording is not None
        else "",
        created_by=user if getattr(user, "pk", None) else None,
    )


def _failed_step(report) -> dict[str, Any] | None:
    """The failed step that ended a run (not one a new plan recovered from), as the report stores it."""
    step = report.failed_step
    return step.to_dict() if step is not None else None


def simulation_job_create(
    *,
    plan_run: PlanRun,
    plan_index: int | None = None,
    user=None,
    time_limit: int | None = None,
    max_replans: Any = None,
    model: str | None = None,
) -> Job:
    """Simulate a plan run's plan in the background; who may see the job is who may see the run (the
    caller checked that ``user`` may). Refuses at once what cannot be simulated (``PlanRequestError``).
    ``max_replans``: how often a failed step may be replanned (default 3, 0: never; negative: refused).
    ``model``: "urdf" (the robot's own URDF, the default) or "box" (the faster stand-in)."""
    from .tasks import simulate_task

    index = _simulation_index(plan_run, plan_index)
    replans = replan_limit(max_replans)
    model = simulation_model(model)
    _environment_revision(plan_run)
    return job_create(
        kind="simulate",
        task=simulate_task,
        user=user,
        documents=run_document_slugs(plan_run),
        time_limit=time_limit,
        params={
            "plan_run": plan_run.pk,
            "plan_index": index,
            "max_replans": replans,
            "model": model,
            "task": plan_run.task_iri,
            "robot": plan_run.robot_iri,
            "environment": plan_run.environment_iri,
        },
    )


def simulation_job_work(job: Job, progress: Progress) -> dict[str, Any]:
    """The "simulate" job, in a worker."""
    try:
        plan_run = selectors.plan_run_get(int(job.params.get("plan_run", 0)))
    except (PlanRun.DoesNotExist, ValueError, TypeError):
        raise JobError(f"no plan run {job.params.get('plan_run')!r} to simulate") from None

    def report(k: int, n: int, step) -> None:
        progress((k - 1) / max(n, 1), f"step {k} of {n}: ({' '.join(map(str, step))})")

    try:
        sim = simulation_run_create(
            plan_run=plan_run,
            plan_index=job.params.get("plan_index"),
            progress=report,
            user=job.created_by,
            live=live_simulation(job),
            max_replans=job.params.get("max_replans"),
            model=job.params.get("model"),
        )
    except PlanRequestError as exc:
        raise JobError(str(exc)) from exc
    failed = sim.report.get("failed_step")
    return {
        "simulation_run": sim.pk,
        "plan_run": plan_run.pk,
        "success": sim.success,
        "sim_time": sim.report["sim_time"],
        "failed_step": failed,
        "replay": reverse("planning:simulation-replay", args=[sim.pk]),
        "links": [
            ["Open the simulation and its replay", reverse("planning:simulation-detail", args=[sim.pk])],
            ["Open the plan run", reverse("planning:run-detail", args=[plan_run.pk])],
        ],
    }


# --------------------------------------------------------------------------------------------
# execution reports (a robot's own execution of a plan)

REPORT_MAX_STEPS = 1000
REPORT_MAX_FACTS = 1000
STEP_OUTCOMES = ("succeeded", "failed", "skipped")


class ReportError(PlanRequestError):
    """An execution report that cannot be stored as given; ``field`` names the part to fix."""

    def __init__(self, message: str, *, field: str) -> None:
        super().__init__(message)
        self.field = field


def execution_report_create(
    *,
    plan_run: PlanRun,
    steps: Sequence[Mapping[str, Any]],
    observed_facts: Sequence[Sequence[str]] = (),
    plan_index: int | None = None,
    outcome: str | None = None,
    notes: str = "",
    user=None,
) -> ExecutionReport:
    """Store how the robot's execution of plan ``plan_index`` (default: the chosen one) of ``plan_run``
    went. ``steps``: ``{"step": n (1-based, in the plan), "outcome": "succeeded"|"failed"|"skipped",
    "duration": seconds, "failure_reason": text}``, each step at most once; a failed step says why.
    ``outcome`` when omitted: succeeded when every step of the plan is reported succeeded. Raises
    ``ReportError`` (nothing stored) for a report that does not fit the plan; the caller checked that
    ``user`` may see the run and validated shapes and sizes."""
    if not plan_run.plans:
        raise ReportError(f"plan run {plan_run.pk} has no plan, so there is no execution to report", field="plan_index")
    index = plan_run.chosen if plan_index is None else int(plan_index)
    if not 0 <= index < len(plan_run.plans):
        raise ReportError(
            f"plan run {plan_run.pk} has plans 0..{len(plan_run.plans) - 1} (0-based), not {index}", field="plan_index"
        )
    actions = plan_run.plans[index]["steps"]
    if not steps:
        raise ReportError("report at least one step", field="steps")
    if len(steps) > min(REPORT_MAX_STEPS, len(actions)):
        raise ReportError(f"plan {index} has {len(actions)} steps; the report has {len(steps)}", field="steps")
    if len(observed_facts) > REPORT_MAX_FACTS:
        raise ReportError(
            f"at most {REPORT_MAX_FACTS} observed facts, not {len(observed_facts)}", field="observed_facts"
        )
    stored, seen = [], set()
    for position, step in enumerate(steps, start=1):
        number = int(step["step"])
        where = f"steps[{position - 1}]"
        if not 1 <= number <= len(actions):
            raise ReportError(f"{where}: plan {index} has steps 1..{len(actions)}, not {number}", field="steps")
        if number in seen:
            raise ReportError(f"{where}: step {number} is reported twice", field="steps")
        seen.add(number)
        if step["outcome"] not in STEP_OUTCOMES:
            raise ReportError(f"{where}: outcome must be one of {', '.join(STEP_OUTCOMES)}", field="steps")
        reason = str(step.get("failure_reason") or "")
        if step["outcome"] == "failed" and not reason.strip():
            raise ReportError(f"{where}: step {number} failed; say why in failure_reason", field="steps")
        stored.append(
            {
                "step": number,
                "action": list(actions[number - 1]),
                "outcome": step["outcome"],
                "duration": float(step["duration"]),
                "failure_reason": reason,
            }
        )
    stored.sort(key=lambda s: s["step"])
    all_succeeded = len(seen) == len(actions) and all(s["outcome"] == "succeeded" for s in stored)
    if outcome is None:
        outcome = ExecutionReport.Outcome.SUCCEEDED if all_succeeded else ExecutionReport.Outcome.FAILED
    elif outcome == ExecutionReport.Outcome.SUCCEEDED and any(s["outcome"] == "failed" for s in stored):
        raise ReportError("the report says succeeded but a step failed; say failed, or fix the step", field="outcome")
    elif outcome not in ExecutionReport.Outcome.values:
        raise ReportError(f"outcome must be one of {', '.join(ExecutionReport.Outcome.values)}", field="outcome")
    return ExecutionReport.objects.create(
        plan_run=plan_run,
        plan_index=index,
        task_iri=plan_run.task_iri,
        robot_iri=plan_run.robot_iri,
        outcome=outcome,
        steps=stored,
        observed_facts=[list(map(str, fact)) for fact in observed_facts],
        duration=round(sum(s["duration"] for s in stored), 6),
        notes=notes,
        created_by=user if getattr(user, "pk", None) else None,
    )
