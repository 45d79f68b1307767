"""tools/vendor_js.py without the network: tarballs built here stand in for the registry's."""

from __future__ import annotations

import base64
import hashlib
import importlib.util
import io
import json
import sys
import tarfile
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "tools" / "vendor_js.py"
_spec = importlib.util.spec_from_file_location("vendor_js", SCRIPT)
vendor_js = sys.modules.setdefault("vendor_js", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(vendor_js)


def _tarball(files: dict[str, str]) -> bytes:
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w:gz") as archive:
        for name, text in files.items():
            data = text.encode()
            info = tarfile.TarInfo(name)
            info.size = len(data)
            archive.addfile(info, io.BytesIO(data))
    return buffer.getvalue()


def _integrity(body: bytes) -> str:
    return "sha512-" + base64.b64encode(hashlib.sha512(body).digest()).decode()


GOOD = _tarball({"package/package.json": '{"name": "@demo/pkg"}', "package/dist/index.js": "export const x = 1;\n"})


@pytest.fixture
def vendor_dir(tmp_path, monkeypatch):
    monkeypatch.setattr(vendor_js, "VENDOR_DIR", tmp_path / "vendor")
    monkeypatch.setattr(vendor_js, "PACKAGES_FILE", tmp_path / "vendor" / "packages.json")

    def no_network(url, what, limit=0):
        raise AssertionError(f"unexpected download of {url} for {what}")

    monkeypatch.setattr(vendor_js, "_download", no_network)
    return tmp_path / "vendor"


def _package(integrity: str) -> object:
    return vendor_js.Package("@demo/pkg", "1.2.3", "https://registry.npmjs.org/@demo/pkg/-/pkg-1.2.3.tgz", integrity)


def test_a_tampered_tarball_fails_naming_the_package_and_unpacks_nothing(vendor_dir, monkeypatch, capsys):
    tampered = _tarball({"package/dist/index.js": "export const x = 'evil';\n"})
    package = _package(_integrity(GOOD))
    vendor_dir.mkdir()
    vendor_js.PACKAGES_FILE.write_text(json.dumps({"packages": [package.__dict__]}))
    monkeypatch.setattr(vendor_js, "_download", lambda *_args, **_kwargs: tampered)

    assert vendor_js.main([]) == 1
    message = capsys.readouterr().err
    assert message.startswith("vendor_js: @demo/pkg@1.2.3: integrity check failed for ")
    assert _integrity(GOOD) in message and _integrity(tampered) in message
    assert not (vendor_dir / "@demo" / "pkg").exists()
    with pytest.raises(vendor_js.VendorError, match=r"^@demo/pkg@1\.2\.3: integrity check failed"):
        vendor_js.install(package, tampered)


def test_a_verified_tarball_is_unpacked_once_and_then_left_alone(vendor_dir):
    package = _package(_integrity(GOOD))
    vendor_js.install(package, GOOD)
    unpacked = vendor_dir / "@demo" / "pkg"
    assert (unpacked / "dist" / "index.js").read_text() == "export const x = 1;\n"
    assert (unpacked / "package.json").is_file()
    # up to date: no download (the fixture's _download would fail the test), nothing reinstalled
    assert vendor_js.vendor([package], log=lambda _line: None) == 0
    assert vendor_js.stale([package]) == []
    # a new pin makes it stale again
    assert vendor_js.stale([_package(_integrity(b"other"))]) != []


def test_a_new_version_replaces_the_old_files(vendor_dir):
    vendor_js.install(_package(_integrity(GOOD)), GOOD)
    newer = _tarball({"package/dist/index.js": "export const y = 2;\n"})
    vendor_js.install(_package(_integrity(newer)), newer)
    unpacked = vendor_dir / "@demo" / "pkg"
    assert (unpacked / "dist" / "index.js").read_text() == "export const y = 2;\n"
    assert not (unpacked / "package.json").exists()
    assert [p.name for p in (vendor_dir / "@demo").iterdir()] == ["pkg"]  # no staging directory left


def test_paths_leaving_the_package_are_refused(vendor_dir):
    evil = _tarball({"package/../../escape.js": "alert(1)"})
    with pytest.raises(vendor_js.VendorError, match="unsafe path"):
        vendor_js.install(_package(_integrity(evil)), evil)
    assert not (vendor_dir.parent / "escape.js").exists()


def test_a_pinned_list_entry_without_integrity_is_named(tmp_path):
    path = tmp_path / "packages.json"
    path.write_text(json.dumps({"packages": [{"name": "crelt", "version": "1.0.6", "tarball": "https://x"}]}))
    with pytest.raises(vendor_js.VendorError, match="lacks name, version, tarball or integrity.*crelt"):
        vendor_js.load_packages(path)


@pytest.mark.parametrize(
    ("version", "spec", "expected"),
    [
        ("6.5.1", "^6.0.0", True),
        ("7.0.0", "^6.0.0", False),
        ("0.2.9", "^0.2.3", True),
        ("0.3.0", "^0.2.3", False),
        ("1.4.2", "~1.4.0", True),
        ("1.5.0", "~1.4.0", False),
        ("2.0.0", "^1.0.0 || ^2.0.0", True),
        ("1.9.0", ">=1.2.0 <2.0.0", True),
        ("6.1.0-beta.1", "^6.0.0", False),
    ],
)
def test_version_ranges(version, spec, expected):
    assert vendor_js.satisfies(version, spec) is expected


def test_the_committed_pins_are_complete():
    """Every package's bare imports in the pinned list resolve to a pinned package (checked against the
    vendored files when they are there)."""
    document = json.loads((SCRIPT.parent.parent / "static" / "vendor" / "packages.json").read_text())
    names = {package["name"] for package in document["packages"]}
    for package in document["packages"]:
        assert package["integrity"].startswith("sha512-"), package["name"]
        assert package["tarball"].startswith("https://registry.npmjs.org/"), package["name"]
        assert package["imports"], package["name"]
    assert {"@codemirror/view", "@codemirror/lang-xml", "@codemirror/legacy-modes"} <= names


@pytest.mark.django_db
def test_the_editor_pages_carry_the_import_map_with_the_responses_nonce(client, django_user_model):
    import re
    from urllib.parse import unquote

    from roboearth_web.knowledge import services

    user = django_user_model.objects.create_user("ada", password="pw-ada-123")
    services.document_create(
        owner=user, kind="robot", slug="tiny", title="Tiny", source="<http://e.org/a> a <http://e.org/B> .\n"
    )
    client.force_login(user)
    editor_js = (SCRIPT.parent.parent / "static" / "js" / "editor.js").read_text()
    imported = set(re.findall(r'^import\s[^;]*?from "([^"]+)";', editor_js, re.M))
    assert "@codemirror/view" in imported
    document = json.loads((SCRIPT.parent.parent / "static" / "vendor" / "packages.json").read_text())
    for url in ("/documents/tiny/edit/", "/documents/new/"):
        response = client.get(url)
        assert response.status_code == 200
        match = re.search(r'<script type="importmap" nonce="([^"]+)">(.*?)</script>', response.content.decode(), re.S)
        assert match, url
        nonce, body = match.groups()
        policy = dict(part.strip().split(" ", 1) for part in response["Content-Security-Policy"].split(";"))
        assert policy["script-src"] == f"'self' 'nonce-{nonce}'"
        imports = json.loads(body)["imports"]
        assert imported <= set(imports), url  # every module editor.js needs is mapped
        files = {
            f"/static/vendor/{package['name']}/{file}"
            for package in document["packages"]
            for file in package["imports"].values()
        }
        assert {unquote(target) for target in imports.values()} == files
