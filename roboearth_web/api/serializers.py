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
        allow_null=True,
        help_text=(
            "the revision number this edit is based on; 409 if it is no longer current. null: replace whatever is current"
        ),
    )


class RevisionRevertInputSerializer(serializers.Serializer):
    to_revision = serializers.IntegerField(min_value=1)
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
