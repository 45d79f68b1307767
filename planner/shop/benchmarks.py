"""Where SHOP3's own benchmark problems live and what SHOP3 measured on them.

The problems are not copied into this repository; they are read from ``shared/benchmarks/shop``
beside the repository (``../shared``), or from ``$ROBOEARTH_SHARED`` when set (CI clones the
repository elsewhere and puts ``shared/`` beside it).
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]


def shared_dir() -> Path:
    env = os.environ.get("ROBOEARTH_SHARED")
    if env:
        return Path(env)
    for candidate in (REPO_ROOT.parent / "shared", REPO_ROOT.parent.parent / "shared"):
        if candidate.is_dir():
            return candidate
    return REPO_ROOT.parent / "shared"


def shop_benchmarks_dir() -> Path:
    path = shared_dir() / "benchmarks" / "shop"
    if not path.is_dir():
        raise FileNotFoundError(f"SHOP benchmark problems not found at {path}; put shared/ beside the "
                                f"repository or set ROBOEARTH_SHARED to its path")
    return path


@dataclass(frozen=True)
class Shop3Figure:
    domain: str
    problem: str
    len_all: int
    len_act: int
    cost: float
    cpu_seconds: float
    exact_reference: bool


def shop3_figures(readme: Path | None = None) -> dict[str, Shop3Figure]:
    """SHOP3's measured times from the benchmark README, by lower-case problem name."""
    readme = readme or shop_benchmarks_dir() / "README.md"
    out = {}
    row = re.compile(r"^(blocks|logistics)\s+(\S+)\s+FIRST\s+(\d+)\s+(\d+)\s+(\d+)\s+([\d.]+)\s+([\d.]+)\s+"
                     r"([\d.]+)\s+(\S+)\s*$")
    for line in readme.read_text().splitlines():
        m = row.match(line.strip())
        if m:
            name = m.group(2).lower()
            out[name] = Shop3Figure(m.group(1), name, int(m.group(4)), int(m.group(5)), float(m.group(6)),
                                    float(m.group(7)), m.group(9) == "ref=exact")
    return out


@dataclass(frozen=True)
class BenchmarkCase:
    family: str
    name: str
    domain_file: Path
    problem_file: Path
    expected_file: Path | None


def benchmark_cases() -> list[BenchmarkCase]:
    """The blocks-world and logistics problems with SHOP3's reference plans, in a stable order."""
    root = shop_benchmarks_dir()
    cases = []
    for n in (100, 200, 300):
        cases.append(BenchmarkCase("blocks", f"bw_ran_{n}_1", root / "blocks" / "block2.lisp",
                                   root / "blocks" / f"problem{n}.lisp",
                                   root / "expected" / "blocks" / f"bw_ran_{n}_1.plan.sexp"))
    for n in range(15, 65, 5):
        for k in range(1, 11):
            name = f"log-ran-{n}-{k}"
            cases.append(BenchmarkCase("logistics", name, root / "logistic" / "logistic.lisp",
                                       root / "logistic" / f"Log_ran_problems_{n}.lisp",
                                       root / "expected" / "logistic" / f"{name}.plan.sexp"))
    return cases
