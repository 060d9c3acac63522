"""The one rule for fixed-step runs: a period (sample, controller, chunk) is a whole number of timesteps; and
the parts a streamed run is cut into."""

import math

from .errors import BondbenchError


def steps_per(period: float, dt: float, what: str) -> int:
    """How many timesteps ``dt`` (s) make up ``period`` (s); raises :class:`BondbenchError` naming ``what``
    when the period is not a whole number (to 1e-9 relative) of at least one step."""
    n = int(round(period / dt))
    if n < 1 or abs(n * dt - period) > 1e-9 * period:
        raise BondbenchError(f"{what} ({period:g} s) is not a whole number of timesteps dt = {dt:g} s")
    return n


STREAM_SECONDS = 1.0  # s: the most simulated time one streamed part of a full-model run covers


def stream_parts(n_samples: int, sample_rate: float) -> list[tuple[int, int]]:
    """Consecutive sample index ranges ``[start, stop)`` of a run's ``n_samples`` samples at ``sample_rate`` (Hz),
    each spanning less than :data:`STREAM_SECONDS` from its first sample to its last (at least one sample each)."""
    per = max(1, math.floor(STREAM_SECONDS * sample_rate + 1e-9))
    return [(i, min(i + per, n_samples)) for i in range(0, n_samples, per)]
