"""``Authorization: Token <key>``: a named robot token (knox, stored hashed) or, for clients that got
their key before robot tokens existed, DRF's stored key (the next authentication class)."""

from __future__ import annotations

from drf_spectacular.extensions import OpenApiAuthenticationExtension
from drf_spectacular.plumbing import build_bearer_security_scheme_object
from knox.auth import TokenAuthentication as KnoxTokenAuthentication
from rest_framework import exceptions
from rest_framework.authentication import get_authorization_header


class InactiveUser(exceptions.AuthenticationFailed):
    """The token is right but its user is deactivated: refused, not handed to the next class."""


class RobotTokenAuthentication(KnoxTokenAuthentication):
    """Knox's token check (expired tokens are deleted and refused), except that a key which is no robot
    token is left to the next class: DRF's ``TokenAuthentication``, which knows the keys issued before
    and answers "Invalid token." when it does not know it either."""

    def authenticate(self, request):
        auth = get_authorization_header(request).split()
        if len(auth) != 2 or auth[0].lower() != self.authenticate_header(request).encode().lower():
            return None  # no token, or a malformed header: the next class gives the error
        return self.authenticate_credentials(auth[1])

    def authenticate_credentials(self, token: bytes):
        try:
            return super().authenticate_credentials(token)
        except InactiveUser:
            raise
        except (exceptions.AuthenticationFailed, UnicodeDecodeError):
            return None

    def validate_user(self, auth_token):
        if not auth_token.user.is_active:
            raise InactiveUser("this token's user is deactivated")
        return (auth_token.user, auth_token)


class RobotTokenScheme(OpenApiAuthenticationExtension):
    """A robot token in the OpenAPI schema: "Authorization: Token <key>", like the keys issued before."""

    target_class = RobotTokenAuthentication
    name = "robotToken"

    def get_security_definition(self, auto_schema):  # noqa: ARG002
        return build_bearer_security_scheme_object(header_name="Authorization", token_prefix="Token")
