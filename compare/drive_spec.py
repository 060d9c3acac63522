"""What a machine offers to ``bondbench drive``: its operator controls (name, unit, range, keys) and the
stepper each model is driven on. Each machine that can be driven sets ``Machine.drive`` to a factory of one
:class:`DriveSpec` (in ``compare/<machine>/keys.py``); this module names no machine.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .environment import Physics


@dataclass(frozen=True)
class Control:
    """One operator command: its name (the stepper's action key and the JSON-lines key), unit and range, the
    keys that lower and raise it by ``step`` per press, and the value it starts at (and returns to on the
    neutral key). ``toggle``: a 0/1 command that one key (``keys[1]``) switches; ``keys[0]`` is then unused."""

    name: str
    unit: str
    low: float
    high: float
    keys: tuple[str, str]
    step: float
    description: str
    neutral: float = 0.0
    toggle: bool = False

    def clip(self, value: float) -> float:
        """``value`` held inside the control's range."""
        return min(self.high, max(self.low, value))


@dataclass(frozen=True)
class DriveSpec:
    """A machine driven live: ``controls`` in key-map order; ``stepper(model)`` builds a horizon-free stepper of
    ``model`` (``"reduced"`` or ``"fullbody"``) at the scenario's start, with its control period (s), paced one
    period per tick; ``scenario`` names the built-in scenario whose start and ground the session uses (its
    scene drawn in the 3D view); ``action(commands)`` turns the held commands into the stepper's action
    (default: the commands themselves)."""

    controls: tuple[Control, ...]
    stepper: Callable[[str], tuple[Physics, float]]
    scenario: str
    neutral_key: str = " "
    quit_keys: tuple[str, ...] = ("q",)
    action: Callable[[dict[str, float]], dict[str, float]] | None = None

    def neutral(self) -> dict[str, float]:
        """Every command at its starting value."""
        return {c.name: c.neutral for c in self.controls}
