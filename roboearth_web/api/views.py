"""The REST API for people's scripts and robots (token auth): one view per operation, each reading
its input, calling one service or selector, and shaping the answer."""

from __future__ import annotations

from django.conf import settings
from django.core.exceptions import PermissionDenied as DjangoPermissionDenied
from django.core.exceptions import RequestDataTooBig
from django.http import HttpResponse, JsonResponse
from django.views.defaults import page_not_found
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import OpenApiParameter, OpenApiResponse, extend_schema
from rest_framework import serializers, status
from rest_framework.authtoken.serializers import AuthTokenSerializer
from rest_framework.authtoken.views import ObtainAuthToken
from rest_framework.negotiation import BaseContentNegotiation
from rest_framework.pagination import LimitOffsetPagination
from rest_framework.parsers import FormParser, JSONParser, MultiPartParser
from rest_framework.permissions import IsAuthenticated, IsAuthenticatedOrReadOnly
from rest_framework.response import Response
from rest_framework.views import APIView

from planner.owl.formats import (
    FORMAT_NAMES,
    FORMATS,
    negotiated_format,
)
from planner.owl.parsing import OwlParseError
from roboearth_web.knowledge import selectors, services
from roboearth_web.knowledge.exceptions import (
    DocumentParseError,
    InvalidInputError,
    RevisionNotFoundError,
    StaleRevisionError,
)
from roboearth_web.knowledge.models import KINDS, Document

from . import services as token_services
from .etags import PreconditionFailed, PreconditionRequired, if_match_base, revision_etag
from .serializers import (
    DOCUMENT_LIST_VALUES,
    DetailSerializer,
    DiffSerializer,
    DocumentCreateInputSerializer,
    DocumentDetailSerializer,
    DocumentPageSerializer,
    DocumentSerializer,
    ErrorSerializer,
    RevisionCreateInputSerializer,
    RevisionRevertInputSerializer,
    RevisionSummarySerializer,
    StaleErrorSerializer,
    ThrottledSerializer,
    TokenSerializer,
    document_list_items,
)
from .services import TokenInputError
from .throttling import AuthTokenThrottle, WriteThrottle
from .tokens import new_token_data

# Error answers, documented as they are: the knowledge base's typed errors are {"detail", ...} (a parse
# error adds line and column, a bad value the field); input that fails validation is DRF's map from
# each field (or "non_field_errors") to its messages.
_FIELD_MESSAGES = {
    "type": "object",
    "description": "validation errors: each field (or non_field_errors) with its messages",
    "additionalProperties": {"type": "array", "items": {"type": "string"}},
}
_KNOWLEDGE_ERROR = {
    "type": "object",
    "required": ["detail"],
    "properties": {
        "detail": {"type": "string"},
        "line": {"type": ["integer", "null"]},
        "column": {"type": ["integer", "null"]},
        "field": {"type": "string"},
    },
}
BAD_REQUEST = OpenApiResponse(
    {"oneOf": [_KNOWLEDGE_ERROR, _FIELD_MESSAGES]},
    description="the source does not parse (line and column given), a value is not acceptable (field given), "
    "or the input does not validate (messages by field)",
)
BAD_VALUE = OpenApiResponse(ErrorSerializer, description="a query parameter is not acceptable (field given)")
NOT_FOUND = OpenApiResponse(ErrorSerializer, description="no such document or revision")
FORBIDDEN = OpenApiResponse(
    DetailSerializer, description="the document is private, or the user may not change it (what to ask for)"
)
UNAUTHENTICATED = OpenApiResponse(DetailSerializer, description="no or an invalid token (send Authorization: Token)")
TOO_LARGE = OpenApiResponse(DetailSerializer, description="the request body is larger than the server accepts")
THROTTLED = OpenApiResponse(
    ThrottledSerializer, description="too many requests (or failed logins); the Retry-After header says when to retry"
)
READ_ERRORS = {401: UNAUTHENTICATED, 403: FORBIDDEN, 404: NOT_FOUND}
ETAG = OpenApiParameter(
    "ETag",
    str,
    OpenApiParameter.HEADER,
    response=[200, 201],
    description='the revision\'s tag ("number-sha256"); send it as If-Match when you write',
)
IF_MATCH = OpenApiParameter(
    "If-Match",
    str,
    OpenApiParameter.HEADER,
    description="the ETag of the revision this edit is based on (412 if it is no longer current); "
    "the edit needs it or base_revision",
)
STALE_ETAG = OpenApiResponse(StaleErrorSerializer, description="If-Match names a revision that is no longer current")
PRECONDITION_REQUIRED = OpenApiResponse(
    DetailSerializer, description="neither If-Match nor base_revision says which revision the edit is based on"
)
WRITE_ERRORS = {400: BAD_REQUEST, 401: UNAUTHENTICATED, 403: FORBIDDEN, 404: NOT_FOUND, 413: TOO_LARGE, 429: THROTTLED}


def not_found(request, exception=None):
    """The site's 404 (``handler404``): JSON under /api/ (what a robot parses), the page elsewhere."""
    if request.path.startswith("/api/"):
        return JsonResponse({"detail": f"nothing at {request.path}; see /api/schema/ for the endpoints"}, status=404)
    return page_not_found(request, exception)


class TokenRequestSerializer(AuthTokenSerializer):
    name = serializers.CharField(
        max_length=100,
        required=False,
        allow_blank=True,
        help_text="the robot or device this token is for (a new token under a name you used replaces that token)",
    )
    expires_in_days = serializers.IntegerField(
        min_value=1,
        max_value=token_services.MAX_EXPIRY_DAYS,
        required=False,
        allow_null=True,
        help_text="default: never",
    )


class TokenApi(ObtainAuthToken):
    """A robot trades its username and password for the token it sends as ``Authorization: Token <key>``:
    a new named robot token, stored hashed (listed and revoked on the token page and at /api/tokens/).

    Rate limited per client address; wrong passwords count towards the login lockout (django-axes),
    which needs Django's own request (DRF's wrapper would hide the lockout from its middleware)."""

    throttle_classes = [AuthTokenThrottle]
    serializer_class = TokenRequestSerializer

    def get_serializer_context(self):
        return {**super().get_serializer_context(), "request": self.request._request}

    def handle_exception(self, exc):
        if isinstance(exc, TokenInputError):
            return Response({exc.field: [str(exc)]}, status=status.HTTP_400_BAD_REQUEST)
        return super().handle_exception(exc)

    @extend_schema(
        operation_id="auth_token_create",
        request=TokenRequestSerializer,
        responses={200: TokenSerializer, 400: OpenApiResponse(_FIELD_MESSAGES), 429: THROTTLED},
    )
    def post(self, request, *args, **kwargs):
        serializer = self.get_serializer(data=request.data)
        serializer.is_valid(raise_exception=True)
        data = serializer.validated_data
        instance, token = token_services.robot_token_create(
            user=data["user"], name=data.get("name"), expires_in_days=data.get("expires_in_days")
        )
        return Response(new_token_data(instance, token))


class KnowledgeApi(APIView):
    """Maps the knowledge base's typed errors to HTTP answers a client can act on."""

    permission_classes = [IsAuthenticatedOrReadOnly]
    throttle_classes = [WriteThrottle]

    def handle_exception(self, exc):
        if isinstance(exc, DocumentParseError):
            return Response(
                {"detail": str(exc), "line": exc.line, "column": exc.column}, status=status.HTTP_400_BAD_REQUEST
            )
        if isinstance(exc, PreconditionFailed):
            headers = {"ETag": exc.etag} if exc.etag else {}
            return Response(
                {"detail": str(exc), "base_revision": None, "current_revision": exc.current_number},
                status=status.HTTP_412_PRECONDITION_FAILED,
                headers=headers,
            )
        if isinstance(exc, PreconditionRequired):
            return Response({"detail": str(exc)}, status=428)
        if isinstance(exc, StaleRevisionError):
            return Response(
                {"detail": str(exc), "base_revision": exc.base_number, "current_revision": exc.current_number},
                status=status.HTTP_409_CONFLICT,
            )
        if isinstance(exc, InvalidInputError):
            return Response({"detail": str(exc), "field": exc.field}, status=status.HTTP_400_BAD_REQUEST)
        if isinstance(exc, DjangoPermissionDenied):  # keep the services' message (DRF would replace it)
            return Response({"detail": str(exc) or "permission denied"}, status=status.HTTP_403_FORBIDDEN)
        if isinstance(exc, RequestDataTooBig):  # Django would answer with its HTML error page
            return Response(
                {
                    "detail": f"the request body is larger than {settings.DATA_UPLOAD_MAX_MEMORY_SIZE:,} "
                    "bytes; documents may be at most "
                    f"{settings.KB_MAX_UPLOAD_BYTES:,} bytes (KB_MAX_UPLOAD_BYTES)"
                },
                status=status.HTTP_413_REQUEST_ENTITY_TOO_LARGE,
            )
        if isinstance(exc, (Document.DoesNotExist, RevisionNotFoundError)):
            return Response(
                {"detail": str(exc) if isinstance(exc, RevisionNotFoundError) else "no such document"},
                status=status.HTTP_404_NOT_FOUND,
            )
        return super().handle_exception(exc)

    def visible_document(self, request, slug: str) -> Document:
        document = selectors.document_get(slug=slug)
        services.check_can_view(request.user, document)
        return document


def _source_of(data) -> bytes | str:
    upload = data.get("file")
    if not upload:
        return data["source"]
    limit = getattr(settings, "KB_MAX_UPLOAD_BYTES", None)
    if limit is not None and upload.size > limit:  # refuse before reading it all into memory
        raise DocumentParseError(
            OwlParseError(
                f"the document is {upload.size:,} bytes; the upload limit is {limit:,} bytes "
                "(KB_MAX_UPLOAD_BYTES). Split it into several documents linked by owl:imports.",
                source=upload.name,
            )
        )
    return upload.read()


class DocumentPagination(LimitOffsetPagination):
    """At most 500 documents a page; an absurd ?limit= or ?offset= is clamped, not a database error."""

    max_limit = 500
    max_offset = 2**31 - 1

    def get_offset(self, request):
        return min(super().get_offset(request), self.max_offset)


class DocumentListApi(KnowledgeApi):
    @extend_schema(
        operation_id="documents_list",
        parameters=[
            OpenApiParameter("kind", str, enum=list(KINDS)),
            OpenApiParameter("q", str, description="search title, labels and defined IRIs"),
            OpenApiParameter("limit", int),
            OpenApiParameter("offset", int),
        ],
        responses={200: DocumentPageSerializer, 400: BAD_VALUE, 401: UNAUTHENTICATED},
    )
    def get(self, request):
        kind = request.query_params.get("kind") or None
        if kind is not None and kind not in KINDS:
            raise InvalidInputError(f"unknown kind {kind!r}; use one of: {', '.join(KINDS)}", field="kind")
        documents = selectors.document_list(user=request.user, kind=kind, q=request.query_params.get("q"))
        paginator = DocumentPagination()
        page = paginator.paginate_queryset(documents.values(*DOCUMENT_LIST_VALUES), request, view=self)
        return paginator.get_paginated_response(document_list_items(page))


class DocumentCreateApi(KnowledgeApi):
    permission_classes = [IsAuthenticated]
    parser_classes = [JSONParser, MultiPartParser, FormParser]

    @extend_schema(
        operation_id="documents_create",
        request=DocumentCreateInputSerializer,
        responses={201: DocumentSerializer} | WRITE_ERRORS,
    )
    def post(self, request):
        serializer = DocumentCreateInputSerializer(data=request.data)
        serializer.is_valid(raise_exception=True)
        data = serializer.validated_data
        upload = data.get("file")
        document = services.document_create(
            owner=request.user,
            kind=data.get("kind"),
            slug=data["slug"],
            title=data["title"],
            source=_source_of(data),
            format=data.get("format"),
            description=data["description"],
            message=data["message"],
            is_public=data["is_public"],
            source_name=upload.name if upload else None,
        )
        return Response(DocumentSerializer(document).data, status=status.HTTP_201_CREATED)


class DocumentDetailApi(KnowledgeApi):
    @extend_schema(
        operation_id="documents_retrieve", parameters=[ETAG], responses={200: DocumentDetailSerializer} | READ_ERRORS
    )
    def get(self, request, slug: str):
        document = self.visible_document(request, slug)
        imports = []
        if document.current_revision:
            # a private document's slug is not shown to those who may not read it
            imports = [
                {"iri": iri, "document": target.slug if target and services.can_view(request.user, target) else None}
                for iri, target in selectors.document_imports(revision=document.current_revision)
            ]
        data = DocumentSerializer(document).data
        data["imports"] = imports
        headers = {"ETag": revision_etag(document.current_revision)} if document.current_revision else {}
        return Response(data, headers=headers)


class RevisionListApi(KnowledgeApi):
    @extend_schema(operation_id="revisions_list", responses={200: RevisionSummarySerializer(many=True)} | READ_ERRORS)
    def get(self, request, slug: str):
        document = self.visible_document(request, slug)
        return Response(RevisionSummarySerializer(selectors.revision_list(document=document), many=True).data)


class RevisionCreateApi(KnowledgeApi):
    permission_classes = [IsAuthenticated]
    parser_classes = [JSONParser, MultiPartParser, FormParser]

    @extend_schema(
        operation_id="revisions_create",
        request=RevisionCreateInputSerializer,
        parameters=[IF_MATCH, ETAG],
        responses={201: RevisionSummarySerializer}
        | WRITE_ERRORS
        | {
            409: OpenApiResponse(StaleErrorSerializer, description="the base revision is stale"),
            412: STALE_ETAG,
            428: PRECONDITION_REQUIRED,
        },
    )
    def post(self, request, slug: str):
        document = self.visible_document(request, slug)
        serializer = RevisionCreateInputSerializer(data=request.data)
        serializer.is_valid(raise_exception=True)
        data = serializer.validated_data
        if_match = request.headers.get("If-Match")
        if if_match is None and "base_revision" not in data:
            raise PreconditionRequired(document)
        base = data.get("base_revision")
        if if_match is not None:
            base = if_match_base(document, if_match)
            if "base_revision" in data and data["base_revision"] != base:
                raise StaleRevisionError(document, data["base_revision"], document.current_revision)
        try:
            revision = services.revision_create(
                document=document,
                author=request.user,
                source=_source_of(data),
                format=data.get("format"),
                message=data["message"],
                base_revision_number=base,
            )
        except StaleRevisionError as exc:
            if if_match is None:
                raise
            raise PreconditionFailed(document, exc.current) from None  # saved between the check and the write
        return Response(
            RevisionSummarySerializer(revision).data,
            status=status.HTTP_201_CREATED,
            headers={"ETag": revision_etag(revision)},
        )


class RevisionRevertApi(KnowledgeApi):
    permission_classes = [IsAuthenticated]

    @extend_schema(
        operation_id="revisions_revert",
        request=RevisionRevertInputSerializer,
        parameters=[IF_MATCH, ETAG],
        responses={201: RevisionSummarySerializer} | WRITE_ERRORS | {412: STALE_ETAG},
    )
    def post(self, request, slug: str):
        document = self.visible_document(request, slug)
        serializer = RevisionRevertInputSerializer(data=request.data)
        serializer.is_valid(raise_exception=True)
        if request.headers.get("If-Match") is not None:  # optional here: a revert names its target
            if_match_base(document, request.headers["If-Match"])
        revision = services.revision_revert(
            document=document,
            author=request.user,
            to_number=serializer.validated_data["to_revision"],
            message=serializer.validated_data.get("message"),
        )
        return Response(
            RevisionSummarySerializer(revision).data,
            status=status.HTTP_201_CREATED,
            headers={"ETag": revision_etag(revision)},
        )


class RevisionDetailApi(KnowledgeApi):
    @extend_schema(operation_id="revisions_retrieve", responses={200: RevisionSummarySerializer} | READ_ERRORS)
    def get(self, request, slug: str, number: int):
        document = self.visible_document(request, slug)
        return Response(RevisionSummarySerializer(selectors.revision_get(document=document, number=number)).data)


class _AnyAccept(BaseContentNegotiation):
    """The source view negotiates RDF formats itself; DRF's renderers only render its errors."""

    def select_parser(self, request, parsers):
        return parsers[0] if parsers else None

    def select_renderer(self, request, renderers, format_suffix=None):
        return renderers[0], renderers[0].media_type


class RevisionSourceApi(KnowledgeApi):
    content_negotiation_class = _AnyAccept

    @extend_schema(
        operation_id="revisions_source",
        parameters=[
            ETAG,
            OpenApiParameter(
                "format",
                str,
                enum=list(FORMAT_NAMES),
                description="overrides Accept; default: the format it was uploaded in",
            ),
        ],
        responses={(200, f.content_type): OpenApiTypes.BINARY for f in FORMATS} | {400: BAD_VALUE} | READ_ERRORS,
    )
    def get(self, request, slug: str, number: int | None = None):
        document = self.visible_document(request, slug)
        revision = (
            selectors.revision_get(document=document, number=number)
            if number is not None
            else document.current_revision
        )
        if revision is None:
            raise RevisionNotFoundError(document, 1)
        try:
            fmt = negotiated_format(
                request.headers.get("Accept", ""), request.query_params.get("format"), revision.format
            )
        except ValueError as exc:
            raise InvalidInputError(str(exc), field="format") from None
        data, content_type = selectors.revision_serialize(revision=revision, format=fmt)
        response = HttpResponse(data, content_type=f"{content_type}; charset=utf-8")
        response["Content-Disposition"] = f'inline; filename="{document.slug}-r{revision.number}{fmt.extension}"'
        response["Vary"] = "Accept"
        response["ETag"] = revision_etag(revision, fmt.name)
        return response


class DocumentDiffApi(KnowledgeApi):
    @extend_schema(
        operation_id="documents_diff",
        parameters=[OpenApiParameter("from", int, required=True), OpenApiParameter("to", int, required=True)],
        responses={200: DiffSerializer, 400: BAD_VALUE} | READ_ERRORS,
    )
    def get(self, request, slug: str):
        document = self.visible_document(request, slug)
        try:
            from_number = int(request.query_params["from"])
            to_number = int(request.query_params["to"])
        except (KeyError, ValueError):
            raise InvalidInputError("give the two revision numbers as ?from=N&to=M", field="from") from None
        diff = selectors.revision_diff(document=document, from_number=from_number, to_number=to_number)
        return Response(
            DiffSerializer(
                {
                    "from_revision": from_number,
                    "to_revision": to_number,
                    "added": list(diff.added),
                    "removed": list(diff.removed),
                    "added_count": diff.added_count,
                    "removed_count": diff.removed_count,
                    "added_ntriples": diff.added_ntriples,
                    "removed_ntriples": diff.removed_ntriples,
                    "text_diff": diff.text_diff,
                }
            ).data
        )


class DocumentSourceApi(RevisionSourceApi):
    """The current revision's source (what a robot fetches when it wants "the latest")."""

    @extend_schema(
        operation_id="documents_source",
        parameters=[
            ETAG,
            OpenApiParameter(
                "format",
                str,
                enum=list(FORMAT_NAMES),
                description="overrides Accept; default: the format it was uploaded in",
            ),
        ],
        responses={(200, f.content_type): OpenApiTypes.BINARY for f in FORMATS} | {400: BAD_VALUE} | READ_ERRORS,
    )
    def get(self, request, slug: str):
        return super().get(request, slug)
