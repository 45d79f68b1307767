"""Shared helpers for the planner's tests: the SHOP3 benchmark files and their expected results.

Not a test module (no ``test_`` prefix); test modules import it by name (pytest puts this folder on
``sys.path``)."""
from __future__ import annotations

from functools import lru_cache

from planner.shop import parse_domain, parse_problems
from planner.shop.benchmarks import shop_benchmarks_dir
from planner.shop.sexpr import read_all

BENCH = shop_benchmarks_dir()


@lru_cache(maxsize=None)
def domain(rel: str):
    path = BENCH / rel
    return parse_domain(path.read_text(), str(path))


@lru_cache(maxsize=None)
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
        out.append({"file": str(rec[":file"]), "problem": call[0], "which": opts.get(":which", ":first"),
                    "optimize": opts.get(":optimize-cost"), "n": rec.get(":n"), "plans": plans,
                    "error": rec.get(":error")})
    return out


def file_for(expected_file: str) -> str:
    """Map SHOP3's example path to the copy in shared/benchmarks/shop."""
    name = expected_file.rsplit("/", 1)[-1]
    if expected_file.startswith("examples/toy/"):
        return "toy/" + name
    if expected_file == "extra":
        return "toy/basic-example.lisp"
    return "features/" + name
