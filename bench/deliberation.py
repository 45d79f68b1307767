"""Benchmarks of the deliberation layer (issue 4): prints its figures and the machine.

    .venv/bin/python bench/deliberation.py [--repeat N] [--sizes 10 50 200]

- the paper's experiment for both robots: cold (fresh caches: parse, match, compile, plan, CPL) and
  warm (same knowledge again: cached compile, plan, CPL); targets cold < 1 s, warm < 50 ms;
- a scale series on generated corridors of rooms joined by doors (10, 50, 200 regions);
- capability matching of every robot against every recipe of the real corpus (fixtures/corpus), cold
  (indexes built from scratch; parsing reported separately); target < 200 ms;
- planning with time (a clock, durations, door windows: planner/deliberation/timing.py) against planning
  without it, CPU time of one request after parsing (match, compile, plan, CPL), on the paper's case and
  the scale series; target: at most 2x.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

from machine import describe  # bench/machine.py, beside this script

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests" / "deliberation"))  # generated_worlds.py: the scale series' maps

from generated_worlds import generated_world, write_semantic_map  # noqa: E402  (tests/deliberation/)

from planner.deliberation import Deliberation, KnowledgeSourceError, Source, sources_from_paths  # noqa: E402
from planner.deliberation.capabilities import RobotCapabilities, match, recipes_in, robots_in  # noqa: E402
from planner.deliberation.knowledge import Knowledge  # noqa: E402
from planner.deliberation.sources import GraphCache  # noqa: E402
from roboearth_web.knowledge.corpus import corpus_owl_dir  # noqa: E402

TASK = "http://roboearth-deliberation.org/kb/transport-drink.owl#TransportADrink"
ROBOTS = {
    "amigo": "http://roboearth-deliberation.org/kb/amigo.owl#amigo-robot1",
    "cob3-4": "http://roboearth-deliberation.org/kb/cob3-4.owl#cob3-4-robot1",
}
WORLD_MAP = "http://roboearth-deliberation.org/kb/paper-world.owl#paper-world-map"
PARAMS = {"objectActedOn": "world:coke1", "toLocation": "world:bed1-top"}


def robot_paths() -> list[Path]:
    """The generated SRDL in fixtures/robots/ when it exists, else the test copies."""
    found = {}
    for folder in (REPO / "fixtures" / "robots", REPO / "tests" / "deliberation" / "data"):
        for p in sorted(folder.glob("*.owl")) if folder.is_dir() else []:
            found.setdefault(p.name, p)
    return list(found.values())


def knowledge(world: Path | Source | None = None) -> list[Source]:
    fx = REPO / "fixtures"
    paths = [fx / "ontology", fx / "recipes", fx / "annotations", *robot_paths()]
    sources = list(sources_from_paths(paths))
    if world is None:
        sources += sources_from_paths([fx / "environment"])
    else:
        sources.append(world)
    return sources


def ms(x: float) -> str:
    return f"{x * 1000:8.1f} ms"


def paper(repeat: int) -> None:
    print("\n== the paper's experiment (median of", repeat, "runs) ==")
    sources = knowledge()
    for name, robot in ROBOTS.items():
        cold, warm, stages = [], [], []
        for _ in range(repeat):
            d = Deliberation()
            t = time.perf_counter()
            r = d.instantiate(TASK, robot, WORLD_MAP, sources, params=PARAMS)
            cold.append(time.perf_counter() - t)
            stages.append(r.timings)
            t = time.perf_counter()
            w = d.instantiate(TASK, robot, WORLD_MAP, sources, params=PARAMS)
            warm.append(time.perf_counter() - t)
            assert w.cached and r.chosen is not None
        st = {k: statistics.median(s[k] for s in stages) for k in stages[0]}
        detail = ", ".join(f"{k} {v * 1000:.1f}" for k, v in st.items() if k != "total")
        print(
            f"{name:8s} cold {ms(statistics.median(cold))}  warm {ms(statistics.median(warm))}   "
            f"plans {len(r.plans)}, chosen {r.chosen_plan.actions} actions   [cold ms: {detail}]"
        )
        print(
            f"{'':8s} targets: cold < 1 s {'ok' if statistics.median(cold) < 1 else 'MISSED'}, "
            f"warm < 50 ms {'ok' if statistics.median(warm) < 0.05 else 'MISSED'}"
        )


def scale(sizes: list[int]) -> None:
    print("\n== scale series: generated corridors of rooms joined by doors (4 regions a room) ==")
    params = {"objectActedOn": "world:drink1", "toLocation": "world:bed1-top"}
    for n in sizes:
        smap = generated_world(n)
        world = Source(f"generated-world-{n}.owl", write_semantic_map(smap).encode(), "xml")
        env = smap.namespace + smap.map_name
        params = {"objectActedOn": smap.namespace + "drink1", "toLocation": smap.namespace + "bed1-top"}
        for name, robot in ROBOTS.items():
            d = Deliberation()
            t = time.perf_counter()
            r = d.instantiate(TASK, robot, env, knowledge(world), params=params, time_limit=120)
            total = time.perf_counter() - t
            chosen = r.chosen_plan.actions if r.chosen is not None else "-"
            print(
                f"{n:4d} regions {name:8s} total {ms(total)}  plan {ms(r.timings.get('plan', 0))}  "
                f"compile {ms(r.timings.get('compile', 0))}  plans {len(r.plans)}  chosen {chosen} actions"
                + (f"  (limit: {r.limit})" if r.limit else "")
            )


def _request_cpu(
    sources: list[Source], robot: str, env: str, params: dict[str, str], timed: bool, repeat: int
) -> tuple[float, int, float | None]:
    """Median CPU seconds of one request on parsed knowledge (a fresh pipeline, its graphs parsed
    beforehand), the chosen plan's actions and its expected duration."""
    cpu = []
    for _ in range(repeat):
        d = Deliberation()
        d.knowledge(tuple(sources))  # parsing is the same with and without time: left out
        t = time.process_time()
        r = d.instantiate(TASK, robot, env, sources, params=params, time_limit=300, timed=timed)
        cpu.append(time.process_time() - t)
    plan = r.chosen_plan
    return statistics.median(cpu), plan.actions if plan else -1, plan.duration if plan else None


def time_aware(sizes: list[int], repeat: int) -> None:
    print("\n== planning with time against without (CPU time of a request after parsing, median) ==")
    cases: list[tuple[str, list[Source], str, dict[str, str]]] = [("paper", knowledge(), WORLD_MAP, PARAMS)]
    for n in sizes:
        smap = generated_world(n)
        world = Source(f"generated-world-{n}.owl", write_semantic_map(smap).encode(), "xml")
        params = {"objectActedOn": smap.namespace + "drink1", "toLocation": smap.namespace + "bed1-top"}
        cases.append((f"{n} regions", knowledge(world), smap.namespace + smap.map_name, params))
    for label, sources, env, params in cases:
        reps = repeat if label == "paper" else max(1, repeat // 5)
        for name, robot in ROBOTS.items():
            plain, n_plain, _ = _request_cpu(sources, robot, env, params, False, reps)
            timed, n_timed, duration = _request_cpu(sources, robot, env, params, True, reps)
            ratio = timed / plain if plain else float("nan")
            took = f"{duration:.1f} s" if duration is not None else "-"
            print(
                f"{label:12s} {name:8s} without {ms(plain)}  with {ms(timed)}  ratio {ratio:4.2f} "
                f"{'ok' if ratio <= 2 else 'MISSED'} (target <= 2)   "
                f"chosen {n_plain}/{n_timed} actions, expected {took}"
            )


def corpus_matching() -> None:
    print("\n== capability matching: every robot x every recipe of the corpus ==")
    owl = corpus_owl_dir()
    sources = [s for s in sources_from_paths([owl])]
    t = time.perf_counter()
    graphs, refused = [], []
    cache = GraphCache()
    for s in sources:
        try:
            graphs.append(cache.graph(s))
        except KnowledgeSourceError as exc:  # the malformed upstream files
            refused.append(f"{Path(s.name).name}: {str(exc)[:90]}")
    parsed = time.perf_counter() - t
    t = time.perf_counter()
    kb = Knowledge.merge(graphs)
    merged = time.perf_counter() - t
    t = time.perf_counter()
    robots, recipes = robots_in(kb), recipes_in(kb)
    answers = []
    for r in robots:
        rc = RobotCapabilities(kb, r)
        answers += [match(kb, a, r, rc) for a in recipes]
    matched = time.perf_counter() - t
    ok = sum(a.executable for a in answers)
    print(
        f"{len(sources)} documents ({len(refused)} refused), {len(kb.graph)} triples: "
        f"parse {ms(parsed)}, merge {ms(merged)}"
    )
    print(
        f"{len(robots)} robots x {len(recipes)} recipes = {len(answers)} answers ({ok} executable): "
        f"matching cold {ms(matched)}  target < 200 ms {'ok' if matched < 0.2 else 'MISSED'}"
    )
    for line in refused:
        print("  refused:", line)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 50, 200])
    ap.add_argument("--only-time", action="store_true", help="only the planning with time against without")
    args = ap.parse_args()
    if args.only_time:
        print("machine:", describe())
        time_aware(args.sizes, args.repeat)
        replan_cost(args.repeat)
        return
    print("machine:", describe())
    paper(args.repeat)
    scale(args.sizes)
    corpus_matching()
    time_aware(args.sizes, args.repeat)
    replan_cost(args.repeat)


def replan_cost(repeat: int) -> None:
    """The cost of one replan (the paper case, the drink moved while the robot drove), with and without
    time; bench/replanning.py has it with the monitored runs in the simulator."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import replanning  # bench/replanning.py

    replanning.one_replan(replanning.sources(), max(repeat, 5))


if __name__ == "__main__":
    main()
