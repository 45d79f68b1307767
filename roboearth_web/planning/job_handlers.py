"""The "plan" job: a plan run in the background, with the pipeline's stages as progress."""
from roboearth_web.jobs.handlers import JobError, register

from .services import PlanRequestError, plan_run_create

_STAGES = {"parse": 0.1, "match": 0.3, "compile": 0.4, "plan": 0.5, "cpl": 0.95}


@register("plan")
def plan_job(params: dict, progress) -> dict:
    missing = [k for k in ("task", "robot", "environment") if not params.get(k)]
    if missing:
        raise JobError("a plan job needs " + ", ".join(missing))

    def report(stage: str, info: dict) -> None:
        nodes = info.get("nodes_expanded")
        progress(_STAGES.get(stage, 0.5), f"{stage}: {nodes} nodes expanded" if nodes is not None else stage)

    try:
        run = plan_run_create(task_iri=params["task"], robot_iri=params["robot"],
                              environment_iri=params["environment"], params=params.get("params") or {},
                              progress=report)
    except PlanRequestError as exc:
        raise JobError(str(exc)) from exc
    return {"plan_run": run.pk, "executable": run.executable, "plans": len(run.plans), "chosen": run.chosen,
            "missing": run.missing}
