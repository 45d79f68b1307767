"""Knowledge-base benchmark: import time per corpus file, and diff time between two revisions of
the largest file. Prints its figures and the machine it ran on.

    .venv/bin/python bench/kb.py [--repeat N]

Each corpus file is measured three ways: rdflib's own RDF/XML parse (the baseline), the safe
parse (screening + parse), and the full import through the services (parse, kind guess, diff
against nothing, entities, imports, database rows) into a throwaway in-memory SQLite database.
The diff is measured between the largest file and a second revision of it with some labels
changed and one class removed, through the selector that the diff page uses (both parses, the
blank-node aware triple diff and the text diff).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

from machine import describe  # bench/machine.py, beside this script

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
os.environ["DATABASE_URL"] = "sqlite:///:memory:"
os.environ.setdefault("DJANGO_SETTINGS_MODULE", "roboearth_web.settings.test")


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per measurement (the best is reported)")
    args = parser.parse_args()

    import django

    django.setup()
    import rdflib
    from django.core.management import call_command

    from planner.owl.cache import clear_cache
    from planner.owl.parsing import OwlParseError, parse_rdf
    from roboearth_web.knowledge import selectors, services
    from roboearth_web.knowledge.corpus import corpus_owl_dir
    from roboearth_web.knowledge.models import Document

    corpus = corpus_owl_dir()
    call_command("migrate", verbosity=0)
    from django.contrib.auth import get_user_model

    owner = get_user_model().objects.create_user("bench", password="bench-password")

    print(f"machine: {describe(f'rdflib {rdflib.__version__}')}")
    print(f"best of {args.repeat} runs; times in milliseconds\n")
    print(f"{'file':62} {'bytes':>8} {'triples':>7} {'rdflib':>8} {'safe':>8} {'import':>8}")
    totals = {"rdflib": 0.0, "safe": 0.0, "import": 0.0}
    files = sorted(corpus.glob("*.owl"))
    for path in files:
        raw = path.read_bytes()
        try:
            triples = len(parse_rdf(raw, source=path.name))
        except OwlParseError:
            rejected = best(
                lambda raw=raw, name=path.name: _expect_rejection(parse_rdf, raw, name, OwlParseError), args.repeat
            )
            print(f"{path.name:62} {len(raw):>8} {'-':>7} {'-':>8} {rejected * 1e3:>8.1f} {'rejected':>8}")
            continue
        baseline = best(lambda raw=raw: rdflib.Graph().parse(data=raw, format="xml"), args.repeat)
        safe = best(lambda raw=raw, name=path.name: parse_rdf(raw, source=name), args.repeat)

        def full_import(raw: bytes = raw, name: str = path.name) -> None:
            Document.objects.filter(slug="bench-doc").delete()
            clear_cache()  # an import parses; do not let the cache of the previous run answer
            services.document_import(owner=owner, source=raw, file_name=name, slug="bench-doc")

        imported = best(full_import, args.repeat)
        totals["rdflib"] += baseline
        totals["safe"] += safe
        totals["import"] += imported
        print(
            f"{path.name:62} {len(raw):>8} {triples:>7} {baseline * 1e3:>8.1f} {safe * 1e3:>8.1f} "
            f"{imported * 1e3:>8.1f}"
        )
    print(
        f"{'total (accepted files)':62} {'':>8} {'':>7} {totals['rdflib'] * 1e3:>8.1f} "
        f"{totals['safe'] * 1e3:>8.1f} {totals['import'] * 1e3:>8.1f}"
    )

    largest = max(files, key=lambda p: p.stat().st_size)
    text = largest.read_text(encoding="utf-8")
    edited = text.replace("Object manipulation actions", "Manipulation actions on objects", 1)
    edited = edited.replace('rdf:datatype="&xsd;string">', 'rdf:datatype="&xsd;string">Edited: ', 25)
    document = Document.objects.filter(slug="bench-doc").first()
    if document:
        document.delete()
    document = services.document_create(
        owner=owner, kind=None, slug="bench-largest", title=largest.stem, source=text.encode()
    )
    clear_cache()
    start = time.perf_counter()
    services.revision_create(
        document=document, author=owner, source=edited.encode(), message="edit", base_revision_number=1
    )
    revise_time = time.perf_counter() - start
    diff = selectors.revision_diff(document=document, from_number=1, to_number=2)

    def cold_diff():
        clear_cache()  # measure the parses too, as on a fresh worker
        selectors.revision_diff(document=document, from_number=1, to_number=2)

    cold = best(cold_diff, args.repeat)
    selectors.revision_diff(document=document, from_number=1, to_number=2)
    warm = best(lambda: selectors.revision_diff(document=document, from_number=1, to_number=2), args.repeat)
    print(
        f"\ndiff between two revisions of the largest file ({largest.name}, {largest.stat().st_size:,} bytes): "
        f"{cold * 1e3:.1f} ms cold (two safe parses, triple diff, text diff), {warm * 1e3:.1f} ms with both graphs "
        f"cached; {len(diff.added)} statements added, {len(diff.removed)} removed, "
        f"{diff.added_count} + {diff.removed_count} triples"
    )
    print(f"storing that second revision (parse, diff against revision 1, rows): {revise_time * 1e3:.1f} ms")
    return 0


def _expect_rejection(parse, raw, name, error_type):
    try:
        parse(raw, source=name)
    except error_type:
        return
    raise AssertionError(f"{name} was expected to be rejected")


if __name__ == "__main__":
    raise SystemExit(main())
