"""The machine adapter: everything the generic harness, scenarios, validate, bench, report and CLI need to know
about one machine, in the manner of dm_control's suite. Each machine's ``compare/<machine>/__init__.py`` defines
one :class:`Machine` named ``MACHINE``; :mod:`.registry` collects them. Generic code never names a machine.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bondbench.mjcf.errors import BondbenchError
from bondbench.mjcf.names import Inputs, Signal
from bondbench.mjcf.results import SimResult

from .comfort import ComfortSpec
from .plausibility import Plausibility
from .results import Check, Outcome
from .scenarios import Scenario, TableReader

if TYPE_CHECKING:
    from .drive_spec import DriveSpec

Counts = dict[str, int]
Figure = tuple[str, Path]  # (caption, PNG path)


@dataclass(frozen=True)
class Setting:
    """How to run a machine's models: the full model's MuJoCo integrator name and timestep (s), None keeping the
    MJCF's own; ``reduced``, the reduced model's variant (one of ``Machine.variants``; None: the machine's
    default, ignored by machines without variants); ``reduced_step``, the reduced model's RK4 step (s; None: its
    own; honoured by machines that list steps in ``Bench.reduced_steps``)."""

    integrator: str | None = None
    timestep: float | None = None
    reduced: str | None = None
    reduced_step: float | None = None


@dataclass(frozen=True)
class Bench:
    """What ``bondbench bench`` runs for a machine: one scenario, and full-model settings beside the MJCF's own.

    ``reference`` is the converged full-model setting every error is measured against (None: the MJCF's own
    integrator at a tenth of its timestep); bench checks it against the same integrator at twice its step.
    """

    scenario: str
    settings: tuple[Setting, ...] = ()
    reference: Setting | None = None
    reduced_steps: tuple[float, ...] = ()  # s: reduced-model RK4 steps timed beside its own


@dataclass(frozen=True)
class Machine:
    """One machine, registered once.

    ``parse_options(reader, table, after)`` turns the machine's keys of a ``[[scenario]]`` table into its typed
    options object (``option_keys`` lists the keys it accepts); ``simulate(scenario, model, mjcf, setting,
    sink=None, poses=True)`` runs one model (``"reduced"`` or ``"fullbody"``) and returns its result and size figures,
    handing ``sink(part)`` the result's consecutive parts as the model computes them (a full model: at most
    ``mjcf.timing.STREAM_SECONDS`` of samples each, as it goes; a reduced one: the whole result once; their
    join is the returned result; timed calls pass none) and, unless ``poses`` is False, the bodies' poses for the
    3D view; ``inputs`` is
    the vectorised input function both models receive. ``mjcf`` is a user's MJCF file replacing the built-in
    one (only for machines with a ``check``: the contract every such file must pass). ``variants`` names the
    reduced model's variants (a fidelity ladder, ``--reduced NAME``; empty: one reduced model), the first being
    the default; ``simulate`` reads the chosen one from ``setting.reduced``.
    """

    name: str
    description: str
    signals: tuple[Signal, ...]
    input_names: dict[str, str]
    option_keys: frozenset[str]
    parse_options: Callable[[TableReader, dict, int], Any]
    default_sample_rate: float  # Hz: divides the full model's timestep(s)
    inputs: Callable[[Scenario, Path | None], Inputs]
    simulate: Callable[..., tuple[SimResult, Counts]]  # (scenario, model, mjcf, setting, sink=None, poses=True)
    model_file: Callable[[Path | None], Path]  # the machine's MJCF (bodies drawn in the 3D view)
    mjcf_files: Callable[[Path | None], list[Path]]  # every file the models read (hashed into the log)
    bench: Bench
    add_run_arguments: Callable[[argparse.ArgumentParser], None]
    scenario_from_args: Callable[[argparse.Namespace], Scenario | None]  # None: the machine needs --scenario
    quick: tuple[str, ...] = ()  # scenario names of `validate --quick`
    extra_plots: tuple[str, ...] = ()  # signals drawn in every overlay besides the checked ones
    expand_sweep: Callable[[TableReader, dict, int], list[dict]] | None = None
    figures: Callable[[Sequence[Outcome], Path], list[Figure]] = lambda outcomes, out: []
    analytic: Callable[[Sequence[Scenario]], list[tuple[Check, str]]] = lambda scenarios: []
    report_notes: Callable[[Sequence[Outcome]], list[str]] = lambda outcomes: []
    every_signal_table: bool = False  # the report lists every compared signal of each run
    check: Callable[[Path], list[str]] | None = None  # contract check of a user's MJCF (None: not swappable)
    plausibility: Plausibility = Plausibility()  # bands a physically possible run stays in
    foxglove_layout: Path | None = None
    # the full model's compiled scene for a scenario (floor, terrain, bumps; a mujoco.MjModel): what `render` and
    # the 3D view draw around the machine; None: the machine file alone, on flat ground
    world: Callable[[Scenario, Path | None], Any] | None = None
    scenario_files: tuple[Path, ...] = field(default_factory=tuple)  # built-in scenario TOML files
    comfort: ComfortSpec | None = None  # ride-comfort measuring points (ISO 2631-1), checks and table labels
    variants: tuple[str, ...] = ()  # the reduced model's variants, the default first (empty: one reduced model)
    # raw_full(scenario, mjcf): the full model's MuJoCo steps on the scenario without its driver, prepared (a
    # fullbody.bare.BareRun; calling it steps and returns their wall time): bench's "driver overhead" yardstick
    raw_full: Callable[[Scenario, Path | None], Callable[[], float]] | None = None
    drive: Callable[[], DriveSpec] | None = None  # what `bondbench drive` steers (None: it cannot be driven)

    @property
    def default_variant(self) -> str | None:
        """The reduced variant run when none is chosen (None: the machine has no variants)."""
        return self.variants[0] if self.variants else None

    def variant(self, name: str | None) -> str | None:
        """The reduced variant ``name`` resolves to for this machine (None: the default; ignored, giving None, for a
        machine without variants). Raises :class:`BondbenchError` for a name the machine does not have."""
        if not self.variants:
            return None
        if name is None:
            return self.default_variant
        if name not in self.variants:
            raise BondbenchError(f"{self.name} has no reduced variant {name!r} (it has {', '.join(self.variants)})")
        return name

    # Sweeps (compare/sweep*.py). ``sweep_scene(scenario)``: the built-in scene a sweep edits for a scenario;
    # ``simulate`` then takes the edited copy as ``mjcf`` (None: a machine with a ``check`` edits its
    # ``scene.xml``; one without takes no MJCF quantities). ``batch_reduced(items, threads, poses)``
    # and ``rollout_full(items, threads, poses)`` run many (scenario, mjcf) variants of one model at once, one
    # ``(SimResult, Counts)`` (poses only if ``poses`` asks and the path has them) or the variant's
    # ``BondbenchError`` each; None: one ``simulate`` call per variant.
    sweep_scene: Callable[[Scenario], Path] | None = None
    batch_reduced: Callable[[Sequence[tuple[Scenario, Path | None]], int | None, bool], list[Any]] | None = None
    rollout_full: Callable[[Sequence[tuple[Scenario, Path | None]], int, bool], list[Any]] | None = None

    @property
    def signal_names(self) -> list[str]:
        return [s.name for s in self.signals]
