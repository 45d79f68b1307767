"""Shared fixtures of the simulator tests: where the repo's fixtures and the real corpus are, and the
paper's plans run once per session (each run is seconds of physics; several tests read one report)."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = Path(__file__).resolve().parent / "data"
PAPER_WORLD = REPO / "fixtures" / "environment" / "paper-world.owl"


@pytest.fixture(scope="session")
def corpus(corpus_dir) -> Path:
    return corpus_dir


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def paper_world() -> Path:
    assert PAPER_WORLD.is_file(), f"{PAPER_WORLD} is missing"
    return PAPER_WORLD


class PlanRuns:
    """Runs a plan file once per session and keeps its report (and the frames a callback saw)."""

    def __init__(self, world: Path):
        self.world = world
        self.reports = {}
        self.frames = {}
        self.progress = {}
        self.detections = {}

    def run(self, robot: str, plan: str):
        key = (robot, plan)
        if key not in self.reports:
            from simulator.execution import run_plan
            from simulator.plan_input import read_plan

            frames, progress, detections = [], [], []
            self.reports[key] = run_plan(
                self.world,
                robot,
                read_plan(DATA / plan),
                frame_callback=frames.append,
                frame_rate=5.0,
                progress=lambda k, n, s: progress.append((k, n, s)),
                detection_callback=detections.append,
            )
            self.frames[key], self.progress[key], self.detections[key] = frames, progress, detections
        return self.reports[key]


@pytest.fixture(scope="session")
def plan_runs(paper_world) -> PlanRuns:
    return PlanRuns(paper_world)
