"""ASGI entry point (daphne roboearth_web.asgi:application; ``manage.py runserver`` serves it too, daphne
being the first installed app): HTTP through Django, websockets of the live pages (roboearth_web/live)
with the session's user, from this site's own origins only."""

import os

from django.core.asgi import get_asgi_application

os.environ.setdefault("DJANGO_SETTINGS_MODULE", "roboearth_web.settings.local")
django_asgi_app = get_asgi_application()  # first: sets Django up before the consumers are imported

from channels.auth import AuthMiddlewareStack  # noqa: E402
from channels.routing import ProtocolTypeRouter, URLRouter  # noqa: E402
from channels.security.websocket import AllowedHostsOriginValidator  # noqa: E402

from roboearth_web.live.routing import websocket_urlpatterns  # noqa: E402

application = ProtocolTypeRouter(
    {
        "http": django_asgi_app,
        "websocket": AllowedHostsOriginValidator(AuthMiddlewareStack(URLRouter(websocket_urlpatterns))),
    }
)
