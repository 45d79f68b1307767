from django.contrib import admin

from .models import Job


@admin.register(Job)
class JobAdmin(admin.ModelAdmin):
    list_display = ("id", "kind", "status", "progress", "created_by", "created_at", "finished_at", "worker")
    list_filter = ("kind", "status")
    search_fields = ("kind", "error", "progress_message")
    readonly_fields = ("created_at", "started_at", "finished_at", "celery_task_id", "worker")
