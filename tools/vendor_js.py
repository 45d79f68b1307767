"""Vendor the site's JavaScript packages (CodeMirror 6 and its dependencies) into ``static/vendor/``.

The pinned list is ``static/vendor/packages.json``: each package's name, exact version, tarball URL on
registry.npmjs.org and the registry's ``integrity`` (sha512). Each tarball is downloaded with urllib,
checked against that digest and unpacked into ``static/vendor/<package>/`` (``@scope/name`` keeps its
scope directory). A package already unpacked at the pinned version and digest is left alone, so a run
when everything is up to date reads a few small files and touches nothing. No node, npm or bundler: the
browser loads the packages' ES modules through an import map built from the same list
(``roboearth_web/pages/templatetags/vendor_js.py``).

    python tools/vendor_js.py            # vendor what packages.json pins (idempotent)
    python tools/vendor_js.py --check    # exit 1 if anything is missing or stale, download nothing
    python tools/vendor_js.py --pin @codemirror/view @codemirror/legacy-modes/mode/turtle ...
                                         # resolve the roots' dependency closure and rewrite packages.json

Standard library only: it runs before (and without) the project's virtualenv being complete.
"""

from __future__ import annotations

import argparse
import base64
import hashlib
import io
import json
import os
import re
import shutil
import sys
import tarfile
import tempfile
import urllib.error
import urllib.parse
import urllib.request
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
VENDOR_DIR = ROOT / "static" / "vendor"
PACKAGES_FILE = VENDOR_DIR / "packages.json"
REGISTRY = "https://registry.npmjs.org"
STAMP = ".vendored"  # in each unpacked package: "<version> <integrity>"
MAX_TARBALL_BYTES = 20 * 1024 * 1024  # CodeMirror's largest (legacy-modes) is well under 1 MB
TIMEOUT_SECONDS = 60


class VendorError(Exception):
    """A package could not be vendored; the message names it and says why."""


@dataclass(frozen=True)
class Package:
    name: str
    version: str
    tarball: str
    integrity: str

    @property
    def directory(self) -> Path:
        return VENDOR_DIR.joinpath(*self.name.split("/"))


def load_packages(path: Path | None = None) -> list[Package]:
    path = PACKAGES_FILE if path is None else path
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as error:
        raise VendorError(f"{path} is missing: it pins the JavaScript packages to vendor") from error
    except json.JSONDecodeError as error:
        raise VendorError(f"{path} is not valid JSON: {error}") from error
    packages = []
    for entry in data.get("packages", []):
        try:
            package = Package(entry["name"], entry["version"], entry["tarball"], entry["integrity"])
        except (KeyError, TypeError) as error:
            raise VendorError(f"{path}: an entry lacks name, version, tarball or integrity: {entry!r}") from error
        if not re.fullmatch(r"(@[a-z0-9][\w.-]*/)?[a-z0-9][\w.-]*", package.name):
            raise VendorError(f"{path}: {package.name!r} is not an npm package name")
        packages.append(package)
    return packages


# -- downloading and checking ---------------------------------------------------------------------------


def _download(url: str, what: str, limit: int = MAX_TARBALL_BYTES) -> bytes:
    if urllib.parse.urlsplit(url).scheme != "https":
        raise VendorError(f"{what}: refusing a non-https URL {url}")
    request = urllib.request.Request(url, headers={"User-Agent": "roboearth-vendor-js"})
    try:
        with urllib.request.urlopen(request, timeout=TIMEOUT_SECONDS) as response:  # noqa: S310 (https only)
            body = response.read(limit + 1)
    except (urllib.error.URLError, OSError) as error:
        raise VendorError(f"{what}: download of {url} failed: {error}") from error
    if len(body) > limit:
        raise VendorError(f"{what}: {url} is larger than {limit} bytes; refusing it")
    return body


def verify_integrity(package: Package, body: bytes) -> None:
    """Raise VendorError unless ``body`` matches the pinned Subresource-Integrity string (sha512)."""
    algorithm, _, expected = package.integrity.partition("-")
    if algorithm != "sha512" or not expected:
        raise VendorError(
            f"{package.name}@{package.version}: integrity must be 'sha512-...', not {package.integrity!r}"
        )
    actual = base64.b64encode(hashlib.sha512(body).digest()).decode("ascii")
    if actual != expected:
        raise VendorError(
            f"{package.name}@{package.version}: integrity check failed for {package.tarball}: "
            f"expected sha512-{expected}, got sha512-{actual}; nothing was unpacked"
        )


def unpack(package: Package, body: bytes, target: Path) -> None:
    """Unpack the tarball's regular files into ``target`` (the tarball's top directory stripped)."""
    try:
        archive = tarfile.open(fileobj=io.BytesIO(body), mode="r:gz")  # noqa: SIM115 (closed by the with below)
    except (tarfile.TarError, OSError) as error:
        raise VendorError(f"{package.name}@{package.version}: {package.tarball} is not a gzipped tarball") from error
    with archive:
        for member in archive.getmembers():
            if not member.isfile():
                continue  # directories are made as needed; links and devices are never unpacked
            parts = Path(member.name).parts[1:]
            if not parts or any(part in ("", ".", "..") for part in parts) or Path(member.name).is_absolute():
                raise VendorError(f"{package.name}@{package.version}: unsafe path {member.name!r} in the tarball")
            destination = target.joinpath(*parts)
            destination.parent.mkdir(parents=True, exist_ok=True)
            source = archive.extractfile(member)
            if source is None:
                continue
            with source, open(destination, "wb") as out:
                shutil.copyfileobj(source, out)


def _stamp(package: Package) -> str:
    return f"{package.version} {package.integrity}\n"


def is_current(package: Package) -> bool:
    try:
        return (package.directory / STAMP).read_text(encoding="utf-8") == _stamp(package)
    except OSError:
        return False


def install(package: Package, body: bytes | None = None) -> None:
    """Download (unless ``body`` is given), verify and unpack one package, replacing an older copy."""
    if body is None:
        body = _download(package.tarball, f"{package.name}@{package.version}")
    verify_integrity(package, body)
    package.directory.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=".vendor-", dir=package.directory.parent))
    try:
        unpack(package, body, staging)
        (staging / STAMP).write_text(_stamp(package), encoding="utf-8")
        if package.directory.exists():
            shutil.rmtree(package.directory)
        os.replace(staging, package.directory)
    finally:
        if staging.exists():
            shutil.rmtree(staging)


def vendor(packages: list[Package], log=print) -> int:
    """Bring every package up to date; return how many were (re)installed."""
    installed = 0
    for package in packages:
        if is_current(package):
            continue
        log(f"vendor_js: {package.name}@{package.version}")
        install(package)
        installed += 1
    return installed


def stale(packages: list[Package]) -> list[Package]:
    return [package for package in packages if not is_current(package)]


# -- pinning: the dependency closure from the registry's metadata ---------------------------------------


def _version_key(version: str) -> tuple[int, ...] | None:
    match = re.fullmatch(r"(\d+)\.(\d+)\.(\d+)", version)
    return tuple(int(part) for part in match.groups()) if match else None  # pre-releases are never chosen


def _comparator_ok(version: tuple[int, ...], comparator: str) -> bool:
    match = re.fullmatch(r"(\^|~|>=|<=|>|<|=)?v?(\d+)(?:\.(\d+|x|\*))?(?:\.(\d+|x|\*))?", comparator)
    if not match:
        raise VendorError(f"unsupported version range {comparator!r}")
    operator = match.group(1) or "="
    numbers = [int(part) if part and part.isdigit() else None for part in match.groups()[1:]]
    base = tuple(number or 0 for number in numbers)
    given = len([number for number in numbers if number is not None])
    if operator == "^":
        first = next((i for i, number in enumerate(base) if number), min(given, 3) - 1 if given else 0)
        upper = base[:first] + (base[first] + 1,) + (0,) * (2 - first)
        return base <= version < upper
    if operator == "~" or (operator == "=" and given < 3):
        keep = max(given - 1, 1) if operator == "~" else given
        if keep == 0:
            return True
        upper = base[: keep - 1] + (base[keep - 1] + 1,) + (0,) * (3 - keep)
        return base <= version < upper
    return {
        "=": version == base,
        ">=": version >= base,
        "<=": version <= base,
        ">": version > base,
        "<": version < base,
    }[operator]


def satisfies(version: str, spec: str) -> bool:
    """npm-style range check for the forms packages use (``^1.2.3``, ``~1.2``, ``>=1 <2``, ``a || b``)."""
    key = _version_key(version)
    if key is None:
        return False
    for alternative in spec.split("||"):
        comparators = alternative.replace(">= ", ">=").replace("< ", "<").split()
        if all(comparator in ("*", "x", "latest") or _comparator_ok(key, comparator) for comparator in comparators):
            return True
    return False


def _metadata(name: str) -> dict[str, Any]:
    url = f"{REGISTRY}/{name.replace('/', '%2f')}"
    request = urllib.request.Request(
        url, headers={"Accept": "application/vnd.npm.install-v1+json", "User-Agent": "roboearth-vendor-js"}
    )
    try:
        with urllib.request.urlopen(request, timeout=TIMEOUT_SECONDS) as response:  # noqa: S310 (https)
            return json.loads(response.read(64 * 1024 * 1024))
    except (urllib.error.URLError, OSError, json.JSONDecodeError) as error:
        raise VendorError(f"{name}: registry metadata from {url} failed: {error}") from error


def _split_root(root: str) -> tuple[str, str]:
    """``@scope/name/sub/path`` -> (``@scope/name``, ``sub/path``)."""
    parts = root.split("/")
    width = 2 if root.startswith("@") else 1
    return "/".join(parts[:width]), "/".join(parts[width:])


def _export_target(manifest: dict[str, Any], subpath: str) -> str:
    """The ES-module file a specifier's subpath resolves to under the package's ``exports``."""
    key = "./" + subpath if subpath else "."
    exports = manifest.get("exports")
    candidates: list[tuple[str, Any]] = []
    if isinstance(exports, dict) and any(k.startswith(".") for k in exports):
        candidates = list(exports.items())
    elif exports is not None and not subpath:
        candidates = [(".", exports)]

    def pick(value: Any) -> str | None:
        if isinstance(value, str):
            return value
        if isinstance(value, dict):
            for condition in ("import", "module", "browser", "default"):
                if condition in value:
                    return pick(value[condition])
        if isinstance(value, list):
            return next((found for item in value if (found := pick(item))), None)
        return None

    for pattern, value in candidates:
        if pattern == key:
            target = pick(value)
        elif "*" in pattern and key.startswith(pattern.split("*")[0]) and key.endswith(pattern.split("*")[1]):
            star = key[len(pattern.split("*")[0]) : len(key) - len(pattern.split("*")[1]) or None]
            target = (pick(value) or "").replace("*", star) or None
        else:
            continue
        if target:
            return target.removeprefix("./")
    if not subpath and exports is None:
        return str(manifest.get("module") or manifest.get("main") or "index.js").removeprefix("./")
    raise VendorError(f"{manifest['name']}: no ES module exported for {key!r}")


def pin(roots: list[str]) -> dict[str, Any]:
    """Resolve the roots and their dependencies (for each package the highest release every range on it
    allows; one version per package, as an import map needs) into the packages.json document."""
    metadata: dict[str, dict[str, Any]] = {}
    wanted: dict[str, list[str]] = {}
    entries: dict[str, set[str]] = {}
    for root in roots:
        name, subpath = _split_root(root)
        wanted.setdefault(name, [])
        entries.setdefault(name, set()).add(subpath)
    roots_only = {name: [] for name in wanted}
    chosen: dict[str, str] = {}
    for _ in range(50):  # each round: choose versions, then collect the ranges those versions ask for
        for name in wanted:
            if name not in metadata:
                metadata[name] = _metadata(name)
        chosen = {}
        for name, specs in wanted.items():
            fits = [v for v in metadata[name]["versions"] if _version_key(v) and all(satisfies(v, s) for s in specs)]
            if not fits:
                raise VendorError(f"{name}: no single version satisfies {' and '.join(specs)}")
            chosen[name] = max(fits, key=_version_key)
        grown: dict[str, list[str]] = {name: [] for name in roots_only}
        for name, version in sorted(chosen.items()):
            for dependency, spec in sorted((metadata[name]["versions"][version].get("dependencies") or {}).items()):
                specs = grown.setdefault(dependency, [])
                if spec not in specs:
                    specs.append(spec)
                entries.setdefault(dependency, set()).add("")
        if grown == wanted:
            break
        wanted = grown
    else:
        raise VendorError(f"the dependency closure of {' '.join(roots)} does not settle")
    packages = []
    for name in sorted(chosen):
        manifest = metadata[name]["versions"][chosen[name]]
        packages.append(
            {
                "name": name,
                "version": chosen[name],
                "tarball": manifest["dist"]["tarball"],
                "integrity": manifest["dist"]["integrity"],
                "imports": {
                    (name + "/" + subpath if subpath else name): _export_target(manifest, subpath)
                    for subpath in sorted(entries.get(name, {""}))
                },
            }
        )
    return {
        "comment": "Pinned by tools/vendor_js.py --pin; vendored into static/vendor/ by tools/vendor_js.py.",
        "roots": roots,
        "packages": packages,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="report missing or stale packages, download nothing")
    parser.add_argument("--pin", nargs="+", metavar="ROOT", help="resolve these roots and rewrite packages.json")
    args = parser.parse_args(argv)
    try:
        if args.pin:
            document = pin(args.pin)
            PACKAGES_FILE.parent.mkdir(parents=True, exist_ok=True)
            PACKAGES_FILE.write_text(json.dumps(document, indent=2) + "\n", encoding="utf-8")
            print(f"vendor_js: pinned {len(document['packages'])} packages in {PACKAGES_FILE.relative_to(ROOT)}")
            return 0
        packages = load_packages()
        if args.check:
            missing = stale(packages)
            for package in missing:
                print(f"vendor_js: {package.name}@{package.version} is not vendored", file=sys.stderr)
            return 1 if missing else 0
        vendor(packages)
    except VendorError as error:
        print(f"vendor_js: {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
