"""``manage.py sparql_rebuild``: empty the SPARQL store and load every document's current revision."""

from __future__ import annotations

import time

from django.core.management.base import BaseCommand, CommandError

from roboearth_web.sparql import services


class Command(BaseCommand):
    help = "Rebuild the SPARQL store (embedded pyoxigraph, or SPARQL_ENDPOINT) from the current revisions."

    def add_arguments(self, parser) -> None:
        parser.add_argument(
            "--sync", action="store_true", help="only load what changed and drop what is gone (no emptying first)"
        )

    def handle(self, *args, sync: bool = False, **options) -> None:
        store = services.get_store()
        started = time.monotonic()
        try:
            report = services.store_reconcile(store) if sync else services.store_rebuild(store)
        except services.SparqlUnavailableError as exc:
            raise CommandError(str(exc)) from exc
        skipped = report.skipped_triples
        left_out = f", left out {skipped} triple(s) no SPARQL store can hold" if skipped else ""
        self.stdout.write(
            f"{store.name}: loaded {len(report.loaded)} graph(s), dropped {len(report.dropped)}{left_out}"
            f" in {time.monotonic() - started:.1f} s"
        )
