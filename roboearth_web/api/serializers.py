"""Small input and output serializers of the REST API (names are unique: they become OpenAPI
component names)."""

from __future__ import annotations

from rest_framework import serializers

from planner.owl.formats import FORMAT_NAMES
from roboearth_web.knowledge.models import KINDS


class RevisionSummarySerializer(serializers.Serializer):
    number = serializers.IntegerField()
    author = serializers.CharField(source="author.username", default=None, allow_null=True)
    message = serializers.CharField()
    created_at = serializers.DateTimeField()
    format = serializers.CharField()
    sha256 = serializers.CharField()
    triple_count = serializers.IntegerField()
    added_count = serializers.IntegerField()
    removed_count = serializers.IntegerField()
    parent = serializers.IntegerField(source="parent.number", default=None, allow_null=True)


class DocumentSerializer(serializers.Serializer):
    slug = serializers.CharField()
    kind = serializers.ChoiceField(choices=KINDS)
    title = serializers.CharField()
    description = serializers.CharField()
    owner = serializers.CharField(source="owner.username")
    ontology_iri = serializers.CharField()
    is_public = serializers.BooleanField()
    current_revision = RevisionSummarySerializer(allow_null=True)
    created_at = serializers.DateTimeField()
    updated_at = serializers.DateTimeField()


# The document list is what robots poll: it is built from one values() query instead of model instances
# and nested serializers (same output as DocumentSerializer; a test compares them).
DOCUMENT_LIST_VALUES = (
    "slug",
    "kind",
    "title",
    "description",
    "owner__username",
    "ontology_iri",
    "is_public",
    "created_at",
    "updated_at",
    "current_revision_id",
    "current_revision__number",
    "current_revision__author__username",
    "current_revision__message",
    "current_revision__created_at",
    "current_revision__format",
    "current_revision__sha256",
    "current_revision__triple_count",
    "current_revision__added_count",
    "current_revision__removed_count",
    "current_revision__parent__number",
)
_DATETIME = serializers.DateTimeField()


def document_list_items(rows) -> list[dict]:
    """``DocumentSerializer(many=True).data`` for rows of ``queryset.values(*DOCUMENT_LIST_VALUES)``."""
    items = []
    for row in rows:
        revision = None
        if row["current_revision_id"] is not None:
            revision = {
                "number": row["current_revision__number"],
                "author": row["current_revision__author__username"],
                "message": row["current_revision__message"],
                "created_at": _DATETIME.to_representation(row["current_revision__created_at"]),
                "format": row["current_revision__format"],
                "sha256": row["current_revision__sha256"],
                "triple_count": row["current_revision__triple_count"],
                "added_count": row["current_revision__added_count"],
                "removed_count": row["current_revision__removed_count"],
                "parent": row["current_revision__parent__number"],
            }
        items.append(
            {
                "slug": row["slug"],
                "kind": row["kind"],
                "title": row["title"],
                "description": row["description"],
                "owner": row["owner__username"],
                "ontology_iri": row["ontology_iri"],
                "is_public": row["is_public"],
                "current_revision": revision,
                "created_at": _DATETIME.to_representation(row["created_at"]),
                "updated_at": _DATETIME.to_representation(row["updated_at"]),
            }
        )
    return items


class DocumentPageSerializer(serializers.Serializer):
    """One page of the document list (limit/offset pagination)."""

    count = serializers.IntegerField(help_text="documents matching, on all pages")
    next = serializers.URLField(allow_null=True, help_text="the next page, or null")
    previous = serializers.URLField(allow_null=True, help_text="the previous page, or null")
    results = DocumentSerializer(many=True)


class ImportLinkSerializer(serializers.Serializer):
    iri = serializers.CharField()
    document = serializers.CharField(
        allow_null=True,
        help_text=("slug of the document it resolves to, or null (not in the knowledge base, or private)"),
    )


class DocumentDetailSerializer(DocumentSerializer):
    imports = ImportLinkSerializer(many=True)


class SourceInputMixin(serializers.Serializer):
    source = serializers.CharField(required=False, trim_whitespace=False, help_text="the document text")
    file = serializers.FileField(required=False, help_text="or the document as an uploaded file")
    format = serializers.ChoiceField(
        choices=FORMAT_NAMES,
        required=False,
        allow_null=True,
        help_text="guessed from the content (or file name) when omitted",
    )

    def validate(self, attrs):
        if bool(attrs.get("source")) == bool(attrs.get("file")):
            raise serializers.ValidationError("give the document either as 'source' text or as a 'file'")
        return attrs


class DocumentCreateInputSerializer(SourceInputMixin):
    slug = serializers.SlugField(max_length=120)
    title = serializers.CharField(max_length=300)
    kind = serializers.ChoiceField(
        choices=KINDS, required=False, allow_null=True, help_text="guessed from the content when omitted"
    )
    description = serializers.CharField(required=False, default="", allow_blank=True)
    is_public = serializers.BooleanField(required=False, default=True)
    message = serializers.CharField(required=False, default="Initial revision", max_length=500)


class RevisionCreateInputSerializer(SourceInputMixin):
    message = serializers.CharField(max_length=500)
    base_revision = serializers.IntegerField(
        required=False,
        allow_null=True,
        help_text=(
            "the revision number this edit is based on; 409 if it is no longer current. "
            "null: replace whatever is current. Or send If-Match with the revision's ETag instead "
            "(one of the two is required: 428)"
        ),
    )


class RevisionRevertInputSerializer(serializers.Serializer):
    to_revision = serializers.IntegerField(min_value=1, max_value=2**31 - 1)
    message = serializers.CharField(required=False, allow_null=True, max_length=500)


class DiffSerializer(serializers.Serializer):
    from_revision = serializers.IntegerField()
    to_revision = serializers.IntegerField()
    added = serializers.ListField(child=serializers.CharField())
    removed = serializers.ListField(child=serializers.CharField())
    added_count = serializers.IntegerField()
    removed_count = serializers.IntegerField()
    added_ntriples = serializers.CharField()
    removed_ntriples = serializers.CharField()
    text_diff = serializers.CharField()


class ErrorSerializer(serializers.Serializer):
    detail = serializers.CharField()
    line = serializers.IntegerField(required=False, allow_null=True)
    column = serializers.IntegerField(required=False, allow_null=True)
    field = serializers.CharField(required=False)


class StaleErrorSerializer(serializers.Serializer):
    detail = serializers.CharField()
    base_revision = serializers.IntegerField(allow_null=True)
    current_revision = serializers.IntegerField(allow_null=True)


class TokenSerializer(serializers.Serializer):
    token = serializers.CharField(help_text='send it as "Authorization: Token <token>"; it is not shown again')
    name = serializers.CharField(help_text="the robot or device it is for")
    key = serializers.CharField(help_text="the token's first characters, which identify it in lists")
    created = serializers.DateTimeField()
    expiry = serializers.DateTimeField(allow_null=True, help_text="null: valid until revoked")


class DetailSerializer(serializers.Serializer):
    detail = serializers.CharField()


class ThrottledSerializer(serializers.Serializer):
    detail = serializers.CharField()
    retry_after = serializers.IntegerField(required=False, help_text="seconds (also in the Retry-After header)")
