"""``manage.py load_demo``: the demo knowledge for a fresh site; safe to run again.

Creates the ``demo`` user (password from ``DEMO_PASSWORD``, else a generated one that is
printed), imports the real KnowRob/RoboEarth corpus (``fixtures/corpus/owl``, or the copy
``ROBOEARTH_SHARED`` names) and the paper's fixtures from ``fixtures/`` with kinds taken from their
folders.
"""

from __future__ import annotations

import os
import secrets

from django.contrib.auth import get_user_model
from django.core.management.base import BaseCommand, CommandError

from roboearth_web.knowledge import corpus as corpus_location
from roboearth_web.knowledge.corpus import REPO_ROOT, fixture_files, fixture_kind
from roboearth_web.knowledge.management.commands.import_owl import import_paths, rdf_files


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
        try:
            corpus = corpus_location.corpus_owl_dir()
        except corpus_location.CorpusNotFound as exc:
            raise CommandError(str(exc)) from exc
        imported, rejected = import_paths(rdf_files([str(corpus)]), owner=user, kind=None, write=self.stdout.write)
        total_imported += imported
        total_rejected += rejected
        fixtures = REPO_ROOT / "fixtures"
        imported, fixtures_rejected = import_paths(
            fixture_files(REPO_ROOT), owner=user, kind=None, write=self.stdout.write, kind_for=fixture_kind
        )
        total_imported += imported
        total_rejected += fixtures_rejected
        self.stdout.write(
            f"imported {total_imported}, rejected {total_rejected} (the corpus has malformed files on purpose)"
        )
        if fixtures_rejected:
            # the corpus is real-world data and may be broken; the project's own fixtures may not
            raise CommandError(
                f"{fixtures_rejected} of the project's own files under {fixtures} were rejected "
                "(reasons above); fix them"
            )
