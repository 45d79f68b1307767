"""Cost of the hostile RDF documents of issue 9, and of the cases whose timing used to be asserted
inside tests/owl: CPU seconds (``time.process_time``) and output sizes. Prints figures; asserts nothing.

    .venv/bin/python bench/owl_limits.py [--budget SECONDS] [--code DIR]

Each family grows its input until one measurement costs more than ``--budget`` CPU seconds
(default 20), so the run stays bounded even on code with a quadratic or exponential path.
``--code DIR`` imports ``planner`` from DIR instead of this checkout (e.g. an older revision
unpacked with ``git archive <rev> planner | tar -x -C DIR``), to compare before and after.
Each section runs in a fresh process. Linear cost shows as CPU seconds roughly doubling when the
input doubles.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import subprocess
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from machine import describe  # bench/machine.py, beside this script

REPO = Path(__file__).resolve().parent.parent
SECTIONS = 9


class _Counter(io.TextIOBase):
    def __init__(self) -> None:
        self.chars = 0

    def write(self, text: str) -> int:
        self.chars += len(text)
        return len(text)


def _cpu(fn: Callable[[], Any]) -> tuple[float, Any, int]:
    """CPU seconds of ``fn()``, its result (or the exception it raised), and what it printed."""
    printed = _Counter()
    start = time.process_time()
    with contextlib.redirect_stdout(printed):
        try:
            result = fn()
        except Exception as exc:  # noqa: BLE001 - a refusal is a result here
            result = exc
    return time.process_time() - start, result, printed.chars


# A family also stops growing once a diff's output passes this many bytes (exponential output would
# exhaust the machine's memory a few sizes later).
MAX_OUTPUT_BYTES = 200_000_000
_too_big: list[int] = []


def _family(title: str, sizes: Iterable[int], run: Callable[[int], str], budget: float) -> None:
    print(f"\n== {title} ==", flush=True)
    _too_big.clear()
    for size in sizes:
        start = time.process_time()
        line = run(size)
        print(f"  {line}", flush=True)
        if time.process_time() - start > budget:
            print(f"  (stopped: the last measurement cost more than {budget:g} s of CPU)")
            break
        if _too_big:
            print(f"  (stopped: the last output passed {MAX_OUTPUT_BYTES:,} bytes)")
            break


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=float, default=20.0, help="CPU seconds after which a family stops growing")
    parser.add_argument("--code", type=Path, default=REPO, help="directory holding the planner package to measure")
    parser.add_argument("--only", type=int, default=0, help=argparse.SUPPRESS)  # one section, in this process
    args = parser.parse_args()
    if not args.only:
        # each section in a fresh process: CPython's `s += piece` is quadratic or not depending on what
        # the heap went through before (a section that freed 300 MB makes the next one look linear)
        print(describe(f"planner from {args.code.resolve()}"), flush=True)
        for section in range(1, SECTIONS + 1):
            command = [sys.executable, __file__, "--only", str(section), "--budget", str(args.budget)]
            subprocess.run([*command, "--code", str(args.code)], check=True)
        return 0
    sys.path.insert(0, str(REPO))
    sys.path.insert(0, str(args.code.resolve()))

    from planner.owl.diff import graph_diff, unified_text_diff
    from planner.owl.parsing import OwlParseError, parse_rdf
    from tests.owl.hostile import (
        diff_output_bytes,
        exponential_blank_nodes,
        long_turtle_string,
        shared_list,
    )

    budget = args.budget

    def parse_and_render(data: bytes, fmt: str = "turtle") -> str:
        parse_s, graph, _ = _cpu(lambda: parse_rdf(data, format=fmt, source="hostile"))
        if isinstance(graph, Exception):
            return f"{len(data):>10,} bytes: refused in {parse_s:.3f} s ({str(graph)[:90]})"
        diff_s, diff, _ = _cpu(lambda: graph_diff(None, graph))
        if isinstance(diff, Exception):
            return f"{len(data):>10,} bytes: parse {parse_s:.3f} s, diff failed after {diff_s:.2f} s: {diff!r:.80}"
        if diff_output_bytes(diff) > MAX_OUTPUT_BYTES:
            _too_big.append(diff_output_bytes(diff))
        return (
            f"{len(data):>10,} bytes, {len(graph):>7,} triples: parse {parse_s:7.3f} s CPU, "
            f"diff {diff_s:7.3f} s CPU, diff output {diff_output_bytes(diff):>13,} bytes"
        )

    if args.only == 1:
        _family(
            "1. exponential blank-node rendering (each node points twice to the next; issue's file at 24 levels)",
            (12, 16, 20, 22, 24, 200, 2000),
            lambda n: f"levels {n:>5}: " + parse_and_render(exponential_blank_nodes(n)),
            budget,
        )
    elif args.only == 2:
        _family(
            '2. Turtle """long string""" of short lines (450,000 lines: 4.95 MB)',
            (25_000, 50_000, 100_000, 200_000, 450_000),
            lambda n: f"lines {n:>7,}: " + parse_and_render(long_turtle_string(n)),
            budget,
        )
    elif args.only == 3:
        _family(
            "3. one blank-node list shared by every subject (subjects x items)",
            (250, 500, 1000, 1500),
            lambda n: f"{n:>5} x {n:<5}: " + parse_and_render(shared_list(n, n)),
            budget,
        )
    elif args.only == 4:

        def long_nt_line(n: int) -> str:
            data = f'<http://e.org/s> <http://e.org/p> "{"a" * n}" .\n'.encode()
            seconds, _, _ = _cpu(lambda: parse_rdf(data, format="nt", source="long.nt"))
            return f"{len(data):>10,} bytes on one line: parse {seconds:.3f} s CPU"

        sizes = (250_000, 500_000, 1_000_000, 4_000_000)
        _family("4. N-Triples literal on one long line", sizes, long_nt_line, budget)
    elif args.only == 5:

        def nt_error_on_last_line(n: int) -> str:
            lines = [f'<http://e.org/s{i}> <http://e.org/p> "{i}" .\n' for i in range(n - 1)]
            data = ("".join(lines) + "<http://e.org/broken> <http://e.org/p> .\n").encode()
            seconds, error, printed = _cpu(lambda: parse_rdf(data, format="nt", source="big.nt"))
            where = f"line {error.line}" if isinstance(error, OwlParseError) else repr(error)[:60]
            return f"{n:>8,} lines: refused at {where} in {seconds:.2f} s CPU, {printed:,} characters printed to stdout"

        _family("5. N-Triples error on the last line", (20_000, 200_000), nt_error_on_last_line, budget)
    elif args.only == 6:
        print("\n== 6. hostile XML (was asserted < 1 s in test_owl_parsing.py) ==")
        cases = _load_test_module(REPO / "tests" / "owl" / "test_owl_parsing.py")
        flat = (
            '<?xml version="1.0"?><!DOCTYPE rdf:RDF [<!ENTITY e "' + "e" * 500 + '">]>\n' + cases.RDF_HEAD
            + '<rdf:Description rdf:about="http://example.org/x"><rdfs:comment>' + "&e;" * 4000
            + "</rdfs:comment></rdf:Description></rdf:RDF>"
        )  # fmt: skip
        attacks = {name: getattr(cases, name) for name in ("BILLION_LAUGHS", "QUADRATIC_NESTED", "QUADRATIC_FLAT")}
        attacks |= {"EXTERNAL_ENTITY": cases.EXTERNAL_ENTITY, "EXTERNAL_DTD": cases.EXTERNAL_DTD, "flat refs": flat}
        for name, text in attacks.items():
            seconds, error, _ = _cpu(lambda text=text: parse_rdf(text, source="attack.owl"))
            print(f"  {name:<18} {len(text):>7,} bytes: {seconds:.4f} s CPU -> {str(error)[:70]}")
    elif args.only == 7:
        print("\n== 7. long multi-line RDF/XML literal (was asserted < 2 s) ==")
        head = _load_test_module(REPO / "tests" / "owl" / "test_owl_parsing.py").RDF_HEAD
        for lines in (100_000, 400_000):
            body = "a line of a long rdfs:comment\n" * lines
            text = (
                head + '<rdf:Description rdf:about="http://example.org/x"><rdfs:comment>' + body
                + "</rdfs:comment></rdf:Description></rdf:RDF>"
            )  # fmt: skip
            seconds, _, _ = _cpu(lambda text=text: parse_rdf(text))
            print(f"  {lines:>7,} lines ({len(text):,} bytes): parse {seconds:.3f} s CPU")
    elif args.only == 8:
        print("\n== 8. diff of a 3000-item list and a 3000-node chain (was asserted < 10 s in test_owl_diff.py) ==")
        items = " ".join(f"k:waypoint{i}" for i in range(3000))
        old_text = (
            "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
            "@prefix k: <http://ias.cs.tum.edu/kb/knowrob.owl#> .\n"
            f"k:Waypoint owl:equivalentClass [ owl:oneOf ( {items} ) ] .\n"
        )
        new_text = old_text.replace("k:waypoint1500 ", "k:waypoint1500b ")
        chain = "".join(f"_:n{i} k:next _:n{i + 1} .\n" for i in range(3000))
        old = parse_rdf(old_text + f"k:route k:next _:n0 .\n{chain}", format="turtle")
        new = parse_rdf(new_text + f"k:route k:next _:n0 .\n{chain}", format="turtle")
        seconds, diff, _ = _cpu(lambda: graph_diff(old, new))
        output = diff_output_bytes(diff)
        print(f"  {len(old):,} -> {len(new):,} triples: diff {seconds:.3f} s CPU, output {output:,} bytes")
    elif args.only == 9:
        print("\n== 9. text diff, every other line of 20,000 changed (was asserted < 8 s) ==")
        old_lines = [f'<http://e.org/s{i}> <http://e.org/p> "{i}" .\n' for i in range(20000)]
        new_lines = [line if i % 2 else line.replace('"', '"v', 1) for i, line in enumerate(old_lines)]
        seconds, text, _ = _cpu(lambda: unified_text_diff("".join(old_lines), "".join(new_lines)))
        print(f"  {seconds:.3f} s CPU -> {text.splitlines()[2][:80]!r}")
    return 0


def _load_test_module(path: Path) -> Any:
    import importlib.util

    spec = importlib.util.spec_from_file_location("owl_parsing_cases", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


if __name__ == "__main__":
    raise SystemExit(main())
