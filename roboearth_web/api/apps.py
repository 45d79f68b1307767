from django.apps import AppConfig


class ApiConfig(AppConfig):
    name = "roboearth_web.api"
    verbose_name = "REST API"
