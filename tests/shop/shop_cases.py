"""SHOP3's benchmark problems (``fixtures/corpus/shop``), their expected results and SHOP3's measured
times, for the planner's tests and ``bench/planner.py``.

Not a test module (no ``test_`` prefix); test modules import it by name (pytest puts this folder on
``sys.path``; ``bench/planner.py`` does the same)."""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from planner.shop import parse_domain, parse_problems
from planner.shop.sexpr import read_all
from roboearth_web.knowledge.corpus import shop_benchmarks_dir

BENCH = shop_benchmarks_dir()


@cache
def domain(rel: str):
    path = BENCH / rel
    return parse_domain(path.read_text(), str(path))


@cache
def problems(rel: str) -> dict:
    path = BENCH / rel
    return {p.name: p for p in parse_problems(path.read_text(), str(path))}


def expected_toy_results() -> list[dict]:
    """expected/toy-and-features.sexp as dicts: file, problem, options, n, plans (cost, steps)."""
    out = []
    for form in read_all((BENCH / "expected" / "toy-and-features.sexp").read_text()):
        rec = {form[i]: form[i + 1] for i in range(0, len(form) - 1, 2)}
        call = rec[":call"]
        opts = {call[i]: call[i + 1] for i in range(1, len(call) - 1, 2)}
        plans = []
        for p in rec.get(":plans", ()) or ():
            plans.append((float(p[0]), [tuple(s) for s in p[1:]]))
        out.append(
            {
                "file": str(rec[":file"]),
                "problem": call[0],
                "which": opts.get(":which", ":first"),
                "optimize": opts.get(":optimize-cost"),
                "n": rec.get(":n"),
                "plans": plans,
                "error": rec.get(":error"),
            }
        )
    return out


def file_for(expected_file: str) -> str:
    """Map SHOP3's example path to the copy in fixtures/corpus/shop."""
    name = expected_file.rsplit("/", 1)[-1]
    if expected_file.startswith("examples/toy/"):
        return "toy/" + name
    if expected_file == "extra":
        return "toy/basic-example.lisp"
    return "features/" + name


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
    row = re.compile(
        r"^(blocks|logistics)\s+(\S+)\s+FIRST\s+(\d+)\s+(\d+)\s+(\d+)\s+([\d.]+)\s+([\d.]+)\s+"
        r"([\d.]+)\s+(\S+)\s*$"
    )
    for line in readme.read_text().splitlines():
        m = row.match(line.strip())
        if m:
            name = m.group(2).lower()
            out[name] = Shop3Figure(
                m.group(1),
                name,
                int(m.group(4)),
                int(m.group(5)),
                float(m.group(6)),
                float(m.group(7)),
                m.group(9) == "ref=exact",
            )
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
        cases.append(
            BenchmarkCase(
                "blocks",
                f"bw_ran_{n}_1",
                root / "blocks" / "block2.lisp",
                root / "blocks" / f"problem{n}.lisp",
                root / "expected" / "blocks" / f"bw_ran_{n}_1.plan.sexp",
            )
        )
    for n in range(15, 65, 5):
        for k in range(1, 11):
            name = f"log-ran-{n}-{k}"
            cases.append(
                BenchmarkCase(
                    "logistics",
                    name,
                    root / "logistic" / "logistic.lisp",
                    root / "logistic" / f"Log_ran_problems_{n}.lisp",
                    root / "expected" / "logistic" / f"{name}.plan.sexp",
                )
            )
    return cases


# -- SHOP3's examples/ beyond the benchmarks (fixtures/corpus/shop3-examples) ---------------------------

SHOP3_EXAMPLES = Path(__file__).resolve().parents[2] / "fixtures" / "corpus" / "shop3-examples"


@dataclass(frozen=True)
class ExampleSet:
    """One domain file of SHOP3's examples, its problem files (in SHOP3's load order) and SHOP3's first
    plans for them (``expected/<name>.sexp``, made by running SHOP3 4.3.1, see the README there)."""

    name: str
    domain_file: str
    problem_files: tuple[str, ...]


def _problems_in(folder: str, pattern: str) -> tuple[str, ...]:
    return tuple(sorted(str(p.relative_to(SHOP3_EXAMPLES)) for p in (SHOP3_EXAMPLES / folder).glob(pattern)))


def example_sets() -> list[ExampleSet]:
    openstacks = ("openstacks-adl/p01-manual.lisp",) + tuple(
        p for p in _problems_in("openstacks-adl", "p[0-9]*.lisp") if "manual" not in p
    )
    return [
        ExampleSet("rovers", "rovers/strips/domain.lisp", _problems_in("rovers/strips", "p[0-9]*.lisp")),
        ExampleSet(
            "satellite-cleaned",
            "satellite/strips/adlSat-cleaned.lisp",
            _problems_in("satellite/strips", "p[0-9]*.lisp"),
        ),
        ExampleSet(
            "satellite-pure", "satellite/strips/adlSat-pure.lisp", _problems_in("satellite/strips", "p[0-9]*.lisp")
        ),
        ExampleSet("openstacks", "openstacks-adl/domain.lisp", openstacks),
        ExampleSet("umt2", "UMT2/UMT2.lisp", ("UMT2/pfile1.lisp", "UMT2/pfile2.lisp", "UMT2/pfile3.lisp")),
    ]


@dataclass(frozen=True)
class Shop3Run:
    file: str
    problem: str
    plans: tuple[tuple[tuple[object, ...], ...], ...] | None  # each plan's steps; None if SHOP3 failed
    cpu_seconds: float
    error: str | None


def shop3_runs(name: str) -> list[Shop3Run]:
    """SHOP3's results for an example set, in the order SHOP3 planned them."""
    out = []
    for form in read_all((SHOP3_EXAMPLES / "expected" / f"{name}.sexp").read_text()):
        rec = {form[i]: form[i + 1] for i in range(0, len(form) - 1, 2)}
        plans = None
        if ":plans" in rec:
            plans = tuple(tuple(tuple(s) for s in p[::2]) for p in rec[":plans"])
        out.append(
            Shop3Run(str(rec[":file"]), str(rec[":problem"]).lower(), plans, float(rec[":cpu"]), rec.get(":error"))
        )
    return out
