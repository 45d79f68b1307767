"""The simulation page's "save measured facts to the map's overlay": a thin view over
``learned.simulation_facts_save``."""

from __future__ import annotations

from django.contrib import messages
from django.contrib.auth.decorators import login_required
from django.http import HttpRequest, HttpResponse
from django.shortcuts import redirect, render
from django.views.decorators.http import require_POST

from roboearth_web.knowledge.exceptions import InvalidInputError
from roboearth_web.pages.document_access import access

from . import learned
from .models import SimulationRun
from .views import SIMULATION


@require_POST
@login_required
@access(SIMULATION)
def simulation_facts_save(request: HttpRequest, sim: SimulationRun) -> HttpResponse:
    try:
        revision = learned.simulation_facts_save(
            user=request.user,
            simulation_run=sim,
            message=request.POST.get("message", "")[:400],
            include=request.POST.getlist("include"),
        )
    except InvalidInputError as exc:
        context = {"sim": sim, "facts": learned.simulation_facts_offer(user=request.user, simulation_run=sim)}
        return render(request, "planning/simulation_detail.html", context | {"facts_error": str(exc)}, status=400)
    messages.success(request, f"Saved the measured facts as revision {revision.number} of {revision.document.title}.")
    return redirect("pages:revision-detail", revision.document.slug, revision.number)
