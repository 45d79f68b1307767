"""The project's own robot descriptions: ``amigo.urdf`` and ``cob3-4.urdf`` (written by
``tests/simulator/robot_models.py``) and their MoveIt-style groups files (``*.srdf``)."""

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent
