"""The project's own robot descriptions (URDF) and the script that writes them."""

from pathlib import Path

MODELS_DIR = Path(__file__).resolve().parent
