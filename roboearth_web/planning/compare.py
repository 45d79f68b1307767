"""The compare page: one recipe planned for several robots in one environment and executed in the
simulator, side by side ("run the paper's experiment": Amigo's two arms against the Care-O-bot's tray).

Thin views: the form names the request, ``services.plan_job_create(verify=True)`` plans and simulates
each robot as a background job, the page shows the jobs' plan runs through ``comparison.py``. Who may see
a job or a plan run is decided by ``knowledge.permissions``; what a visitor may not see is not listed."""

from __future__ import annotations

from django import forms
from django.contrib.auth.views import redirect_to_login
from django.http import HttpRequest, HttpResponse
from django.shortcuts import redirect, render
from django.urls import reverse

from planner.deliberation.parameters import ParameterSyntaxError, parse_assignments
from roboearth_web.jobs.selectors import job_get
from roboearth_web.jobs.services import JobServiceUnavailable
from roboearth_web.jobs.views import unavailable
from roboearth_web.knowledge.permissions import can_view_job, can_view_plan_run
from roboearth_web.pages.names import iri_labels, iri_name

from . import selectors, services
from .comparison import RunColumn, compare_columns
from .models import PlanRun
from .services import PlanRequestError

# the paper's experiment (fixtures/README.md): transport a drink to the bed, Amigo and Care-O-bot 3-4
KB = "http://roboearth-deliberation.org/kb/"
PAPER = {
    "task": KB + "transport-drink.owl#TransportADrink",
    "robots": [KB + "amigo.owl#amigo-robot1", KB + "cob3-4.owl#cob3-4-robot1"],
    "environment": KB + "paper-world.owl#paper-world-map",
    "params": f"knowrob:toLocation={KB}paper-world.owl#bed1-top",
}
MAX_COLUMNS = 4


class CompareForm(forms.Form):
    task = forms.CharField(label="Recipe (task class IRI)", max_length=2000)
    robots = forms.MultipleChoiceField(
        label="Robots", widget=forms.CheckboxSelectMultiple, help_text="two or more (at most four)"
    )
    environment = forms.ChoiceField(label="Environment (semantic map)")
    params = forms.CharField(
        label="Parameters",
        required=False,
        widget=forms.Textarea(attrs={"rows": 2}),
        help_text="one PROPERTY=IRI per line, e.g. knowrob:toLocation=…#bed1-top",
    )

    def __init__(self, *args, robots: list[str], environments: list[str], labels: dict[str, str], **kwargs):
        super().__init__(*args, **kwargs)
        self.fields["robots"].choices = [(r, f"{iri_name(r, labels)} ({r})") for r in robots]
        self.fields["environment"].choices = [(e, f"{iri_name(e, labels)} ({e})") for e in environments]

    def clean_robots(self) -> list[str]:
        robots = list(dict.fromkeys(self.cleaned_data["robots"]))
        if not 2 <= len(robots) <= MAX_COLUMNS:
            raise forms.ValidationError(f"choose two to {MAX_COLUMNS} robots to compare (you chose {len(robots)})")
        return robots

    def clean_params(self) -> dict[str, str]:
        try:
            return parse_assignments(self.cleaned_data["params"].splitlines())
        except ParameterSyntaxError as exc:
            raise forms.ValidationError(
                f"line {exc.position} of the parameters: expected PROPERTY=IRI, got {exc.text!r}"
            ) from None


def _form(request: HttpRequest, data=None) -> CompareForm:
    choices = selectors.plan_form_choices(user=request.user)
    robots, environments = choices["robot_choices"], choices["environment_choices"]
    initial = {
        "task": PAPER["task"],
        "robots": [r for r in PAPER["robots"] if r in robots],
        "environment": PAPER["environment"] if PAPER["environment"] in environments else "",
        "params": PAPER["params"],
    }
    labels = iri_labels([*robots, *environments], user=request.user)
    return CompareForm(data, initial=initial, robots=robots, environments=environments, labels=labels)


def compare_page(request: HttpRequest) -> HttpResponse:
    if request.method == "POST":
        return _compare_submit(request)
    jobs, runs = _ids(request.GET.get("jobs")), _ids(request.GET.get("runs"))
    if jobs or runs:
        return _compare_result(request, jobs=jobs, runs=runs)
    return render(request, "planning/compare.html", {"form": _form(request), "paper": PAPER})


def _ids(text: str | None) -> list[int]:
    return [int(part) for part in (text or "").split(",") if part.strip().isdigit()][:MAX_COLUMNS]


def _compare_submit(request: HttpRequest) -> HttpResponse:
    if not request.user.is_authenticated:
        return redirect_to_login(reverse("planning:compare"))
    form = _form(request, request.POST)
    error = ""
    if form.is_valid():
        data = form.cleaned_data
        try:
            jobs = [
                services.plan_job_create(
                    user=request.user,
                    task_iri=data["task"],
                    robot_iri=robot,
                    environment_iri=data["environment"],
                    params=data["params"],
                    verify=True,
                )
                for robot in data["robots"]
            ]
        except PlanRequestError as exc:
            error = str(exc)
        except JobServiceUnavailable as exc:
            return unavailable(request, exc)
        else:
            return redirect(f"{reverse('planning:compare')}?jobs={','.join(str(j.pk) for j in jobs)}")
    return render(request, "planning/compare.html", {"form": form, "error": error, "paper": PAPER}, status=400)


def _compare_result(request: HttpRequest, *, jobs: list[int], runs: list[int]) -> HttpResponse:
    columns: list[RunColumn] = []
    waiting: list = []  # jobs not finished (or failed) yet
    for pk in jobs:
        try:
            job = job_get(pk)
        except Exception:  # noqa: BLE001 - a job that is gone, like one the visitor may not see, is not listed
            continue
        if not can_view_job(request.user, job):
            continue
        run_pk = (job.result or {}).get("plan_run") if isinstance(job.result, dict) else None
        run = PlanRun.objects.filter(pk=run_pk).first() if run_pk else None
        if run is None or not can_view_plan_run(request.user, run):
            waiting.append(job)
            continue
        columns.append(RunColumn(run=run, simulation=_latest_simulation(run), job=job))
    for pk in runs:
        run = PlanRun.objects.filter(pk=pk).first()
        if run is not None and can_view_plan_run(request.user, run):
            columns.append(RunColumn(run=run, simulation=_latest_simulation(run)))
    unfinished = any(j.status in ("queued", "running") for j in waiting) or any(
        c.job is not None and c.job.status in ("queued", "running") for c in columns
    )
    return render(
        request,
        "planning/compare_result.html",
        {"columns": compare_columns(columns), "waiting": waiting, "unfinished": unfinished},
    )


def _latest_simulation(run: PlanRun):
    return run.simulations.defer("replay_html").order_by("-pk").first()
