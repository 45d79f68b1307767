from django.apps import AppConfig


class JobsConfig(AppConfig):
    name = "roboearth_web.jobs"
    verbose_name = "Jobs"
