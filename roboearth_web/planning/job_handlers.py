"""The "plan" job: a plan run in the background, with the pipeline's stages as progress."""

from roboearth_web.jobs.handlers import JobError, register

from .services import PlanRequestError, plan_run_create

_STAGES = {"parse": 0.1, "match": 0.3, "compile": 0.4, "plan": 0.5, "cpl": 0.95}


@register("plan")
def plan_job(params: dict, progress, user=None) -> dict:
    missing = [k for k in ("task", "robot", "environment") if not params.get(k)]
    if missing:
        raise JobError("a plan job needs " + ", ".join(missing))

    def report(stage: str, info: dict) -> None:
        nodes = info.get("nodes_expanded")
        progress(_STAGES.get(stage, 0.5), f"{stage}: {nodes} nodes expanded" if nodes is not None else stage)

    try:
        run = plan_run_create(
            task_iri=params["task"],
            robot_iri=params["robot"],
            environment_iri=params["environment"],
            params=params.get("params") or {},
            progress=report,
            user=user,
        )
    except PlanRequestError as exc:
        raise JobError(str(exc)) from exc
    return {
        "plan_run": run.pk,
        "executable": run.executable,
        "plans": len(run.plans),
        "chosen": run.chosen,
        "missing": run.missing,
    }


@register("simulate")
def simulate_job(params: dict, progress, user=None) -> dict:
    from .models import PlanRun
    from .simulation import simulation_run_create

    try:
        plan_run = PlanRun.objects.get(pk=int(params.get("plan_run", 0)))
    except (PlanRun.DoesNotExist, ValueError, TypeError):
        raise JobError(f"no plan run {params.get('plan_run')!r} to simulate") from None

    def report(k: int, n: int, step) -> None:
        progress((k - 1) / max(n, 1), f"step {k} of {n}: ({' '.join(map(str, step))})")

    try:
        sim = simulation_run_create(plan_run=plan_run, plan_index=params.get("plan_index"), progress=report, user=user)
    except PlanRequestError as exc:
        raise JobError(str(exc)) from exc
    failed = next((s for s in sim.report["steps"] if s["outcome"] == "failed"), None)
    return {
        "simulation_run": sim.pk,
        "plan_run": plan_run.pk,
        "success": sim.success,
        "sim_time": sim.report["sim_time"],
        "failed_step": failed,
    }
