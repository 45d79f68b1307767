from django.apps import AppConfig


class PlanningConfig(AppConfig):
    name = "roboearth_web.planning"
    verbose_name = "Planning"

    def ready(self) -> None:
        from . import job_handlers  # noqa: F401 - registers the "plan" job kind
