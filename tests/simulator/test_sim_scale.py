"""A step's cost does not grow with the number of static bodies: the paper plan run in the paper world
and in the same world with 400 more boxes beside it makes the same number of narrow-phase queries
(closest points, contacts, rays) and, beyond building the boxes and reading their poses once, no more
PyBullet calls; and it goes the same way, step by step (passive perception, which sees some of the boxes, casts a
batch of rays at them when it looks). Counted, not timed (speed: bench/simulate.py)."""

from __future__ import annotations

from collections import Counter
from typing import Any

import pybullet
import pytest

import simulator.world as world_module
from simulator.bullet import _CachingClient
from simulator.clutter import with_boxes
from simulator.execution import run_plan
from simulator.plan_input import read_plan
from simulator.semantic_map import read_semantic_map
from tests.simulator.conftest import DATA

BOXES = 400
NARROW_PHASE = ("getClosestPoints", "getContactPoints")  # rays: perception looks at the boxes it sees


def counted_run(monkeypatch, semantic_map, robot: str, plan) -> tuple[Any, Counter[str]]:
    calls: Counter[str] = Counter()

    class Counting(_CachingClient):
        def __getattr__(self, name: str) -> Any:
            function = super().__getattr__(name)
            if not callable(function):
                return function

            def counted(*args: Any, **kwargs: Any) -> Any:
                calls[name] += 1
                return function(*args, **kwargs)

            if name != "disconnect":
                self.__dict__[name] = counted
            return counted

    monkeypatch.setattr(world_module, "direct_client", lambda: Counting(connection_mode=pybullet.DIRECT))
    report = run_plan(semantic_map, robot, plan, record=True)
    return report, calls


@pytest.mark.parametrize("robot, plan", [("amigo", "amigo-paper-plan.json")])
def test_the_paper_plan_costs_the_same_beside_400_boxes(monkeypatch, paper_world, robot, plan):
    steps = read_plan(DATA / plan)
    paper = read_semantic_map(paper_world)
    small, small_calls = counted_run(monkeypatch, paper, robot, steps)
    big, big_calls = counted_run(monkeypatch, with_boxes(paper, BOXES), robot, steps)
    assert small.success and big.success
    assert [(s.step, s.outcome, s.reason) for s in big.steps] == [(s.step, s.outcome, s.reason) for s in small.steps]
    assert small.physics_steps == big.physics_steps > 5000
    for name in NARROW_PHASE:
        assert big_calls[name] == small_calls[name], name
    # Building a box and reading its pose and looks once are the only extra calls: a few per box, where a
    # loop over the static bodies at each physics step would add thousands per box.
    extra = sum(big_calls.values()) - sum(small_calls.values())
    assert 0 < extra <= 10 * BOXES, (extra, big_calls - small_calls)
