"""load_demo is idempotent and loads the corpus (the admin pages: tests/site/test_site_admin.py)."""

from __future__ import annotations

import io

import pytest
from django.contrib.auth import get_user_model
from django.core.management import CommandError, call_command

from roboearth_web.knowledge.models import (
    Document,
    Revision,
)

pytestmark = pytest.mark.django_db


def test_load_demo_twice_loads_corpus_and_fixtures_once(monkeypatch, tmp_path, corpus_dir):
    """load_demo is idempotent. The whole corpus import is pinned by test_kb_corpus_import.py; here a
    three-file corpus (one of them malformed upstream) stands in for it, through the documented override."""
    owl = tmp_path / "corpus" / "owl"
    owl.mkdir(parents=True)
    for name in (
        "knowrob_knowrob__mod_srdl_owl_PR2.owl",
        "knowrob_knowrob__mod_srdl_owl_srdl2-cap.owl",
        "flavoi_roboearth__re_ontology_owl_cabinet_model.owl",
    ):
        (owl / name).write_bytes((corpus_dir / "owl" / name).read_bytes())
    monkeypatch.setenv("ROBOEARTH_SHARED", str(tmp_path))
    monkeypatch.setenv("DEMO_PASSWORD", "demo-pass-123")
    out = io.StringIO()
    call_command("load_demo", stdout=out)
    demo = get_user_model().objects.get(username="demo")
    assert demo.check_password("demo-pass-123")
    slugs = set(Document.objects.filter(owner=demo).values_list("slug", flat=True))
    assert {"knowrob_knowrob__mod_srdl_owl_pr2", "knowrob_knowrob__mod_srdl_owl_srdl2-cap"} <= slugs
    assert {"amigo", "cob3-4", "transport-drink", "paper-world"} <= slugs  # the paper's fixtures
    assert Document.objects.get(slug="knowrob_knowrob__mod_srdl_owl_pr2").kind == "robot"
    summary = out.getvalue().strip().splitlines()[-1]
    assert summary.startswith("imported ") and ", rejected 1 (the corpus has malformed files" in summary
    revisions = Revision.objects.count()
    call_command("load_demo", stdout=io.StringIO())
    assert Revision.objects.count() == revisions


def test_load_demo_with_a_wrong_corpus_override_names_the_folder(monkeypatch, tmp_path):
    monkeypatch.setenv("ROBOEARTH_SHARED", str(tmp_path))
    with pytest.raises(CommandError, match=f"not found at {tmp_path}/corpus.*unset it"):
        call_command("load_demo", stdout=io.StringIO())
    assert not Document.objects.exists()


def test_load_demo_fails_when_one_of_the_projects_own_fixtures_is_broken(monkeypatch, tmp_path):
    """The corpus may hold broken files (it does, upstream); the project's fixtures may not."""
    import roboearth_web.knowledge.management.commands.load_demo as load_demo

    repo = tmp_path / "repo"
    (repo / "fixtures" / "robots").mkdir(parents=True)
    good = (load_demo.REPO_ROOT / "fixtures" / "robots" / "amigo.owl").read_text()
    (repo / "fixtures" / "robots" / "amigo.owl").write_text(good)
    (repo / "fixtures" / "robots" / "cob3-4.owl").write_text(good.replace("</rdf:RDF>", ""))  # truncated
    monkeypatch.setattr(load_demo, "REPO_ROOT", repo)
    (tmp_path / "empty" / "corpus" / "owl").mkdir(parents=True)
    monkeypatch.setenv("ROBOEARTH_SHARED", str(tmp_path / "empty"))  # a corpus with nothing in it
    out = io.StringIO()
    with pytest.raises(CommandError, match="1 of the project's own files"):
        call_command("load_demo", stdout=out)
    assert "imported 1, rejected 1" in out.getvalue()
    assert Document.objects.filter(slug="amigo", kind="robot").exists()
