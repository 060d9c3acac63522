"""Built-in MJCF models (package data) and the contract both models share: names and the error base.

``bondbench.reduced`` and ``bondbench.fullbody`` never import each other or ``bondbench.compare``; what they
share lives here as data: the model files, the list of signal and input names (:mod:`.names`) and the error
base class (:mod:`.errors`).
"""

from pathlib import Path

MJCF_DIR = Path(__file__).resolve().parent


def model_path(machine: str, file: str = "scene.xml") -> Path:
    """Path of a built-in model file, e.g. ``model_path("truck", "truck.xml")``."""
    return MJCF_DIR / machine / file
