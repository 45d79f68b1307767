"""Input and output serializers of the planning API (plan requests, jobs, plan runs, simulations,
execution reports, feasibility). Names are unique: they become OpenAPI component names."""

from __future__ import annotations

import math

from rest_framework import serializers

from roboearth_web.planning.services import REPORT_MAX_FACTS, REPORT_MAX_STEPS, STEP_OUTCOMES

IRI_MAX = 2000


class UseInputSerializer(serializers.Serializer):
    """Which documents to read when several define an IRI (the plan form's "Documents to read")."""

    task = serializers.SlugField(max_length=120, required=False, help_text="slug of the recipe document")
    robot = serializers.SlugField(max_length=120, required=False, help_text="slug of the robot (SRDL) document")
    environment = serializers.SlugField(max_length=120, required=False, help_text="slug of the map document")
    annotation = serializers.ListField(
        child=serializers.SlugField(max_length=120),
        required=False,
        max_length=100,
        help_text="slugs of the HTN annotation documents to read instead of every one you may read",
    )


class PlanRequestInputSerializer(serializers.Serializer):
    task = serializers.CharField(max_length=IRI_MAX, help_text="the recipe class IRI")
    robot = serializers.CharField(max_length=IRI_MAX, help_text="the robot individual IRI")
    environment = serializers.CharField(max_length=IRI_MAX, help_text="the semantic map IRI")
    params = serializers.DictField(
        child=serializers.CharField(max_length=IRI_MAX),
        required=False,
        default=dict,
        help_text='recipe parameters PROPERTY -> IRI, e.g. {"toLocation": "http://...#bed1-top"}',
    )
    use = UseInputSerializer(required=False, default=dict)
    verify = serializers.BooleanField(
        required=False, default=False, help_text="also execute the chosen plan in the simulator, in the same job"
    )

    def validate_params(self, value: dict) -> dict:
        if len(value) > 100:
            raise serializers.ValidationError("at most 100 parameters")
        for key, iri in value.items():
            if not str(key).strip() or len(str(key)) > IRI_MAX:
                raise serializers.ValidationError(f"parameter name {str(key)[:80]!r} is empty or too long")
            if not iri.strip():
                raise serializers.ValidationError(f"parameter {key!r} has no value")
        return {str(k).strip(): v.strip() for k, v in value.items()}


class JobLinksSerializer(serializers.Serializer):
    self = serializers.URLField(help_text="this job (GET: status; DELETE: cancel)")
    page = serializers.URLField(help_text="the job's page on the site")
    plan = serializers.URLField(required=False, help_text="the plan run the job made")
    simulation = serializers.URLField(required=False, help_text="the simulation run the job made")


class JobSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    kind = serializers.CharField(help_text='"plan" or "simulate" (or another kind of job)')
    status = serializers.ChoiceField(choices=["queued", "running", "succeeded", "failed", "cancelled"])
    progress = serializers.FloatField(help_text="0..1")
    progress_message = serializers.CharField(allow_blank=True)
    error = serializers.CharField(allow_blank=True)
    cancel_requested = serializers.BooleanField()
    result = serializers.JSONField(allow_null=True, help_text="what the job made (null until it succeeds)")
    created_at = serializers.DateTimeField()
    started_at = serializers.DateTimeField(allow_null=True)
    finished_at = serializers.DateTimeField(allow_null=True)
    queued_seconds = serializers.FloatField(allow_null=True, help_text="from submit to start")
    run_seconds = serializers.FloatField(allow_null=True, help_text="from start to end (or to now)")
    time_limit = serializers.IntegerField(allow_null=True, help_text="seconds")
    links = JobLinksSerializer()


class RevisionUsedSerializer(serializers.Serializer):
    slug = serializers.CharField()
    number = serializers.IntegerField()
    sha256 = serializers.CharField()
    role = serializers.CharField(required=False, help_text="task, robot, environment, annotation or import")


class PlanSerializer(serializers.Serializer):
    steps = serializers.ListField(child=serializers.ListField(child=serializers.CharField()))
    cost = serializers.FloatField()
    actions = serializers.IntegerField()


class SimulationSummarySerializer(serializers.Serializer):
    id = serializers.IntegerField()
    success = serializers.BooleanField()
    url = serializers.URLField()


class ExecutionCountSerializer(serializers.Serializer):
    total = serializers.IntegerField()
    succeeded = serializers.IntegerField()


class PlanRunLinksSerializer(serializers.Serializer):
    self = serializers.URLField()
    page = serializers.URLField()
    cpl = serializers.URLField(help_text="the CRAM plan (text/x-lisp)")
    shop_domain = serializers.URLField(help_text="the SHOP2 domain (text/plain)")
    shop_problem = serializers.URLField(help_text="the SHOP2 problem (text/plain)")
    simulations = serializers.URLField(help_text="POST: simulate a plan")
    reports = serializers.URLField(help_text="POST: report a robot's execution")


class PlanRunSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    task = serializers.CharField()
    robot = serializers.CharField()
    environment = serializers.CharField()
    params = serializers.DictField(child=serializers.CharField())
    executable = serializers.BooleanField(help_text="false: the robot lacks what the recipe needs (see missing)")
    missing = serializers.ListField(child=serializers.CharField())
    plans = PlanSerializer(many=True)
    chosen = serializers.IntegerField(allow_null=True, help_text="index into plans of the chosen (shortest) plan")
    tree = serializers.JSONField(allow_null=True, help_text="decomposition tree of the chosen plan")
    explanation = serializers.CharField(allow_blank=True, help_text="why no plan was found, when none was")
    revisions = RevisionUsedSerializer(many=True, help_text="the exact revisions the plan was made from")
    timings = serializers.DictField(child=serializers.FloatField())
    created_at = serializers.DateTimeField()
    simulations = SimulationSummarySerializer(many=True)
    executions = ExecutionCountSerializer(help_text="execution reports of robots on this plan run")
    links = PlanRunLinksSerializer()


class SimulationInputSerializer(serializers.Serializer):
    plan_index = serializers.IntegerField(
        required=False, allow_null=True, min_value=0, max_value=10_000, help_text="0-based; default: the chosen plan"
    )
    model = serializers.ChoiceField(
        choices=["urdf", "box"],
        required=False,
        allow_null=True,
        help_text='"urdf": the URDF the robot\'s document names (core:urdfModel), meshes and all; "box": the '
        "project's faster stand-in model; default: the site's SIMULATION_MODEL",
    )


class SimulationStepSerializer(serializers.Serializer):
    step = serializers.ListField(child=serializers.CharField())
    outcome = serializers.CharField()
    reason = serializers.CharField(allow_blank=True, allow_null=True)
    sim_time = serializers.FloatField()
    wall_time = serializers.FloatField()
    started_at = serializers.FloatField()


class SimulationRunSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    plan = serializers.URLField(help_text="the plan run simulated")
    plan_index = serializers.IntegerField()
    success = serializers.BooleanField()
    sim_time = serializers.FloatField(help_text="simulated seconds")
    steps = SimulationStepSerializer(many=True)
    checks = serializers.DictField(child=serializers.JSONField(), help_text="the final checks, each with ok")
    replay = serializers.URLField(allow_null=True, help_text="the self-contained 3D replay (HTML), or null")
    page = serializers.URLField()
    created_at = serializers.DateTimeField()


def _finite(value: float) -> float:
    if not math.isfinite(value):
        raise serializers.ValidationError("must be a finite number of seconds")
    return value


class ReportStepInputSerializer(serializers.Serializer):
    step = serializers.IntegerField(min_value=1, max_value=REPORT_MAX_STEPS, help_text="1-based number in the plan")
    outcome = serializers.ChoiceField(choices=STEP_OUTCOMES)
    duration = serializers.FloatField(min_value=0, max_value=1e6, validators=[_finite], help_text="seconds")
    failure_reason = serializers.CharField(
        required=False, allow_blank=True, max_length=2000, default="", help_text="required when the step failed"
    )


class ExecutionReportInputSerializer(serializers.Serializer):
    plan_index = serializers.IntegerField(
        required=False, allow_null=True, min_value=0, max_value=10_000, help_text="0-based; default: the chosen plan"
    )
    outcome = serializers.ChoiceField(
        choices=["succeeded", "failed"],
        required=False,
        allow_null=True,
        help_text="default: succeeded when every step of the plan succeeded",
    )
    steps = ReportStepInputSerializer(many=True, max_length=REPORT_MAX_STEPS, allow_empty=False)
    observed_facts = serializers.ListField(
        child=serializers.ListField(child=serializers.CharField(max_length=500), min_length=1, max_length=16),
        required=False,
        default=list,
        max_length=REPORT_MAX_FACTS,
        help_text='facts the robot observed, each [predicate, argument, ...], e.g. ["on", "coke1", "bed1-top"]',
    )
    notes = serializers.CharField(required=False, allow_blank=True, max_length=5000, default="")
    save_facts = serializers.BooleanField(
        required=False,
        default=False,
        help_text="also save the measured facts (drive durations; observed [object-pose, OBJECT, x, y, z, qx, qy, "
        "qz, qw] and [door-open-for, DOOR, seconds]) as a new revision of the map's overlay; needs the right to "
        "change the map; facts that cannot be saved store no report either",
    )


class ReportStepSerializer(serializers.Serializer):
    step = serializers.IntegerField()
    action = serializers.ListField(child=serializers.CharField())
    outcome = serializers.CharField()
    duration = serializers.FloatField()
    failure_reason = serializers.CharField(allow_blank=True)


class ExecutionReportSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    plan = serializers.URLField()
    plan_index = serializers.IntegerField()
    task = serializers.CharField()
    robot = serializers.CharField()
    outcome = serializers.CharField()
    steps = ReportStepSerializer(many=True)
    observed_facts = serializers.ListField(child=serializers.ListField(child=serializers.CharField()))
    duration = serializers.FloatField()
    notes = serializers.CharField(allow_blank=True)
    created_at = serializers.DateTimeField()
    executions = ExecutionCountSerializer(
        help_text="reports for this recipe x robot (that you may see), this one included"
    )


class FeasibilityVerdictSerializer(serializers.Serializer):
    recipe = serializers.CharField()
    robot = serializers.CharField()
    robot_document = serializers.CharField(allow_null=True, help_text="slug of the robot's document")
    executable = serializers.BooleanField()
    required_capabilities = serializers.ListField(child=serializers.CharField())
    required_components = serializers.ListField(child=serializers.CharField())
    missing_capabilities = serializers.ListField(child=serializers.CharField())
    missing_components = serializers.ListField(child=serializers.CharField())
    executions = ExecutionCountSerializer()


class FeasibilitySerializer(serializers.Serializer):
    document = serializers.CharField()
    verdicts = FeasibilityVerdictSerializer(many=True)


class UnavailableSerializer(serializers.Serializer):
    detail = serializers.CharField(help_text="the job service (message broker) cannot be reached; retry later")
