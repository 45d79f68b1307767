"""The coverage matrix: every robot (the fixtures' SRDL and the corpus') x every recipe with HTN
annotations (the fixtures' and the corpus' ``serve_drink`` / ``set_a_table``) x every semantic map (the
fixtures' and the corpus'), each cell the capability verdict, then the plan (how many, how long) or the
reason there is none, with its cold and warm times. ``bench/coverage.py`` prints it; the test suite pins
it (``tests/deliberation/test_delib_coverage.py``); one home, so both see the same matrix.

Every cell reads the same base knowledge (the project's ontologies and annotations, every SRDL, KnowRob's
real ``srdl2*.owl`` and RoboEarth's ``roboearth.owl``) plus its recipe's and its map's document. Cold is
the first request for the cell on a pipeline whose parse cache holds the documents (merging the knowledge,
matching, the initial state, compiling and planning); warm is the same request again (the compiled request
is cached, the search runs again). Times are CPU seconds of this process.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from rdflib import URIRef

from planner.owl.names import local_name

from .capabilities import recipes_in, robots_in
from .errors import DeliberationError
from .knowledge import Knowledge
from .namespaces import KNOWROB
from .pipeline import Deliberation, InstantiationResult
from .sources import GraphCache, Source, sources_from_paths

# the corpus documents every cell reads (besides the project's fixtures)
CORPUS_BASE = (
    "knowrob_knowrob__mod_srdl_owl_srdl2.owl",
    "knowrob_knowrob__mod_srdl_owl_srdl2-cap.owl",
    "knowrob_knowrob__mod_srdl_owl_srdl2-comp.owl",
    "knowrob_knowrob__mod_srdl_owl_srdl2-action.owl",
    "knowrob_knowrob__mod_srdl_owl_PR2.owl",
    "flavoi_roboearth__re_ontology_owl_amigo.owl",
    "flavoi_roboearth__re_ontology_owl_roboearth.owl",
)
# the corpus recipes the shipped annotations (fixtures/annotations/htn-knowrob.owl) cover
CORPUS_RECIPES = (
    ("knowrob_knowrob__knowrob_actions_owl_serve_drink.owl", "http://www.roboearth.org/kb/serve_drink.owl#ServeADrink"),
    ("flavoi_roboearth__re_ontology_owl_serve_drink.owl", "http://www.roboearth.org/kb/serve_drink.owl#ServeADrink"),
    ("flavoi_roboearth__re_ontology_owl_serve_drink_new.owl", "http://www.roboearth.org/kb/roboearth.owl#ServeADrink"),
    ("flavoi_roboearth__re_ontology_owl_set_a_table.owl", "http://www.roboearth.org/kb/set_a_table.owl#SetATable"),
)
CORPUS_MAPS = (
    "flavoi_roboearth__re_ontology_owl_map_hospital_room.owl",
    "flavoi_roboearth__re_ontology_owl_ias_hospital_room.owl",
    "flavoi_roboearth__re_ontology_owl_environment_map.owl",
    "knowrob_knowrob__ias_semantic_map_owl_ias_semantic_map.owl",
)
# values a person would pick on the plan form, where the recipe leaves a choice (local names)
PARAMETERS: dict[tuple[str, str], dict[str, str]] = {
    ("TransportADrink", "paper-world-map"): {
        "toLocation": "http://roboearth-deliberation.org/kb/paper-world.owl#bed1-top"
    },
}


@dataclass(frozen=True)
class Case:
    """One cell to compute: which robot, recipe and map, from which documents, with which parameters."""

    robot: str
    recipe: str
    recipe_file: str
    environment: str
    map_file: str
    sources: tuple[Source, ...]
    params: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class Cell:
    """A computed cell. ``verdict``: ``plan`` (``plans`` found, the chosen one ``actions`` long), ``no plan``
    (the planner's explanation in ``reason``), ``cannot`` (the capabilities ``reason`` lists are missing)
    or ``refused`` (the input error, named in ``reason``, after a capability verdict ``executable``)."""

    robot: str
    recipe: str
    recipe_file: str
    environment: str
    map_file: str
    verdict: str
    executable: bool | None
    plans: int
    actions: int | None
    reason: str
    cold: float
    warm: float

    def outcome(self) -> str:
        """The cell in a few words, what the test pins: ``plan 2x14``, ``cannot: ArmComponent, ...``,
        ``no plan: ...``, ``refused (can execute): ParameterError ...``."""
        if self.verdict == "plan":
            return f"plan {self.plans}x{self.actions}"
        return f"{self.verdict}: {self.reason}"

    def short(self) -> str:
        """The outcome without the message's wording: what a test pins (``refused: ParameterError``)."""
        if self.verdict == "refused":
            return "refused: " + self.reason.split(":", 1)[0]
        if self.verdict == "no plan":
            return "no plan"
        return self.outcome()


def _map_individuals(path: Path, cache: GraphCache) -> list[str]:
    """The ``knowrob:SemanticEnvironmentMap`` individuals a map document describes."""
    (source,) = sources_from_paths([path])
    kb = Knowledge.merge([cache.graph(source)])
    return [str(m) for m in kb.instances(KNOWROB.SemanticEnvironmentMap) if isinstance(m, URIRef)]


def coverage_cases(fixtures: Path, corpus_owl: Path, cache: GraphCache | None = None) -> list[Case]:
    """Every robot x recipe x map, in a stable order (robots, recipes, maps by name)."""
    cache = cache or GraphCache()
    base = [fixtures / "ontology", fixtures / "annotations", fixtures / "robots", fixtures / "recipes"]
    base_sources = sources_from_paths([*base, *(corpus_owl / f for f in CORPUS_BASE)])
    base_kb = Knowledge.merge([cache.graph(s) for s in base_sources])
    robots = sorted((str(r) for r in robots_in(base_kb)), key=local_name)
    recipes: list[tuple[str, str]] = [("", str(r)) for r in recipes_in(base_kb)]
    recipes += [(str(corpus_owl / f), iri) for f, iri in CORPUS_RECIPES]
    maps: list[tuple[str, str]] = []
    for path in [*sorted((fixtures / "environment").glob("*.owl")), *(corpus_owl / f for f in CORPUS_MAPS)]:
        maps += [(str(path), m) for m in _map_individuals(path, cache)]
    cases = []
    for recipe_file, recipe in recipes:
        for map_file, environment in maps:
            extra = [Path(p) for p in (recipe_file, map_file) if p and not p.startswith(str(fixtures / "environment"))]
            env_fixture = [Path(map_file)] if map_file.startswith(str(fixtures / "environment")) else []
            sources = base_sources + sources_from_paths([*extra, *env_fixture])
            params = PARAMETERS.get((local_name(recipe), local_name(environment)), {})
            for robot in robots:
                cases.append(
                    Case(robot, recipe, recipe_file, environment, map_file, sources, tuple(sorted(params.items())))
                )
    return cases


def _first_line(text: str, limit: int = 400) -> str:
    """A message on one line (a list of problems joined by "; "), at most ``limit`` characters."""
    line = "; ".join(part.strip(" -") for part in text.strip().splitlines() if part.strip(" -"))
    line = line.replace(":;", ":")
    return line if len(line) <= limit else line[: limit - 3] + "..."


def _cell(
    case: Case, result: InstantiationResult | None, error: DeliberationError | None, cold: float, warm: float
) -> Cell:
    name = local_name(case.recipe)
    common: dict[str, Any] = dict(
        robot=local_name(case.robot),
        recipe=name,
        recipe_file=Path(case.recipe_file).name if case.recipe_file else "fixtures/recipes",
        environment=local_name(case.environment),
        map_file=Path(case.map_file).name,
        cold=cold,
        warm=warm,
    )
    if error is not None:
        report = error.report
        executable = None if report is None else bool(report.executable)
        if report is not None and not report.executable:
            reason = ", ".join(sorted(local_name(m) for m in report.missing))
            return Cell(verdict="cannot", executable=False, plans=0, actions=None, reason=reason, **common)
        return Cell(
            verdict="refused",
            executable=executable,
            plans=0,
            actions=None,
            reason=f"{type(error).__name__}: {_first_line(str(error))}",
            **common,
        )
    assert result is not None
    if not result.report.executable:
        reason = ", ".join(sorted(local_name(m) for m in result.report.missing))
        return Cell(verdict="cannot", executable=False, plans=0, actions=None, reason=reason, **common)
    chosen = result.chosen_plan
    if chosen is None:
        return Cell(
            verdict="no plan",
            executable=True,
            plans=0,
            actions=None,
            reason=_first_line(result.explanation_text) or "no plan",
            **common,
        )
    return Cell(verdict="plan", executable=True, plans=len(result.plans), actions=chosen.actions, reason="", **common)


def run_case(pipeline: Deliberation, case: Case, *, warm: bool = True, time_limit: float = 30.0) -> Cell:
    """The cell of ``case``: cold on ``pipeline`` (whose parse cache may hold the documents), then warm."""
    times = []
    result: InstantiationResult | None = None
    error: DeliberationError | None = None
    for _ in range(2 if warm else 1):
        t0 = time.process_time()
        try:
            result = pipeline.instantiate(
                case.recipe, case.robot, case.environment, case.sources, params=dict(case.params), time_limit=time_limit
            )
            error = None
        except DeliberationError as exc:
            error, result = exc, None
        times.append(time.process_time() - t0)
    return _cell(case, result, error, times[0], times[-1] if warm else 0.0)


def coverage_matrix(
    cases: Sequence[Case],
    *,
    warm: bool = True,
    graphs: GraphCache | None = None,
    time_limit: float = 30.0,
    shared_pipeline: bool = False,
) -> list[Cell]:
    """Every case's cell. Each cell runs on a pipeline of its own (nothing compiled shared), whose
    parse cache is shared, so cold means "documents parsed, nothing else known"; ``shared_pipeline``
    runs all on one pipeline (cells of one recipe and map then share the merged knowledge: faster, for
    tests that pin outcomes, not times)."""
    shared = graphs or GraphCache()
    for case in cases:  # parse every document once, outside the timings
        for s in case.sources:
            shared.graph(s)
    cells = []
    one = Deliberation()
    one.graphs = shared
    for case in cases:
        pipeline = one if shared_pipeline else Deliberation()
        pipeline.graphs = shared
        cells.append(run_case(pipeline, case, warm=warm, time_limit=time_limit))
    return cells


def markdown_table(cells: Iterable[Cell], *, times: bool = True) -> str:
    """The matrix as a Markdown table (one row per cell), for BENCHMARKS.md."""
    head = "| recipe | map | robot | verdict | plan / reason |" + (" cold (s) | warm (ms) |" if times else "")
    rule = "|---|---|---|---|---|" + ("---:|---:|" if times else "")
    rows = [head, rule]
    for c in cells:
        what = f"{c.plans} plan(s), {c.actions} actions" if c.verdict == "plan" else c.reason.replace("|", "/")
        row = f"| {c.recipe} ({c.recipe_file}) | {c.environment} ({c.map_file}) | {c.robot} | {c.verdict} | {what} |"
        if times:
            row += f" {c.cold:.2f} | {c.warm * 1000:.0f} |"
        rows.append(row)
    return "\n".join(rows)


_SHORT = {"ParameterError": "parameters", "UnannotatedActionsError": "unannotated"}


def _brief(c: Cell) -> str:
    if c.verdict == "plan":
        return f"**{c.plans}×{c.actions}**"
    if c.verdict == "refused":
        kind = c.reason.split(":", 1)[0]
        return "refused: " + _SHORT.get(kind, kind)
    return c.verdict


def compact_table(cells: Sequence[Cell]) -> str:
    """The matrix as one row per recipe and map, one column per robot (``2×14``: 2 plans, the chosen one
    14 actions long; ``cannot``: capabilities missing; ``refused: parameters`` / ``unannotated``: the named
    input problem), with the slowest cold and warm time of the row."""
    robots = sorted({c.robot for c in cells}, key=str.lower)
    rows: dict[tuple[str, str, str], dict[str, Cell]] = {}
    for c in cells:
        rows.setdefault((c.recipe, c.recipe_file, f"{c.environment} ({c.map_file})"), {})[c.robot] = c
    out = [
        "| recipe (file) | map (file) | " + " | ".join(robots) + " | cold max (s) | warm max (ms) |",
        "|---|---|" + "---|" * len(robots) + "---:|---:|",
    ]
    for (recipe, file, env), by_robot in rows.items():
        briefs = [_brief(by_robot[r]) if r in by_robot else "" for r in robots]
        cold = max(c.cold for c in by_robot.values())
        warm = max(c.warm for c in by_robot.values())
        out.append(f"| {recipe} ({file}) | {env} | " + " | ".join(briefs) + f" | {cold:.2f} | {warm * 1000:.0f} |")
    return "\n".join(out)


__all__ = ["Case", "Cell", "compact_table", "coverage_cases", "coverage_matrix", "markdown_table", "run_case"]
