from django.contrib import admin

from .models import Watch


@admin.register(Watch)
class WatchAdmin(admin.ModelAdmin):
    list_display = ("user", "document", "seen_number", "seen_at")
    raw_id_fields = ("user", "document")
