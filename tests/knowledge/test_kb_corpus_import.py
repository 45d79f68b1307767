"""import_owl on the real KnowRob/RoboEarth corpus: kinds, triple counts, rejections, imports."""

from __future__ import annotations

import io

import pytest
import rdflib
from django.core.management import call_command

from roboearth_web.knowledge.models import Document, Revision
from roboearth_web.knowledge.selectors import document_imports
from tests.corpus_index import corpus_kinds


def _run_import(*paths):
    out = io.StringIO()
    try:
        call_command("import_owl", *map(str, paths), stdout=out)
        status = 0
    except SystemExit as exc:
        status = exc.code
    return status, out.getvalue().splitlines()


@pytest.mark.django_db
def test_corpus_import_kinds_counts_rejections_and_imports(corpus_dir):
    corpus = corpus_dir / "owl"
    kinds = corpus_kinds(corpus_dir)
    assert len(kinds) == 20
    status, lines = _run_import(corpus)
    assert status == 1
    rejected = [line for line in lines if line.startswith("rejected ")]
    accepted = [line for line in lines if line.startswith("imported /")]
    # rdflib itself accepts 18 of the 20 files; the corpus README once spoke of three malformed ones, but only
    # these two are malformed XML (both are rejected by rdflib too).
    assert lines[-1] == f"imported {len(accepted)}, rejected {len(rejected)}" == "imported 18, rejected 2"
    assert any("cabinet_model.owl:38:7:" in line and "mismatched tag" in line for line in rejected)
    assert any("exploration-recipe.owl:715:8:" in line and "invalid token" in line for line in rejected)

    for path in sorted(corpus.glob("*.owl")):
        document = Document.objects.filter(slug=path.stem.lower()).first()
        try:
            expected = len(rdflib.Graph().parse(path, format="xml"))
        except Exception:  # noqa: BLE001 - rdflib's verdict is the oracle
            assert document is None, path.name
            continue
        assert document is not None, path.name
        assert document.kind == kinds[path.name], path.name
        revision = document.current_revision
        assert revision.triple_count == expected == revision.added_count, path.name
        assert revision.source_bytes == path.read_bytes()

    def imports_of(stem):
        document = Document.objects.get(slug=stem)
        return {iri: (doc.slug if doc else None) for iri, doc in document_imports(revision=document.current_revision)}

    knowrob = "knowrob_knowrob__ias_knowledge_base_owl_knowrob"
    # package:// form, by file name
    assert imports_of("knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map") == {
        "package://ias_knowledge_base/owl/knowrob.owl": knowrob
    }
    assert imports_of("knowrob_knowrob__mod_srdl_owl_pr2") == {
        "package://mod_srdl/owl/srdl2-comp.owl": "knowrob_knowrob__mod_srdl_owl_srdl2-comp"
    }
    # file:///home/... form, by file name (roboearth.owl is the ontology, not the recipe reusing its IRI)
    stacks = "file:///home/flavio/Works/Roboearth_iaslab/stacks"
    assert imports_of("flavoi_roboearth__re_ontology_owl_amigo") == {
        f"{stacks}/roboearth/re_ontology/owl/roboearth.owl": "flavoi_roboearth__re_ontology_owl_roboearth"
    }
    assert imports_of("flavoi_roboearth__re_ontology_owl_roboearth") == {
        f"{stacks}/knowrob/ias_knowledge_base/owl/knowrob.owl": knowrob,
        f"{stacks}/knowrob/mod_srdl/owl/srdl2.owl": "knowrob_knowrob__mod_srdl_owl_srdl2",
    }
    # an import that names a file nobody uploaded stays unresolved, and is named
    assert imports_of("knowrob_knowrob__knowrob_actions_owl_serve_drink") == {
        "package://ias_knowledge_base/owl/roboearth.owl": "flavoi_roboearth__re_ontology_owl_roboearth"
    }

    # idempotent: a second run stores no revision
    before = Revision.objects.count()
    status, lines = _run_import(corpus)
    assert Revision.objects.count() == before
    assert sum(line.startswith("unchanged ") for line in lines) == 18


@pytest.mark.django_db
def test_imports_resolve_when_the_imported_document_arrives_later(corpus_dir):
    corpus = corpus_dir / "owl"
    _run_import(corpus / "knowrob_knowrob__mod_srdl_owl_srdl2.owl")
    srdl2 = Document.objects.get(slug="knowrob_knowrob__mod_srdl_owl_srdl2")
    item = srdl2.current_revision.imports.get()
    assert item.iri == "package://ias_knowledge_base/owl/knowrob.owl" and item.resolved_document is None
    _run_import(corpus / "knowrob_knowrob__ias_knowledge_base_owl_knowrob.owl")
    item.refresh_from_db()
    assert item.resolved_document.slug == "knowrob_knowrob__ias_knowledge_base_owl_knowrob"
    assert item.resolved_by == "file name"


@pytest.mark.django_db
def test_import_with_explicit_kind_and_unknown_path(tmp_path, corpus_dir):
    from django.core.management.base import CommandError

    source = corpus_dir / "owl" / "knowrob_knowrob__mod_srdl_owl_srdl2-cap.owl"
    out = io.StringIO()
    call_command("import_owl", str(source), "--kind", "annotation", stdout=out)
    assert Document.objects.get(slug="knowrob_knowrob__mod_srdl_owl_srdl2-cap").kind == "annotation"
    assert out.getvalue().splitlines()[-1] == "imported 1, rejected 0"
    with pytest.raises(CommandError, match="no such file"):
        call_command("import_owl", str(tmp_path / "missing.owl"), stdout=io.StringIO())
