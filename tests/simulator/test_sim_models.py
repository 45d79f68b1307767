"""The project's robot models: the committed URDFs are what ``tests/simulator/robot_models.py`` writes, so
a dimension is changed in one place and the URDFs never drift from it."""

from __future__ import annotations

import pytest

from simulator.models import MODELS_DIR
from tests.simulator.robot_models import write_models


@pytest.mark.parametrize("name", ["amigo.urdf", "cob3-4.urdf"])
def test_committed_urdfs_are_the_builders_output(name, tmp_path):
    written = {p.name: p for p in write_models(tmp_path)}
    assert written[name].read_text() == (MODELS_DIR / name).read_text(), (
        "regenerate: python -m tests.simulator.robot_models (then the SRDL fixtures, see test_sim_urdf2srdl.py)"
    )
