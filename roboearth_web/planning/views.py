"""Planning pages: which robots can execute a recipe, plan requests, plan runs and their simulations.
Each view reads its input, calls one selector or service, renders; who may see what is decided by
``roboearth_web.knowledge.permissions`` through the one ``access`` decorator.

Private documents stay private here too: the recipe page and the plan form name only robots and maps
the visitor may read, a plan request that would read a document the user may not read is refused, and
a plan run (with its SHOP2 domain, problem and CRAM plan, all made from the documents it read) and its
simulations are shown only to those who may read every document the run names; to others they do not
exist (404)."""

from __future__ import annotations

from dataclasses import replace

from csp.decorators import csp_replace
from django.conf import settings
from django.contrib.auth.decorators import login_required
from django.http import Http404, HttpRequest, HttpResponse
from django.shortcuts import redirect, render
from django.views.decorators.clickjacking import xframe_options_sameorigin
from django.views.decorators.http import require_POST

from roboearth_web.jobs.services import JobServiceUnavailable
from roboearth_web.jobs.views import unavailable
from roboearth_web.knowledge.models import Document
from roboearth_web.knowledge.permissions import check_can_view_plan_run
from roboearth_web.pages.document_access import Subject, access, document_page
from roboearth_web.pages.page_cache import anonymous_page

from . import learned, selectors, services
from .forms import PlanRequestForm
from .models import PlanRun, SimulationRun
from .services import PlanRequestError

PLAN_RUN = Subject(what="plan run", kwarg="pk", load=selectors.plan_run_get, checks={"view": check_can_view_plan_run})
SIMULATION = Subject(
    what="simulation",
    kwarg="pk",
    load=selectors.simulation_run_get,
    checks={"view": lambda user, sim: check_can_view_plan_run(user, sim.plan_run)},
)


@document_page(needs="view")
def recipe_page(request: HttpRequest, document: Document) -> HttpResponse:
    # the verdicts depend on every robot and annotation document (the knowledge base's stamp) and on the
    # robots' execution reports
    return anonymous_page(
        request,
        "recipe-feasibility",
        f"{document.slug}:{document.current_revision.sha256}:{selectors.execution_report_stamp()}",
        lambda: _recipe_page(request, document),
    )


def _recipe_page(request: HttpRequest, document: Document) -> HttpResponse:
    feasibility = selectors.recipe_feasibility(document=document, user=request.user)
    executed = selectors.execution_report_counts(user=request.user, task_iris=feasibility)
    task = next(iter(feasibility), "")
    options = selectors.plan_form_options(user=request.user, task_iri=task) if request.user.is_authenticated else None
    form = PlanRequestForm(initial={"task": task}, options=options)
    return render(
        request,
        "planning/recipe.html",
        {
            "document": document,
            # each robot's verdict with how often robots executed the recipe ("executed 7 times, 6 succeeded")
            "feasibility": {
                recipe: [replace(row, executed=executed.get((recipe, row.robot_iri))) for row in rows]
                for recipe, rows in feasibility.items()
            },
            "form": form,
            **selectors.plan_form_choices(user=request.user),
        },
    )


@require_POST
@login_required
def run_create(request: HttpRequest) -> HttpResponse:
    options = selectors.plan_form_options(user=request.user, task_iri=request.POST.get("task", "").strip())
    form = PlanRequestForm(request.POST, options=options)
    error = ""
    if form.is_valid():
        try:
            if "background" in request.POST:
                job = services.plan_job_create(user=request.user, **form.request_kwargs())
                return redirect("jobs:detail", pk=job.pk)
            run = services.plan_run_create(user=request.user, **form.request_kwargs())
            return redirect("planning:run-detail", pk=run.pk)
        except PlanRequestError as exc:
            error = form.explain(exc)
        except JobServiceUnavailable as exc:
            return unavailable(request, exc)
    return render(
        request,
        "planning/run_form.html",
        {"form": form, "error": error, **selectors.plan_form_choices(user=request.user)},
        status=400,
    )


def run_new(request: HttpRequest) -> HttpResponse:
    initial = {k: request.GET.get(k, "") for k in ("task", "robot", "environment")}
    options = selectors.plan_form_options(user=request.user, task_iri=initial["task"])
    form = PlanRequestForm(initial=initial, options=options)
    return render(request, "planning/run_form.html", {"form": form, **selectors.plan_form_choices(user=request.user)})


def run_list(request: HttpRequest) -> HttpResponse:
    return render(request, "planning/run_list.html", {"runs": selectors.plan_run_list(user=request.user)})


@access(PLAN_RUN)
def run_detail(request: HttpRequest, run: PlanRun) -> HttpResponse:
    return render(
        request,
        "planning/run_detail.html",
        {
            "run": run,
            "tree": run.result.get("tree"),
            "reports": selectors.execution_report_list(run=run),
            "simulation_model": getattr(settings, "SIMULATION_MODEL", "urdf"),
        },
    )


_DOWNLOADS = {
    "plan.lisp": ("cpl", "text/x-lisp; charset=utf-8"),
    "domain.lisp": ("domain_text", "text/x-lisp; charset=utf-8"),
    "problem.lisp": ("problem_text", "text/x-lisp; charset=utf-8"),
}


@access(PLAN_RUN)
def run_download(request: HttpRequest, run: PlanRun, name: str) -> HttpResponse:
    if name not in _DOWNLOADS:
        raise Http404(f"no download {name!r}; try one of {', '.join(_DOWNLOADS)}")
    field, content_type = _DOWNLOADS[name]
    text = getattr(run, field)
    if not text:
        raise Http404(f"plan run {run.pk} has no {name} (the robot could not execute the task or no plan was found)")
    response = HttpResponse(text, content_type=content_type)
    response["Content-Disposition"] = f'attachment; filename="run{run.pk}-{name}"'
    return response


@require_POST
@login_required
@access(PLAN_RUN)
def run_simulate(request: HttpRequest, run: PlanRun) -> HttpResponse:
    try:
        job = services.simulation_job_create(plan_run=run, user=request.user, model=request.POST.get("model") or None)
    except PlanRequestError as exc:
        return render(request, "planning/run_detail.html", {"run": run, "error": str(exc)}, status=400)
    except JobServiceUnavailable as exc:
        return unavailable(request, exc)
    return redirect("jobs:detail", pk=job.pk)


@access(SIMULATION)
def simulation_detail(request: HttpRequest, sim: SimulationRun) -> HttpResponse:
    facts = learned.simulation_facts_offer(user=request.user, simulation_run=sim)  # saving measured facts
    return render(request, "planning/simulation_detail.html", {"sim": sim, "facts": facts})


@xframe_options_sameorigin  # the simulation page shows it in an iframe; the site default is DENY
@csp_replace(settings.REPLAY_CONTENT_SECURITY_POLICY)  # inline viewer, sandboxed (settings/base.py)
@access(SIMULATION)
def simulation_replay(request: HttpRequest, sim: SimulationRun) -> HttpResponse:
    if not sim.replay_html:
        raise Http404(f"simulation {sim.pk} has no recording")
    return HttpResponse(sim.replay_html, content_type="text/html; charset=utf-8")
