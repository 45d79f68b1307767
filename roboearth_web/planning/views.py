"""Planning pages: which robots can execute a recipe, plan requests, plan runs. Each view reads its
input, calls one selector or service, renders.

Private documents stay private here too: the recipe page and the plan form name only robots and maps
the visitor may read, a plan request that would read a document the user may not read is refused, and
a plan run (with its SHOP2 domain, problem and CRAM plan, all made from the documents it read) and its
simulations are shown only to those who may read every document the run names."""

from django.contrib.auth.decorators import login_required
from django.contrib.auth.views import redirect_to_login
from django.core.exceptions import PermissionDenied
from django.http import Http404, HttpResponse
from django.shortcuts import get_object_or_404, redirect, render
from django.views.decorators.clickjacking import xframe_options_sameorigin
from django.views.decorators.http import require_POST

from roboearth_web.jobs.services import job_create
from roboearth_web.knowledge.models import Document
from roboearth_web.knowledge.permissions import can_view
from roboearth_web.knowledge.selectors import document_get

from . import selectors
from .forms import PlanRequestForm
from .models import PlanRun, SimulationRun
from .services import PlanRequestError, check_can_view_run, plan_request_check, plan_run_create


def recipe_page(request, slug: str):
    try:
        document = document_get(slug=slug)
    except Document.DoesNotExist:
        raise Http404(f"no document {slug!r}")
    refusal = _refuse_unless_readable(request, [document])
    if refusal is not None:
        return refusal
    feasibility = selectors.recipe_feasibility(document=document, user=request.user)
    first_recipe = next(iter(feasibility), "")
    form = PlanRequestForm(initial={"task": first_recipe})
    return render(
        request,
        "planning/recipe.html",
        {
            "document": document,
            "feasibility": feasibility,
            "form": form,
            **selectors.plan_form_choices(user=request.user),
        },
    )


@require_POST
@login_required
def run_create(request):
    form = PlanRequestForm(request.POST)
    error = ""
    if form.is_valid():
        try:
            plan_request_check(
                user=request.user,
                task_iri=form.cleaned_data["task"],
                robot_iri=form.cleaned_data["robot"],
                environment_iri=form.cleaned_data["environment"],
            )
        except PlanRequestError as exc:
            error = str(exc)
    if form.is_valid() and not error and "background" in request.POST:
        job = job_create(
            kind="plan",
            user=request.user,
            params={
                "task": form.cleaned_data["task"],
                "robot": form.cleaned_data["robot"],
                "environment": form.cleaned_data["environment"],
                "params": form.cleaned_data["params"],
            },
        )
        return redirect("jobs:detail", pk=job.pk)
    if form.is_valid() and not error:
        try:
            run = plan_run_create(
                task_iri=form.cleaned_data["task"],
                robot_iri=form.cleaned_data["robot"],
                environment_iri=form.cleaned_data["environment"],
                params=form.cleaned_data["params"],
                user=request.user,
            )
        except PlanRequestError as exc:
            error = str(exc)
        else:
            return redirect("planning:run-detail", pk=run.pk)
    return render(
        request,
        "planning/run_form.html",
        {"form": form, "error": error, **selectors.plan_form_choices(user=request.user)},
        status=400,
    )


def run_new(request):
    form = PlanRequestForm(initial={k: request.GET.get(k, "") for k in ("task", "robot", "environment")})
    return render(request, "planning/run_form.html", {"form": form, **selectors.plan_form_choices(user=request.user)})


def run_list(request):
    return render(request, "planning/run_list.html", {"runs": selectors.plan_run_list(user=request.user)})


def run_detail(request, pk: int):
    run = get_object_or_404(PlanRun, pk=pk)
    refusal = _refuse_unless_run_readable(request, run)
    if refusal is not None:
        return refusal
    return render(request, "planning/run_detail.html", {"run": run, "tree": run.result.get("tree")})


_DOWNLOADS = {
    "plan.lisp": ("cpl", "text/x-lisp; charset=utf-8"),
    "domain.lisp": ("domain_text", "text/x-lisp; charset=utf-8"),
    "problem.lisp": ("problem_text", "text/x-lisp; charset=utf-8"),
}


def run_download(request, pk: int, name: str):
    run = get_object_or_404(PlanRun, pk=pk)
    refusal = _refuse_unless_run_readable(request, run)
    if refusal is not None:
        return refusal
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
    refusal = _refuse_unless_run_readable(request, run)
    if refusal is not None:
        return refusal
    job = job_create(kind="simulate", user=request.user, params={"plan_run": run.pk})
    return redirect("jobs:detail", pk=job.pk)


def simulation_detail(request, pk: int):
    sim = get_object_or_404(SimulationRun.objects.select_related("plan_run"), pk=pk)
    refusal = _refuse_unless_run_readable(request, sim.plan_run)
    if refusal is not None:
        return refusal
    return render(request, "planning/simulation_detail.html", {"sim": sim})


@xframe_options_sameorigin  # the simulation page shows it in an iframe; the site default is DENY
def simulation_replay(request, pk: int):
    sim = get_object_or_404(SimulationRun.objects.select_related("plan_run"), pk=pk)
    refusal = _refuse_unless_run_readable(request, sim.plan_run)
    if refusal is not None:
        return refusal
    if not sim.replay_html:
        raise Http404(f"simulation {pk} has no recording")
    return HttpResponse(sim.replay_html, content_type="text/html; charset=utf-8")


def _refuse_unless_readable(request, documents):
    """None when the user may read every document; else a login redirect (anonymous) or a 403."""
    private = sorted({d.slug for d in documents if not can_view(request.user, d)})
    if not private:
        return None
    if not request.user.is_authenticated:
        return redirect_to_login(request.get_full_path())
    raise PermissionDenied(
        f"this shows the private document(s) {', '.join(private)}, which you may not read; "
        "ask their owners for a viewer role"
    )


def _refuse_unless_run_readable(request, run: PlanRun):
    """None when the user may see the run; else a login redirect (anonymous) or a 403."""
    try:
        check_can_view_run(request.user, run)
    except PermissionDenied:
        if not request.user.is_authenticated:
            return redirect_to_login(request.get_full_path())
        raise
    return None
