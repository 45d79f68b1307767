"""Benchmarks of monitored execution (issue 11, items 3 and 4): prints its figures and the machine.

    .venv/bin/python bench/replanning.py [--repeat N]

- the cost of one replan (observed state -> initial state -> the rest of the task planned again), CPU time,
  with time and without, on the paper's case (the drink moved to the bed while Amigo drove to the
  cabinet) and on the three-room case (door2 closed on the way back); target: under 50 ms;
- a whole monitored run of each case in the simulator (the failure, the replan, the new plan to the end),
  CPU time and simulated time, and the same plan run without a failure for comparison.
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

from planner.deliberation import Deliberation, sources_from_paths  # noqa: E402
from planner.deliberation.observed import ObservedDoor, ObservedObject, ObservedState  # noqa: E402
from planner.deliberation.replanning import Replanner  # noqa: E402
from simulator.execution import Disturbance, RunOptions  # noqa: E402
from simulator.monitoring import execute_monitored  # noqa: E402

KB = "http://roboearth-deliberation.org/kb/"
AMIGO = KB + "amigo.owl#amigo-robot1"
TASK, WORLD = KB + "transport-drink.owl#TransportADrink", KB + "paper-world.owl#paper-world-map"
PARAMS = {"objectActedOn": "world:coke1", "toLocation": "world:bed1-top"}
FETCH, ROOMS = KB + "fetch-cup.owl#FetchACupAndComeBack", KB + "three-rooms.owl#three-rooms-map"
ROOMS_PARAMS = {"toLocation": KB + "three-rooms.owl#table2-top"}
TARGET_MS = 50.0


def sources():
    fx = REPO / "fixtures"
    return sources_from_paths([fx / d for d in ("ontology", "environment", "recipes", "annotations", "robots")])


def cpu_ms(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append((time.process_time() - t0) * 1000)
    return statistics.median(times)


def one_replan(src, repeat: int) -> None:
    print("one replan, CPU time (median of", repeat, "runs):")
    moved = ObservedState(
        robot="amigo-robot1",
        region="cabinet1-reachable-space",
        time=7.4,
        grippers={"amigo-arm-left": "object-state-open", "amigo-arm-right": "object-state-closed"},
        parked=("amigo-arm-left", "amigo-arm-right"),
        objects={"coke1": ObservedObject((11.0, 2.38, 0.66, 0.0, 0.0, 0.0, 1.0), "bed1")},
        doors={"door1": ObservedDoor("closed", 45.0)},
    )
    for timed in (False, True):
        replanner = Replanner(TASK, AMIGO, WORLD, src, params=PARAMS, timed=timed)
        plan = replanner.original_plans()[0]
        failed = plan.steps.index(("!move-arm-to", "amigo-arm-left", "coke1-pose"))
        assert replanner.replan(plan, failed, moved).chosen is not None
        ms = cpu_ms(lambda r=replanner, p=plan, f=failed: r.replan(p, f, moved), repeat)
        mark = "ok" if ms < TARGET_MS else "OVER TARGET"
        print(
            f"  paper, drink moved, {'with' if timed else 'without'} time: {ms:.1f} ms ({mark}, target {TARGET_MS:g})"
        )


def monitored_runs(src) -> None:
    print("monitored runs in the simulator (CPU time, simulated time):")
    deliberation = Deliberation()
    paper = deliberation.instantiate(TASK, AMIGO, WORLD, src, params=PARAMS)
    steps = [tuple(map(str, s)) for s in paper.chosen_plan.steps]
    replanner = Replanner(TASK, AMIGO, WORLD, src, params=PARAMS)
    world = REPO / "fixtures" / "environment" / "paper-world.owl"
    for label, disturb in (("paper, no failure", ()), ("paper, drink moved", (Disturbance(2, "coke1", "bed1-top"),))):
        t0 = time.process_time()
        run = execute_monitored(
            world, "amigo", steps, replanner=replanner, options=RunOptions(record=False, disturbances=disturb)
        )
        cpu = time.process_time() - t0
        print(
            f"  {label}: {run.outcome} after {run.replans} replan(s), {cpu:.2f} s CPU, {run.sim_time:.1f} s simulated"
        )
    rooms = deliberation.instantiate(FETCH, AMIGO, ROOMS, src, params=ROOMS_PARAMS, timed=False)
    replanner = Replanner(FETCH, AMIGO, ROOMS, src, params=ROOMS_PARAMS)
    t0 = time.process_time()
    run = execute_monitored(
        REPO / "fixtures" / "environment" / "three-rooms.owl",
        "amigo",
        [tuple(map(str, s)) for s in rooms.chosen_plan.steps],
        replanner=replanner,
        options=RunOptions(record=False),
    )
    cpu = time.process_time() - t0
    replan = next(e for e in run.events if e["kind"] == "replan")
    print(
        f"  three rooms, planned without time, door2 closed on the way back: {run.outcome} after {run.replans} "
        f"replan(s) ({replan['seconds'] * 1000:.1f} ms wall), {cpu:.2f} s CPU, {run.sim_time:.1f} s simulated"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=20)
    args = parser.parse_args()
    print(describe())
    src = sources()
    one_replan(src, args.repeat)
    monitored_runs(src)


if __name__ == "__main__":
    main()
