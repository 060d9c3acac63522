"""The quarter-car's scenario options: speed and the half-sine bump it drives over."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bondbench.reduced.vehicle import RoadInputs, Track

from ..scenarios import TableReader

SAMPLE_RATE = 1000.0  # Hz: divides the full model's 0.5 ms and the reduced model's 0.5 ms steps; scenarios' default
KEYS = frozenset({"speed_kmh", "bump_height", "bump_length"})


@dataclass(frozen=True)
class QuarterCarOptions:
    """Speed (km/h), bump height and length (m)."""

    speed_kmh: float
    bump_height: float = 0.05
    bump_length: float = 1.0

    @property
    def speed(self) -> float:
        """Car speed (m/s)."""
        return self.speed_kmh / 3.6

    def road(self) -> RoadInputs:
        """Road height and rate under the tyre: z = H sin(pi V t / L) for 0 <= t <= L/V, else 0 (m, m/s), in numpy;
        the same road as data (a half-sine track) for the reduced model's compiled pass."""
        height, length, speed = self.bump_height, self.bump_length, self.speed

        def inputs(t: np.ndarray) -> dict[str, np.ndarray]:
            phase = np.pi * speed * np.asarray(t, dtype=float) / length
            on = (phase >= 0.0) & (phase <= np.pi)
            road, rate = np.zeros(phase.shape), np.zeros(phase.shape)
            road[on] = height * np.sin(phase[on])  # only on the bump (a short part of a run)
            rate[on] = height * np.pi * speed / length * np.cos(phase[on])
            return {"road": road, "road_rate": rate}

        return RoadInputs(inputs, {"road_rate": Track.half_sine(height, length, speed)})


def parse(reader: TableReader, table: dict, after: int) -> QuarterCarOptions:
    """The quarter-car keys of a scenario table, checked (file, key and line in every error)."""
    return QuarterCarOptions(
        speed_kmh=reader.number(table, "speed_kmh", after, 0.0),
        bump_height=reader.number(table, "bump_height", after, 0.0, 0.05),
        bump_length=reader.number(table, "bump_length", after, 0.0, 1.0),
    )
