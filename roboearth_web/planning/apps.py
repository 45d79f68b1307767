from django.apps import AppConfig


class PlanningConfig(AppConfig):
    name = "roboearth_web.planning"
    verbose_name = "Planning"
