from django.apps import AppConfig


class KnowledgeConfig(AppConfig):
    name = "roboearth_web.knowledge"
    verbose_name = "Knowledge base"
