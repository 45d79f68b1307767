from django.apps import AppConfig


class PagesConfig(AppConfig):
    name = "roboearth_web.pages"
    verbose_name = "Pages"
