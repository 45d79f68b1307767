from django.apps import AppConfig


class SparqlConfig(AppConfig):
    name = "roboearth_web.sparql"
    label = "sparql"
    verbose_name = "SPARQL endpoint"

    def ready(self) -> None:
        from . import signals  # noqa: F401 (connects the receivers)
