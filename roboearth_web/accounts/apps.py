from django.apps import AppConfig


class AccountsConfig(AppConfig):
    name = "roboearth_web.accounts"
    verbose_name = "Accounts"
