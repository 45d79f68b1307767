from django.contrib import admin

from .models import PlanRun, SimulationRun


@admin.register(PlanRun)
class PlanRunAdmin(admin.ModelAdmin):
    list_display = ("id", "task_iri", "robot_iri", "environment_iri", "executable", "created_by", "created_at")
    list_filter = ("executable",)
    search_fields = ("task_iri", "robot_iri", "environment_iri")
    readonly_fields = ("created_at",)


@admin.register(SimulationRun)
class SimulationRunAdmin(admin.ModelAdmin):
    list_display = ("id", "plan_run", "plan_index", "success", "created_by", "created_at")
    list_filter = ("success",)
    readonly_fields = ("created_at",)
    exclude = ("replay_html",)  # megabytes of HTML; the replay page shows it
