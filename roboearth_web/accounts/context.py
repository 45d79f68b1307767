"""Template context: whether the nav offers "Sign up"."""

from django.conf import settings


def accounts(request):
    return {"signup_open": getattr(settings, "KB_SIGNUP", "open") != "closed"}
