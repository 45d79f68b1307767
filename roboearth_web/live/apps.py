from django.apps import AppConfig


class LiveConfig(AppConfig):
    name = "roboearth_web.live"
    label = "live"
    verbose_name = "Live pages (websockets)"
