"""Services: validation before storage, immutable revisions, stale edits, revert, roles,
permissions, discussion, search."""

from __future__ import annotations

import pytest
from django.contrib.auth.models import AnonymousUser
from django.core.exceptions import PermissionDenied

from roboearth_web.knowledge import selectors, services
from roboearth_web.knowledge.exceptions import (
    DocumentParseError,
    InvalidInputError,
    RevisionNotFoundError,
    SlugTakenError,
    StaleRevisionError,
)
from roboearth_web.knowledge.models import DefinedEntity, Document, ImmutableRevisionError, Revision
from tests.factories import ROBOT_TTL, UserFactory, make_document

pytestmark = pytest.mark.django_db

ARM_TTL = ROBOT_TTL.replace("move_base", "move_arm")


def test_document_create_stores_revision_entities_and_owner_role():
    document = make_document()
    revision = document.current_revision
    assert (revision.number, revision.parent, revision.format) == (1, None, "turtle")
    assert revision.source == ROBOT_TTL and len(revision.sha256) == 64
    assert revision.triple_count == revision.added_count == 14 and revision.removed_count == 0
    assert services.role_of(document.owner, document) == "owner"
    assert set(DefinedEntity.objects.filter(revision=revision).values_list("iri", "entity_kind")) == {
        ("http://example.org/kb/tiago.owl#Tiago", "class"),
        ("http://example.org/kb/tiago.owl#tiago-robot1", "individual"),
        ("http://example.org/kb/tiago.owl#tiago-arm", "individual"),
    }


def test_parse_error_stores_nothing_and_names_the_line():
    owner = UserFactory()
    with pytest.raises(DocumentParseError) as info:
        services.document_create(
            owner=owner,
            kind="robot",
            slug="broken",
            title="Broken",
            source=ROBOT_TTL.replace("owl:Class ;", "owl:Class ; }", 1),
        )
    assert info.value.line == 11 and info.value.column is not None
    assert not Document.objects.exists() and not Revision.objects.exists()


def test_slug_taken_and_bad_kind_are_typed_errors():
    make_document()
    with pytest.raises(SlugTakenError):
        make_document()
    with pytest.raises(InvalidInputError, match="unknown kind 'map'"):
        make_document(slug="other", kind="map")


def test_revision_chain_stale_edit_and_revert():
    document = make_document()
    owner = document.owner
    second = services.revision_create(
        document=document, author=owner, source=ARM_TTL, message="move_arm", base_revision_number=1
    )
    assert (second.number, second.parent.number, second.added_count, second.removed_count) == (2, 1, 4, 4)
    assert "move_arm" in second.added_triples and "move_base" in second.removed_triples
    with pytest.raises(StaleRevisionError) as info:
        services.revision_create(
            document=document, author=owner, source=ROBOT_TTL, message="late", base_revision_number=1
        )
    assert info.value.current_number == 2 and info.value.base_number == 1
    assert "revision 2" in str(info.value)
    assert Revision.objects.filter(document=document).count() == 2
    third = services.revision_revert(document=document, author=owner, to_number=1)
    document.refresh_from_db()
    assert document.current_revision == third and third.source == ROBOT_TTL and third.number == 3
    assert third.message == "Revert to revision 1"
    with pytest.raises(RevisionNotFoundError):
        services.revision_revert(document=document, author=owner, to_number=7)


def test_revisions_are_immutable():
    revision = make_document().current_revision
    revision.message = "rewritten history"
    with pytest.raises(ImmutableRevisionError):
        revision.save()
    revision.refresh_from_db()
    assert revision.message == "Initial revision"


def test_permissions_follow_roles():
    owner = UserFactory(username="owner")
    editor = UserFactory(username="editor")
    viewer = UserFactory(username="viewer")
    stranger = UserFactory(username="stranger")
    document = make_document(owner=owner, is_public=False)
    services.role_grant(document=document, user=editor, role="editor", granted_by=owner)
    services.role_grant(document=document, user=viewer, role="viewer", granted_by=owner)
    anonymous = AnonymousUser()
    with pytest.raises(PermissionDenied):
        services.check_can_view(anonymous, document)
    with pytest.raises(PermissionDenied):
        services.check_can_view(stranger, document)
    services.check_can_view(viewer, document)
    with pytest.raises(PermissionDenied):
        services.check_can_edit(viewer, document)
    services.check_can_edit(editor, document)
    with pytest.raises(PermissionDenied):
        services.check_can_admin(editor, document)
    with pytest.raises(PermissionDenied):
        services.revision_create(document=document, author=viewer, source=ARM_TTL, message="x", base_revision_number=1)
    with pytest.raises(PermissionDenied):
        services.role_grant(document=document, user=stranger, role="editor", granted_by=editor)
    services.revision_create(document=document, author=editor, source=ARM_TTL, message="ok", base_revision_number=1)
    services.role_revoke(document=document, user=editor, revoked_by=owner)
    document = Document.objects.get(pk=document.pk)
    assert services.role_of(editor, document) is None
    with pytest.raises(InvalidInputError):
        services.role_revoke(document=document, user=owner, revoked_by=owner)
    # private documents are listed only for those who may see them
    assert list(selectors.document_list(user=anonymous)) == []
    assert list(selectors.document_list(user=viewer)) == [document]
    public = make_document(owner=owner, slug="public-tiago")
    services.check_can_view(anonymous, public)


def test_search_by_title_label_and_defined_iri():
    make_document()
    make_document(
        slug="pr2",
        title="PR2",
        source=ROBOT_TTL.replace("tiago", "pr2").replace("TIAGo mobile manipulator", "Personal Robot 2"),
    )
    slugs = lambda **kw: [d.slug for d in selectors.document_list(user=None, **kw)]  # noqa: E731
    assert slugs(q="mobile manipulator") == ["tiago"]
    assert slugs(q="pr2.owl#pr2-robot1") == ["pr2"]
    assert slugs(q="Personal Robot") == ["pr2"]
    assert slugs(q="robot1") == ["pr2", "tiago"]
    assert slugs(kind="recipe") == []


def test_discussion_threads_and_comments():
    document = make_document()
    reader = UserFactory(username="reader")
    thread = services.thread_create(
        document=document,
        author=reader,
        title="Is move_base right?",
        body="TIAGo also has an arm.",
        entity_iri="http://example.org/kb/tiago.owl#Tiago",
    )
    services.comment_create(thread=thread, author=document.owner, body="Added move_arm in r2.")
    assert [c.body for c in thread.comments.all()] == ["TIAGo also has an arm.", "Added move_arm in r2."]
    stranger = UserFactory(username="stranger")
    with pytest.raises(PermissionDenied):
        services.thread_set_status(thread=thread, user=stranger, status="closed")
    services.thread_set_status(thread=thread, user=reader, status="closed")
    with pytest.raises(InvalidInputError, match="closed"):
        services.comment_create(thread=thread, author=reader, body="one more thing")
    assert list(selectors.document_threads(document=document, status="closed")) == [thread]
    assert list(selectors.document_threads(document=document, entity_iri="http://example.org/kb/tiago.owl#Tiago")) == [
        thread
    ]


def test_serialize_in_every_format_and_original_bytes_kept():
    revision = make_document().current_revision
    data, content_type = selectors.revision_serialize(revision=revision, format="turtle")
    assert data == ROBOT_TTL.encode() and content_type == "text/turtle"
    for name, expected in (
        ("xml", "application/rdf+xml"),
        ("nt", "application/n-triples"),
        ("json-ld", "application/ld+json"),
    ):
        data, content_type = selectors.revision_serialize(revision=revision, format=name)
        assert content_type == expected and len(data) > 100
    with pytest.raises(InvalidInputError):
        selectors.revision_serialize(revision=revision, format="owl-functional")


def test_summary_selector_and_imports_selector():
    document = make_document()
    summary = selectors.revision_summary(revision=document.current_revision)
    assert summary.ontology_iri == "http://example.org/kb/tiago.owl"
    assert selectors.document_imports(revision=document.current_revision) == [
        ("package://ias_knowledge_base/owl/knowrob.owl", None)
    ]
    knowrob = make_document(
        slug="knowrob",
        kind="ontology",
        title="KnowRob",
        source="""
@prefix owl: <http://www.w3.org/2002/07/owl#> .
<http://ias.cs.tum.edu/kb/knowrob.owl> a owl:Ontology .
<http://ias.cs.tum.edu/kb/knowrob.owl#Robot> a owl:Class .""",
    )
    assert selectors.document_imports(revision=document.current_revision) == [
        ("package://ias_knowledge_base/owl/knowrob.owl", knowrob)
    ]
    assert list(selectors.document_imported_by(document=knowrob)) == [document]


def test_hostile_upload_is_refused_and_nothing_stored():
    from tests.owl.test_owl_parsing import BILLION_LAUGHS  # noqa: F401 - same attack file as the parser tests

    owner = UserFactory()
    with pytest.raises(DocumentParseError) as info:
        services.document_create(owner=owner, kind="ontology", slug="lol", title="lol", source=BILLION_LAUGHS)
    assert "nested entities" in str(info.value)
    assert not Document.objects.exists()


def test_upload_size_limit_comes_from_settings(settings):
    settings.KB_MAX_UPLOAD_BYTES = 200
    with pytest.raises(DocumentParseError, match="upload limit is 200 bytes"):
        make_document()


def test_non_utf8_xml_with_declared_encoding_is_kept_byte_for_byte():
    text = (
        '<?xml version="1.0" encoding="ISO-8859-1"?>\n'
        '<rdf:RDF xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#" '
        'xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#" xmlns:owl="http://www.w3.org/2002/07/owl#">'
        '<owl:NamedIndividual rdf:about="http://example.org/kb/kueche.owl#Kuehlschrank">'
        "<rdfs:label>K\u00fchlschrank</rdfs:label></owl:NamedIndividual></rdf:RDF>\n"
    )
    raw = text.encode("iso-8859-1")
    document = make_document(slug="kueche", kind="environment", title="K\u00fcche", source=raw)
    revision = document.current_revision
    assert revision.source_bytes == raw and revision.source_encoding == "ISO-8859-1"
    assert DefinedEntity.objects.get(revision=revision).label == "K\u00fchlschrank"


def test_conflict_diff_of_an_unsaved_edit_against_the_newer_revision():
    document = make_document()
    services.revision_create(
        document=document, author=document.owner, source=ARM_TTL, message="arm", base_revision_number=1
    )
    document.refresh_from_db()
    mine = ROBOT_TTL.replace('"tiago 1"', '"tiago one"')
    diff = selectors.revision_diff_with_source(revision=document.current_revision, source=mine)
    assert 'tiago:tiago-robot1 label "tiago one"' in diff.added
    assert "tiago:Tiago subClassOf (srdl2-cap:hasCapability some srdl2-cap:move_base)" in diff.added
    assert "+++ your edit" in diff.text_diff
    with pytest.raises(DocumentParseError):
        selectors.revision_diff_with_source(revision=document.current_revision, source=mine + " garbage")


def test_parse_errors_survive_pickling_for_job_results():
    import pickle

    from planner.owl.parsing import OwlParseError

    error = OwlParseError("mismatched tag", source="cabinet.owl", line=38, column=7)
    again = pickle.loads(pickle.dumps(error))
    assert (again.line, again.column, str(again)) == (38, 7, "cabinet.owl:38:7: mismatched tag")


def test_reimport_with_a_kind_sets_it_whether_or_not_the_file_changed_and_only_for_editors():
    owner, stranger = UserFactory(username="owner"), UserFactory(username="stranger")
    services.document_import(owner=owner, source=ROBOT_TTL.encode(), file_name="tiago.ttl")
    assert Document.objects.get(slug="tiago").kind == "robot"
    changed = services.document_import(owner=owner, source=ARM_TTL.encode(), file_name="tiago.ttl", kind="recipe")
    assert changed.changed and changed.revision.number == 2
    assert Document.objects.get(slug="tiago").kind == "recipe"  # was left "robot"
    # someone who may not edit the document cannot relabel it by re-importing the same file
    with pytest.raises(PermissionDenied):
        services.document_import(owner=stranger, source=ARM_TTL.encode(), file_name="tiago.ttl", kind="ontology")
    assert Document.objects.get(slug="tiago").kind == "recipe"
    unchanged = services.document_import(owner=stranger, source=ARM_TTL.encode(), file_name="tiago.ttl")
    assert not unchanged.changed  # re-importing unchanged files needs no rights


KNOWROB_TTL = """
@prefix owl: <http://www.w3.org/2002/07/owl#> .
<http://ias.cs.tum.edu/kb/knowrob.owl> a owl:Ontology .
<http://ias.cs.tum.edu/kb/knowrob.owl#Robot> a owl:Class ."""


def _imports(document):
    document.refresh_from_db()
    return [
        (iri, target.slug if target else None)
        for iri, target in selectors.document_imports(revision=document.current_revision)
    ]


def test_import_resolution_is_stored_on_write_and_only_read_afterwards(monkeypatch):
    tiago = make_document()
    knowrob = make_document(slug="knowrob", kind="ontology", title="KnowRob", source=KNOWROB_TTL)

    def no_resolving(*args, **kwargs):
        raise AssertionError("a read resolved an import again")

    monkeypatch.setattr(services, "resolve_import", no_resolving)
    assert _imports(tiago) == [("package://ias_knowledge_base/owl/knowrob.owl", "knowrob")]
    assert list(selectors.document_imported_by(document=knowrob)) == [tiago]


def test_stored_import_resolution_follows_the_imported_documents_changes():
    tiago = make_document()
    knowrob = make_document(slug="knowrob", kind="ontology", title="KnowRob", source=KNOWROB_TTL)
    mirror = make_document(slug="knowrob-mirror", kind="recipe", title="Mirror", source=KNOWROB_TTL)
    assert _imports(tiago) == [("package://ias_knowledge_base/owl/knowrob.owl", "knowrob")]
    # knowrob's new revision declares another ontology IRI: the import now means the other copy
    services.revision_create(
        document=knowrob,
        author=knowrob.owner,
        source=KNOWROB_TTL.replace("kb/knowrob.owl", "kb/knowrob-2.owl"),
        message="renamed",
        base_revision_number=1,
    )
    assert _imports(tiago) == [("package://ias_knowledge_base/owl/knowrob.owl", "knowrob-mirror")]
    # back to knowrob.owl, and a supporting ontology is preferred to a recipe that reuses its IRI
    services.revision_revert(document=knowrob, author=knowrob.owner, to_number=1)
    assert _imports(tiago) == [("package://ias_knowledge_base/owl/knowrob.owl", "knowrob")]
    services.document_update(document=knowrob, user=knowrob.owner, kind="recipe")
    services.document_update(document=mirror, user=mirror.owner, kind="ontology")
    assert _imports(tiago) == [("package://ias_knowledge_base/owl/knowrob.owl", "knowrob-mirror")]
    # a deleted document (the admin can delete) leaves the import to the one that remains, or to none
    Document.objects.get(slug="knowrob-mirror").delete()
    assert _imports(tiago) == [("package://ias_knowledge_base/owl/knowrob.owl", "knowrob")]
    Document.objects.get(slug="knowrob").delete()
    assert _imports(tiago) == [("package://ias_knowledge_base/owl/knowrob.owl", None)]


def _ontology(name: str, *imports: str) -> str:
    lines = [
        "@prefix owl: <http://www.w3.org/2002/07/owl#> .",
        f"<http://example.org/kb/{name}.owl> a owl:Ontology"
        + "".join(f" ; owl:imports <http://example.org/kb/{i}.owl>" for i in imports)
        + " .",
        f"<http://example.org/kb/{name}.owl#Thing{name}> a owl:Class .",
    ]
    return "\n".join(lines) + "\n"


def test_import_closure_is_breadth_first_in_a_query_per_level(django_assert_num_queries):
    owner = UserFactory()
    docs = {}
    for name, imports in (("d", ()), ("c", ("d",)), ("b", ("d", "missing")), ("a", ("c", "b", "a"))):
        docs[name] = make_document(
            owner=owner, slug=name, kind="ontology", title=name, source=_ontology(name, *imports)
        )
    for document in docs.values():
        document.refresh_from_db()
    with django_assert_num_queries(4):  # the given revisions, then one query per level (b and c, d, none)
        closure = selectors.import_closure([docs["a"]], with_source=False)
    assert [r.document.slug for r in closure] == ["a", "b", "c", "d"]  # each level in import IRI order
    assert all("source" in r.get_deferred_fields() for r in closure)
    assert [r.document.slug for r in selectors.import_closure([docs["c"], docs["a"]])] == ["c", "a", "d", "b"]


def test_a_utf16_upload_with_a_byte_order_mark_is_read_and_kept_byte_for_byte():
    raw = ROBOT_TTL.encode("utf-16")  # with its byte-order mark
    document = make_document(source=raw)
    revision = document.current_revision
    assert revision.source == ROBOT_TTL and revision.triple_count == 14
    assert revision.source_bytes == raw


def test_undecodable_bytes_are_refused_naming_the_file_and_the_byte():
    raw = ROBOT_TTL.replace("TIAGo", "TIAGó").encode("latin-1")
    with pytest.raises(DocumentParseError) as info:
        services.document_import(owner=UserFactory(), source=raw, file_name="tiago.ttl", kind="robot")
    message = str(info.value)
    assert message.startswith("tiago.ttl:") and "0xf3" in message and "<string>" not in message
    assert not Document.objects.exists()
