"""Robot tokens over the API: a user lists, makes and revokes the tokens of their robots and devices
(the token page does the same in the browser). A token is shown once, when it is made."""

from __future__ import annotations

from drf_spectacular.utils import OpenApiResponse, extend_schema
from rest_framework import serializers, status
from rest_framework.exceptions import NotFound
from rest_framework.parsers import FormParser, JSONParser
from rest_framework.permissions import IsAuthenticated
from rest_framework.response import Response
from rest_framework.views import APIView

from . import selectors, services
from .serializers import DetailSerializer, ThrottledSerializer
from .throttling import WriteThrottle


class RobotTokenSerializer(serializers.Serializer):
    name = serializers.CharField(help_text="the robot or device that uses it")
    key = serializers.CharField(source="token_key", help_text="the token's first characters, which identify it")
    created = serializers.DateTimeField()
    expiry = serializers.DateTimeField(allow_null=True, help_text="null: valid until revoked")


class NewRobotTokenSerializer(RobotTokenSerializer):
    token = serializers.CharField(help_text='send it as "Authorization: Token <token>"; it is not shown again')


class TokenCreateInputSerializer(serializers.Serializer):
    name = serializers.CharField(
        max_length=100,
        required=False,
        allow_blank=True,
        help_text="the robot or device (a new token under a name you used replaces that token)",
    )
    expires_in_days = serializers.IntegerField(
        min_value=1, max_value=services.MAX_EXPIRY_DAYS, required=False, allow_null=True, help_text="default: never"
    )


BAD_TOKEN_REQUEST = OpenApiResponse(
    {
        "oneOf": [
            {
                "type": "object",
                "required": ["detail"],
                "properties": {"detail": {"type": "string"}, "field": {"type": "string"}},
            },
            {
                "type": "object",
                "description": "validation errors: each field (or non_field_errors) with its messages",
                "additionalProperties": {"type": "array", "items": {"type": "string"}},
            },
        ]
    },
    description="the name or expiry is not acceptable (what to change)",
)


def new_token_data(instance, token: str) -> dict:
    """A token just made: what the list shows, and the token itself (this once)."""
    return {**RobotTokenSerializer(instance).data, "token": token}


class TokenApi(APIView):
    permission_classes = [IsAuthenticated]
    throttle_classes = [WriteThrottle]

    def handle_exception(self, exc):
        if isinstance(exc, services.TokenInputError):
            return Response({"detail": str(exc), "field": exc.field}, status=status.HTTP_400_BAD_REQUEST)
        return super().handle_exception(exc)


class TokenListApi(TokenApi):
    @extend_schema(
        operation_id="tokens_list",
        responses={200: RobotTokenSerializer(many=True), 401: OpenApiResponse(DetailSerializer)},
    )
    def get(self, request):
        return Response(RobotTokenSerializer(selectors.robot_token_list(user=request.user), many=True).data)


class TokenCreateApi(TokenApi):
    parser_classes = [JSONParser, FormParser]

    @extend_schema(
        operation_id="tokens_create",
        request=TokenCreateInputSerializer,
        responses={
            201: NewRobotTokenSerializer,
            400: BAD_TOKEN_REQUEST,
            401: OpenApiResponse(DetailSerializer),
            429: OpenApiResponse(ThrottledSerializer),
        },
    )
    def post(self, request):
        serializer = TokenCreateInputSerializer(data=request.data)
        serializer.is_valid(raise_exception=True)
        instance, token = services.robot_token_create(
            user=request.user,
            name=serializer.validated_data.get("name"),
            expires_in_days=serializer.validated_data.get("expires_in_days"),
        )
        return Response(new_token_data(instance, token), status=status.HTTP_201_CREATED)


class TokenRevokeApi(TokenApi):
    @extend_schema(
        operation_id="tokens_revoke",
        responses={
            204: None,
            401: OpenApiResponse(DetailSerializer),
            404: OpenApiResponse(DetailSerializer),
            429: OpenApiResponse(ThrottledSerializer),
        },
    )
    def delete(self, request, key: str):
        if not services.robot_token_revoke(user=request.user, token_key=key):
            raise NotFound(f"you have no token {key!r}; GET /api/tokens/ lists yours")
        return Response(status=status.HTTP_204_NO_CONTENT)
