"""``manage.py import_owl PATH...``: import OWL/RDF files or folders into the knowledge base.

One line per file (imported / unchanged / rejected with the reason), then ``imported N,
rejected M``; exit status 1 when anything was rejected. Re-importing an unchanged file stores
nothing, so the command can run on every deployment.
"""

from __future__ import annotations

from pathlib import Path

from django.contrib.auth import get_user_model
from django.core.exceptions import PermissionDenied
from django.core.management.base import BaseCommand, CommandError

from roboearth_web.knowledge.exceptions import KnowledgeBaseError
from roboearth_web.knowledge.models import KINDS
from roboearth_web.knowledge.services import document_import

RDF_SUFFIXES = (".owl", ".rdf", ".ttl", ".nt", ".jsonld", ".xml")
IMPORT_USER = "kb-import"


def rdf_files(paths: list[str]) -> list[Path]:
    """The RDF files named by ``paths`` (folders are searched recursively), in a stable order."""
    found: list[Path] = []
    for name in paths:
        path = Path(name)
        if path.is_dir():
            found.extend(sorted(p for p in path.rglob("*") if p.is_file() and p.suffix.lower() in RDF_SUFFIXES))
        elif path.is_file():
            found.append(path)
        else:
            raise CommandError(f"{name}: no such file or folder")
    return found


def import_user(username: str | None):
    User = get_user_model()
    if username:
        try:
            return User.objects.get(username=username)
        except User.DoesNotExist:
            raise CommandError(f"--owner {username}: no such user (create it with createsuperuser)") from None
    user, created = User.objects.get_or_create(username=IMPORT_USER, defaults={"is_active": False})
    if created:
        user.set_unusable_password()
        user.save()
    return user


def import_paths(paths: list[Path], *, owner, kind: str | None, write, kind_for=None) -> tuple[int, int]:
    """Import each file, writing one line per file; (imported, rejected)."""
    imported = rejected = 0
    for path in paths:
        file_kind = kind or (kind_for(path) if kind_for else None)
        try:
            result = document_import(owner=owner, source=path.read_bytes(), file_name=path.name, kind=file_kind)
        except (KnowledgeBaseError, PermissionDenied, OSError) as exc:
            rejected += 1
            write(f"rejected {path}: {exc}")
            continue
        imported += 1
        doc, rev = result.document, result.revision
        state = "imported" if result.created else ("updated" if result.changed else "unchanged")
        write(f"{state} {path} as {doc.slug} ({doc.kind}, revision {rev.number}, {rev.triple_count} triples)")
    return imported, rejected


class Command(BaseCommand):
    help = "Import OWL/RDF files (RDF/XML, Turtle, N-Triples, JSON-LD) or folders of them."

    def add_arguments(self, parser):
        parser.add_argument("paths", nargs="+", metavar="PATH")
        parser.add_argument("--kind", choices=KINDS, help="the kind of every file (default: guessed per file)")
        parser.add_argument("--owner", help=f"username owning new documents (default: {IMPORT_USER})")

    def handle(self, *args, **options):
        files = rdf_files(options["paths"])
        owner = import_user(options["owner"])
        imported, rejected = import_paths(files, owner=owner, kind=options["kind"], write=self.stdout.write)
        self.stdout.write(f"imported {imported}, rejected {rejected}")
        if rejected:
            raise SystemExit(1)
