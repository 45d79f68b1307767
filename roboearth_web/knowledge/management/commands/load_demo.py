"""``manage.py load_demo``: the demo knowledge for a fresh site; safe to run again.

Creates the ``demo`` user (password from ``DEMO_PASSWORD``, else a generated one that is
printed), imports the real KnowRob/RoboEarth corpus when the shared folder is present, and the
paper's fixtures from ``fixtures/`` with kinds taken from their folders.
"""
from __future__ import annotations

import os
import secrets
from pathlib import Path

from django.contrib.auth import get_user_model
from django.core.management.base import BaseCommand, CommandError

from roboearth_web.knowledge.management.commands.import_owl import import_paths, rdf_files
from roboearth_web.knowledge.shared_data import REPO_ROOT, corpus_owl_dir

FIXTURE_KINDS = {"ontology": "ontology", "environment": "environment", "robots": "robot", "recipes": "recipe",
                 "annotations": "annotation"}


def fixture_kind(path: Path) -> str | None:
    for part in path.parts:
        if part in FIXTURE_KINDS:
            return FIXTURE_KINDS[part]
    return None


class Command(BaseCommand):
    help = "Create the demo user and import the real OWL corpus and the paper's fixtures (idempotent)."

    def handle(self, *args, **options):
        User = get_user_model()
        user, created = User.objects.get_or_create(username="demo", defaults={"email": "demo@example.org"})
        password = os.environ.get("DEMO_PASSWORD")
        if created or password:
            password = password or secrets.token_urlsafe(12)
            user.set_password(password)
            user.save()
            shown = password if not os.environ.get("DEMO_PASSWORD") else "(from DEMO_PASSWORD)"
            self.stdout.write(f"demo user: demo / {shown}")
        else:
            self.stdout.write("demo user: demo (exists; set DEMO_PASSWORD to reset its password)")
        total_imported = total_rejected = 0
        corpus = corpus_owl_dir()
        if corpus is None:
            self.stdout.write("shared corpus not found (set ROBOEARTH_SHARED or put shared/ beside the repo); "
                              "skipping it")
        else:
            imported, rejected = import_paths(rdf_files([str(corpus)]), owner=user, kind=None,
                                              write=self.stdout.write)
            total_imported += imported
            total_rejected += rejected
        fixtures = REPO_ROOT / "fixtures"
        files = [p for p in rdf_files([str(fixtures)]) if p.suffix.lower() in (".owl", ".ttl")] \
            if fixtures.is_dir() else []
        imported, fixtures_rejected = import_paths(files, owner=user, kind=None, write=self.stdout.write,
                                                   kind_for=fixture_kind)
        total_imported += imported
        total_rejected += fixtures_rejected
        self.stdout.write(f"imported {total_imported}, rejected {total_rejected} "
                          "(the corpus has malformed files on purpose)")
        if fixtures_rejected:
            # the corpus is real-world data and may be broken; the project's own fixtures may not
            raise CommandError(f"{fixtures_rejected} of the project's own files under {fixtures} were rejected "
                               "(reasons above); fix them")
