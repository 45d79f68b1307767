from django.contrib import admin

from .models import PlanRun


@admin.register(PlanRun)
class PlanRunAdmin(admin.ModelAdmin):
    list_display = ("id", "task_iri", "robot_iri", "environment_iri", "executable", "created_by", "created_at")
    list_filter = ("executable",)
    search_fields = ("task_iri", "robot_iri", "environment_iri")
    readonly_fields = ("created_at",)
