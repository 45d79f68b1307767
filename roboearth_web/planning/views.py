"""Planning pages: which robots can execute a recipe, plan requests, plan runs. Each view reads its
input, calls one selector or service, renders."""
from django.contrib.auth.decorators import login_required
from django.http import Http404, HttpResponse
from django.shortcuts import get_object_or_404, redirect, render
from django.views.decorators.clickjacking import xframe_options_sameorigin
from django.views.decorators.http import require_POST

from planner.deliberation.capabilities import robots_in
from planner.deliberation.namespaces import KNOWROB
from planner.deliberation.pipeline import DEFAULT as DELIBERATION
from roboearth_web.jobs.services import job_create
from roboearth_web.knowledge.models import Document
from roboearth_web.knowledge.selectors import document_get
from roboearth_web.knowledge.permissions import check_can_view

from . import selectors
from .forms import PlanRequestForm
from .models import PlanRun, SimulationRun
from .services import PlanRequestError, plan_run_create


def _choices() -> dict:
    """Robots and environments the knowledge base describes, for the plan form's suggestions."""
    docs = list(Document.objects.filter(kind__in=("robot", "environment"), current_revision__isnull=False))
    kb = DELIBERATION.knowledge(selectors.revision_sources(selectors.import_closure(docs)))
    return {
        "robot_choices": [str(r) for r in robots_in(kb)],
        "environment_choices": [str(e) for e in kb.instances(KNOWROB.SemanticEnvironmentMap)],
    }


def recipe_page(request, slug: str):
    try:
        document = document_get(slug=slug)
    except Document.DoesNotExist:
        raise Http404(f"no document {slug!r}")
    check_can_view(request.user, document)
    feasibility = selectors.recipe_feasibility(document=document)
    first_recipe = next(iter(feasibility), "")
    form = PlanRequestForm(initial={"task": first_recipe})
    return render(request, "planning/recipe.html", {
        "document": document, "feasibility": feasibility, "form": form, **_choices(),
    })


@require_POST
@login_required
def run_create(request):
    form = PlanRequestForm(request.POST)
    error = ""
    if form.is_valid() and "background" in request.POST:
        job = job_create(kind="plan", user=request.user, params={
            "task": form.cleaned_data["task"], "robot": form.cleaned_data["robot"],
            "environment": form.cleaned_data["environment"], "params": form.cleaned_data["params"],
        })
        return redirect("jobs:detail", pk=job.pk)
    if form.is_valid():
        try:
            run = plan_run_create(
                task_iri=form.cleaned_data["task"], robot_iri=form.cleaned_data["robot"],
                environment_iri=form.cleaned_data["environment"], params=form.cleaned_data["params"],
                user=request.user,
            )
        except PlanRequestError as exc:
            error = str(exc)
        else:
            return redirect("planning:run-detail", pk=run.pk)
    return render(request, "planning/run_form.html", {"form": form, "error": error, **_choices()}, status=400)


def run_new(request):
    form = PlanRequestForm(initial={k: request.GET.get(k, "") for k in ("task", "robot", "environment")})
    return render(request, "planning/run_form.html", {"form": form, **_choices()})


def run_list(request):
    return render(request, "planning/run_list.html", {"runs": PlanRun.objects.select_related("created_by")[:200]})


def run_detail(request, pk: int):
    run = get_object_or_404(PlanRun, pk=pk)
    return render(request, "planning/run_detail.html", {"run": run, "tree": run.result.get("tree")})


_DOWNLOADS = {
    "plan.lisp": ("cpl", "text/x-lisp; charset=utf-8"),
    "domain.lisp": ("domain_text", "text/x-lisp; charset=utf-8"),
    "problem.lisp": ("problem_text", "text/x-lisp; charset=utf-8"),
}


def run_download(request, pk: int, name: str):
    run = get_object_or_404(PlanRun, pk=pk)
    if name not in _DOWNLOADS:
        raise Http404(f"no download {name!r}; try one of {', '.join(_DOWNLOADS)}")
    field, content_type = _DOWNLOADS[name]
    text = getattr(run, field)
    if not text:
        raise Http404(f"plan run {pk} has no {name} (the robot could not execute the task or no plan was found)")
    response = HttpResponse(text, content_type=content_type)
    response["Content-Disposition"] = f'attachment; filename="run{pk}-{name}"'
    return response


@require_POST
@login_required
def run_simulate(request, pk: int):
    run = get_object_or_404(PlanRun, pk=pk)
    job = job_create(kind="simulate", user=request.user, params={"plan_run": run.pk})
    return redirect("jobs:detail", pk=job.pk)


def simulation_detail(request, pk: int):
    sim = get_object_or_404(SimulationRun.objects.select_related("plan_run"), pk=pk)
    return render(request, "planning/simulation_detail.html", {"sim": sim})


@xframe_options_sameorigin  # the simulation page shows it in an iframe; the site default is DENY
def simulation_replay(request, pk: int):
    sim = get_object_or_404(SimulationRun, pk=pk)
    if not sim.replay_html:
        raise Http404(f"simulation {pk} has no recording")
    return HttpResponse(sim.replay_html, content_type="text/html; charset=utf-8")
