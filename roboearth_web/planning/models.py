"""A plan run: one request of the deliberation pipeline and its whole answer, reproducible because it
names the revisions it read."""

from django.conf import settings
from django.db import models


class PlanRun(models.Model):
    task_iri = models.CharField(max_length=2000)
    robot_iri = models.CharField(max_length=2000)
    environment_iri = models.CharField(max_length=2000)
    params = models.JSONField(default=dict, blank=True)
    # [{"slug": ..., "number": ..., "sha256": ...}, ...] in the order given to the planner
    revisions = models.JSONField(default=list)
    executable = models.BooleanField(default=False)
    missing = models.JSONField(default=list, blank=True)
    result = models.JSONField(default=dict, blank=True)  # InstantiationResult.to_dict()
    domain_text = models.TextField(blank=True)
    problem_text = models.TextField(blank=True)
    cpl = models.TextField(blank=True)
    error = models.TextField(blank=True)
    created_by = models.ForeignKey(
        settings.AUTH_USER_MODEL, null=True, blank=True, on_delete=models.SET_NULL, related_name="plan_runs"
    )
    created_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        ordering = ["-created_at", "-id"]

    def __str__(self) -> str:
        return f"plan run {self.pk}: {self.task_iri} on {self.robot_iri}"

    @property
    def plans(self) -> list:
        return self.result.get("plans", [])

    @property
    def chosen(self):
        return self.result.get("chosen")


class SimulationRun(models.Model):
    """A plan run's chosen plan executed in the simulator: per-step outcomes, final checks, and the
    self-contained meshcat replay of the motion."""

    plan_run = models.ForeignKey(PlanRun, on_delete=models.CASCADE, related_name="simulations")
    plan_index = models.PositiveIntegerField(default=0)
    success = models.BooleanField(default=False)
    report = models.JSONField(default=dict)  # ExecutionReport.to_dict()
    replay_html = models.TextField(blank=True)
    created_by = models.ForeignKey(
        settings.AUTH_USER_MODEL, null=True, blank=True, on_delete=models.SET_NULL, related_name="simulation_runs"
    )
    created_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        ordering = ["-created_at", "-id"]

    def __str__(self) -> str:
        return f"simulation {self.pk} of plan run {self.plan_run_id} ({'success' if self.success else 'failed'})"


class ExecutionReport(models.Model):
    """How a robot's own execution of a plan run's plan went, as the robot reported it: per step its
    outcome, duration and failure reason, and the facts it observed. Counted per recipe x robot on the
    recipe page ("executed 7 times, 6 succeeded")."""

    class Outcome(models.TextChoices):
        SUCCEEDED = "succeeded", "Succeeded"
        FAILED = "failed", "Failed"

    plan_run = models.ForeignKey(PlanRun, on_delete=models.CASCADE, related_name="execution_reports")
    plan_index = models.PositiveIntegerField(default=0)
    # copied from the plan run: the counts per recipe x robot read this table alone
    task_iri = models.CharField(max_length=2000)
    robot_iri = models.CharField(max_length=2000)
    outcome = models.CharField(max_length=16, choices=Outcome.choices)
    # [{"step": 1-based number in the plan, "action": [...], "outcome": ..., "duration": s, "failure_reason": ...}]
    steps = models.JSONField(default=list)
    observed_facts = models.JSONField(default=list, blank=True)  # [[predicate, arg, ...], ...]
    duration = models.FloatField(help_text="seconds, the sum of the steps' durations")
    notes = models.TextField(blank=True)
    created_by = models.ForeignKey(
        settings.AUTH_USER_MODEL, null=True, blank=True, on_delete=models.SET_NULL, related_name="execution_reports"
    )
    created_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        ordering = ["-created_at", "-id"]

    def __str__(self) -> str:
        return f"execution report {self.pk} of plan run {self.plan_run_id} ({self.outcome})"

    @property
    def succeeded(self) -> bool:
        return self.outcome == self.Outcome.SUCCEEDED
