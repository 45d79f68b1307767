"""The upload and edit forms: they shape input (file or paste, size, encoding, names) and never parse OWL."""

from __future__ import annotations

from django.core.files.uploadedfile import SimpleUploadedFile
from django.test import override_settings

from roboearth_web.pages.forms import DiffForm, DocumentUploadForm, RevisionEditForm

CUP_TTL = b"""@prefix owl: <http://www.w3.org/2002/07/owl#> .
<http://example.org/kb/cup.owl> a owl:Ontology .
<http://example.org/kb/cup.owl#Cup> a owl:Class .
"""


def upload_form(data=None, file=None):
    fields = {"kind": "ontology", "is_public": "on", **(data or {})}
    return DocumentUploadForm(fields, {"file": file} if file else {})


def test_file_upload_takes_title_slug_and_format_from_the_file_name():
    form = upload_form(file=SimpleUploadedFile("Cup Model.ttl", CUP_TTL))
    assert form.is_valid(), form.errors
    data = form.cleaned_data
    assert (data["title"], data["slug"], data["format"]) == ("Cup Model", "cup-model", "turtle")
    assert data["source_text"] == CUP_TTL.decode()


def test_owl_file_name_means_rdf_xml(corpus_path):
    path = corpus_path("knowrob_knowrob__mod_srdl_owl_srdl2.owl")
    form = upload_form({"title": "SRDL 2"}, SimpleUploadedFile(path.name, path.read_bytes()))
    assert form.is_valid(), form.errors
    assert form.cleaned_data["format"] == "xml"
    assert form.cleaned_data["slug"] == "srdl-2"
    assert form.cleaned_data["source_text"].startswith("<?xml")


def test_pasted_text_needs_a_title_and_keeps_whitespace():
    pasted = "\n  " + CUP_TTL.decode()
    form = upload_form({"source": pasted})
    assert not form.is_valid()
    assert "title" in form.errors
    form = upload_form({"source": pasted, "title": "Cup"})
    assert form.is_valid(), form.errors
    assert form.cleaned_data["source_text"] == pasted
    assert form.cleaned_data["format"] is None  # the knowledge base detects it


def test_file_and_paste_together_are_refused():
    form = upload_form({"source": CUP_TTL.decode(), "title": "x"}, SimpleUploadedFile("cup.ttl", CUP_TTL))
    assert not form.is_valid()
    assert "not both" in str(form.non_field_errors())


def test_neither_file_nor_paste_is_refused():
    form = upload_form({"title": "Cup"})
    assert not form.is_valid()
    assert "Upload a file or paste" in str(form.non_field_errors())


@override_settings(KB_MAX_UPLOAD_BYTES=100)
def test_size_limit_applies_to_files_and_pastes():
    big = CUP_TTL * 2
    form = upload_form(file=SimpleUploadedFile("cup.ttl", big))
    assert not form.is_valid()
    assert "at most 100 bytes" in str(form.errors["file"])
    form = upload_form({"title": "Cup", "source": big.decode()})
    assert not form.is_valid()
    assert "KB_MAX_UPLOAD_BYTES" in str(form.errors["source"])


def test_file_bytes_reach_the_knowledge_base_unchanged():
    """Decoding is the knowledge base's job (it honours an XML encoding declaration)."""
    latin1 = '<?xml version="1.0" encoding="ISO-8859-1"?>\n<rdf:RDF><!-- K\u00fcche --></rdf:RDF>'.encode("latin-1")
    form = upload_form(file=SimpleUploadedFile("kitchen.owl", latin1))
    assert form.is_valid(), form.errors
    assert form.cleaned_data["source_data"] == latin1
    assert form.cleaned_data["source_name"] == "kitchen.owl"
    assert "K\ufffdche" in form.cleaned_data["source_text"]  # only for showing it back


def test_kind_may_be_left_to_detection():
    form = upload_form({"kind": "", "title": "Cup", "source": CUP_TTL.decode()})
    assert form.is_valid(), form.errors
    assert form.cleaned_data["kind"] is None


def test_edit_form_requires_base_revision_and_message():
    form = RevisionEditForm({"source": CUP_TTL.decode()})
    assert not form.is_valid()
    assert {"base_revision", "message"} <= set(form.errors)
    form = RevisionEditForm({"source": CUP_TTL.decode(), "message": "add Cup", "base_revision": "3"})
    assert form.is_valid(), form.errors
    assert form.cleaned_data["base_revision"] == 3 and form.cleaned_data["format"] is None


def test_diff_form_reads_from_and_to():
    form = DiffForm({"from": "2", "to": "5"})
    assert form.is_valid()
    assert (form.cleaned_data["from_number"], form.cleaned_data["to_number"]) == (2, 5)
    assert not DiffForm({"from": "two", "to": "5"}).is_valid()
