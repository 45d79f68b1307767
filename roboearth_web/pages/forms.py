"""Browser forms of the knowledge base. They only shape and check input; the services decide.

A form never parses OWL: a parse error is the knowledge base's verdict (``DocumentParseError``) and is
shown by the view next to the user's unchanged text.
"""

from __future__ import annotations

from django import forms
from django.conf import settings
from django.contrib.auth import get_user_model
from django.utils.text import slugify

from planner.owl.formats import FORMATS, format_for_filename
from roboearth_web.knowledge.models import KIND_CHOICES

FORMAT_CHOICES = (("", "Detect from the content"),) + tuple((f.name, f.label) for f in FORMATS)
ROLE_CHOICES = (("editor", "Editor (may change the document)"), ("viewer", "Viewer (may read it when private)"))


def max_upload_bytes() -> int:
    return int(settings.KB_MAX_UPLOAD_BYTES)


def text_for_display(data: bytes) -> str:
    """An uploaded file's text to put back in the editor after a parse error (the service decodes
    for real, honouring an XML encoding declaration)."""
    return data.decode("utf-8", errors="replace").lstrip("\ufeff")


def newline_of(text: str) -> str:
    r"""The line ending a stored source uses ("\r\n" when most of its lines end so, else "\n")."""
    crlf = text.count("\r\n")
    return "\r\n" if crlf and crlf * 2 > text.count("\n") else "\n"


def with_newlines(text: str, newline: str) -> str:
    """Browsers send a textarea's lines ended by CRLF whatever the file used; put the document's own
    line ending back so an edit of one line is a one-line change in the text diff."""
    text = text.replace("\r\n", "\n").replace("\r", "\n")
    return text if newline == "\n" else text.replace("\n", newline)


def _check_size(text: str, *, name: str) -> None:
    size = len(text.encode("utf-8"))
    limit = max_upload_bytes()
    if size > limit:
        raise forms.ValidationError(
            f"{name} is {size:,} bytes; the knowledge base accepts at most {limit:,} bytes "
            "(setting KB_MAX_UPLOAD_BYTES)."
        )


class SearchForm(forms.Form):
    q = forms.CharField(
        required=False,
        label="Search",
        max_length=500,
        widget=forms.TextInput(
            attrs={"type": "search", "placeholder": "Title, label or IRI, e.g. PuttingSomethingSomewhere"}
        ),
    )
    kind = forms.ChoiceField(required=False, choices=[("", "All kinds")] + list(KIND_CHOICES))


class DocumentUploadForm(forms.Form):
    """A new document: its identity, and its first revision from a file or pasted text."""

    kind = forms.ChoiceField(choices=[("", "Detect from the content")] + list(KIND_CHOICES), required=False)
    title = forms.CharField(max_length=200, required=False, help_text="Leave empty to use the file name.")
    slug = forms.SlugField(
        max_length=120, required=False, help_text="The stable identifier in URLs; derived from the title when empty."
    )
    description = forms.CharField(required=False, widget=forms.Textarea(attrs={"rows": 3}))
    format = forms.ChoiceField(choices=FORMAT_CHOICES, required=False)
    file = forms.FileField(required=False, label="Upload a file")
    source = forms.CharField(
        required=False,
        strip=False,
        label="or paste the source",
        widget=forms.Textarea(attrs={"class": "source-editor", "rows": 18, "spellcheck": "false"}),
    )
    is_public = forms.BooleanField(required=False, initial=True, label="Public (anyone may read it)")
    message = forms.CharField(max_length=500, required=False, initial="Initial revision", label="Revision message")

    def clean(self):
        data = super().clean()
        upload = data.get("file")
        pasted = data.get("source") or ""
        if upload and pasted.strip():
            raise forms.ValidationError("Give either a file or pasted text, not both.")
        if not upload and not pasted.strip():
            raise forms.ValidationError("Upload a file or paste the OWL source.")
        if upload:
            if upload.size > max_upload_bytes():
                self.add_error(
                    "file",
                    forms.ValidationError(
                        f"{upload.name} is {upload.size:,} bytes; the knowledge base accepts at most "
                        f"{max_upload_bytes():,} bytes (setting KB_MAX_UPLOAD_BYTES)."
                    ),
                )
                return data
            data["source_data"] = upload.read()  # bytes: the knowledge base decodes them
            data["source_text"] = text_for_display(data["source_data"])
            data["source_name"] = upload.name
            by_name = format_for_filename(upload.name)
            if not data.get("format") and by_name is not None:
                data["format"] = by_name.name
            stem, dot, _ = upload.name.rpartition(".")
            base_name = stem if dot else upload.name
        else:
            try:
                _check_size(pasted, name="The pasted source")
            except forms.ValidationError as error:
                self.add_error("source", error)
                return data
            data["source_data"] = data["source_text"] = pasted = with_newlines(pasted, "\n")
            data["source_name"] = None
            base_name = ""
        if not data.get("title"):
            if not base_name:
                self.add_error("title", "Give a title (there is no file name to take it from).")
                return data
            data["title"] = base_name
        if not data.get("slug"):
            data["slug"] = slugify(data["title"])[:120]
            if not data["slug"]:
                self.add_error("slug", "Give an identifier made of letters, digits, hyphens or underscores.")
        data["format"] = data.get("format") or None
        data["kind"] = data.get("kind") or None
        data["message"] = data.get("message") or "Initial revision"
        return data


class RevisionEditForm(forms.Form):
    """A new revision typed in the browser. ``base_revision`` is the revision the user started from:
    the knowledge base refuses the save when someone else saved in between."""

    source = forms.CharField(
        strip=False,
        widget=forms.Textarea(attrs={"class": "source-editor", "rows": 30, "spellcheck": "false", "wrap": "off"}),
    )
    message = forms.CharField(max_length=500, label="What changed and why")
    format = forms.ChoiceField(choices=FORMAT_CHOICES, required=False)
    base_revision = forms.IntegerField(widget=forms.HiddenInput, min_value=1)

    def __init__(self, *args, newline: str = "\n", current=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.newline = newline
        self.current = current  # the current revision, to recognise a save that changes nothing

    def clean_source(self):
        source = with_newlines(self.cleaned_data["source"], self.newline)
        if not source.strip():
            raise forms.ValidationError("The source is empty; a document needs at least its ontology header.")
        _check_size(source, name="The source")
        return source

    def clean_format(self):
        return self.cleaned_data.get("format") or None

    def clean(self):
        data = super().clean()
        current = self.current
        if (
            current is not None
            and data.get("base_revision") == current.number
            and data.get("source") == current.source
            and data.get("format") in (None, current.format)
        ):
            raise forms.ValidationError(
                f"Your text is identical to revision {current.number}; there is nothing to save."
            )
        return data


class DocumentSettingsForm(forms.Form):
    """What a document is called and who may read it; its content changes only through revisions."""

    title = forms.CharField(max_length=300)
    kind = forms.ChoiceField(choices=KIND_CHOICES)
    description = forms.CharField(required=False, widget=forms.Textarea(attrs={"rows": 4}))
    is_public = forms.BooleanField(required=False, label="Public (anyone may read it)")

    def __init__(self, *args, may_change_visibility: bool = False, **kwargs):
        super().__init__(*args, **kwargs)
        if not may_change_visibility:
            self.fields["is_public"].disabled = True
            self.fields["is_public"].help_text = "Only the owner may change who can read the document."


class RevertForm(forms.Form):
    message = forms.CharField(max_length=500, required=False)


class DiffForm(forms.Form):
    """``?from=&to=`` on the diff page; both are revision numbers of the same document."""

    from_number = forms.IntegerField(min_value=1, label="From revision")
    to_number = forms.IntegerField(min_value=1, label="To revision")

    def __init__(self, query, *args, **kwargs):
        data = {"from_number": query.get("from"), "to_number": query.get("to")}
        super().__init__(data, *args, **kwargs)


class RoleGrantForm(forms.Form):
    username = forms.CharField(max_length=150, label="User name")
    role = forms.ChoiceField(choices=ROLE_CHOICES)

    def __init__(self, *args, document=None, **kwargs):
        super().__init__(*args, **kwargs)
        self.document = document

    def clean_username(self):
        username = self.cleaned_data["username"].strip()
        user = get_user_model().objects.filter(**{get_user_model().USERNAME_FIELD: username}).first()
        if user is None:
            raise forms.ValidationError(f"There is no account named {username!r}.")
        if self.document is not None and user.pk == self.document.owner_id:
            raise forms.ValidationError(f"{username} owns this document; owners already may do everything.")
        self.cleaned_data["user"] = user
        return username


class RoleRevokeForm(forms.Form):
    user_id = forms.IntegerField(widget=forms.HiddenInput)

    def clean_user_id(self):
        user = get_user_model().objects.filter(pk=self.cleaned_data["user_id"]).first()
        if user is None:
            raise forms.ValidationError("That account no longer exists.")
        self.cleaned_data["user"] = user
        return user.pk


class ThreadForm(forms.Form):
    title = forms.CharField(max_length=200)
    entity_iri = forms.CharField(
        max_length=1000,
        required=False,
        label="About the entity (IRI, optional)",
        widget=forms.TextInput(attrs={"list": "entity-iris", "class": "iri"}),
    )
    body = forms.CharField(widget=forms.Textarea(attrs={"rows": 5}), label="First comment")


class CommentForm(forms.Form):
    body = forms.CharField(widget=forms.Textarea(attrs={"rows": 4}), label="Comment")


class ThreadStatusForm(forms.Form):
    status = forms.ChoiceField(choices=(("open", "Open"), ("closed", "Closed")))
