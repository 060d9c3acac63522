"""ISO 8608 random road profiles: seeded two-track profiles of classes A to H, and the road under each wheel.

ISO 8608 (1995/2016) describes a road by the one-sided displacement PSD of its profile against the spatial
frequency n (cycles/m), ``G_d(n) = G_d(n0) (n / n0)^-w`` with ``n0 = 0.1`` cycles/m and waviness ``w = 2``; the
classes A to H have geometric-mean ``G_d(n0) = 16e-6 * 4^k`` m^3 (k = 0 for A ... 7 for H) and limits a factor 2
either side. A profile here is the harmonic superposition over the standard's band 0.011 .. 2.83 cycles/m on a
grid of spacing ``1 / length``: deterministic amplitudes ``sqrt(2 G_d(n) dn)``, phases uniform from the seed.

Left and right tracks: an isotropic road surface (the same statistics in every direction, Dodds & Robson, J.
Sound Vib. 31 (1973) 175-183) whose tracks have the ISO 8608 PSD with w = 2 has, between two parallel tracks a
distance B apart, the real coherence function ``gamma(n) = 2 pi n B K1(2 pi n B)`` (K1: modified Bessel function
of the second kind): 1 for long waves, which lift both sides alike, falling to 0.5 at ``n B = 0.200``. The right
track is ``gamma`` times the left plus ``sqrt(1 - gamma^2)`` times an independent profile of the same PSD, so
both have the class PSD and their coherence is ``gamma(n)``. Wheels on one side follow the same track, the rear
ones a wheelbase behind (delay A / V, as the paper delays the bump). The first ``TAPER`` metres fade in with a
raised cosine, so the vehicle leaves its static equilibrium smoothly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from bondbench.mjcf.errors import BondbenchError
from bondbench.reduced.vehicle import RoadInputs, Track

if TYPE_CHECKING:
    from scipy.interpolate import CubicSpline

CLASSES = "ABCDEFGH"
N0 = 0.1  # cycles/m, the reference spatial frequency
WAVINESS = 2.0  # w of the ISO 8608 PSD
GD_CLASS_A = 16e-6  # m^3, geometric-mean G_d(n0) of class A; each class is 4x the one before
BAND = (0.011, 2.83)  # cycles/m, the spatial frequency band of ISO 8608's classification
DX = 0.02  # m, profile grid (17 points per wavelength at the band's top)
TAPER = 5.0  # m, raised-cosine fade-in at the start of the road


class RoadError(BondbenchError):
    """A road class, seed, speed or length that is wrong."""


def class_psd(road_class: str) -> float:
    """Geometric-mean ``G_d(n0)`` (m^3) of ISO 8608 class ``road_class`` (A .. H)."""
    if not isinstance(road_class, str) or len(road_class) != 1 or road_class.upper() not in CLASSES:
        raise RoadError(f"unknown ISO 8608 road class {road_class!r} (classes: {', '.join(CLASSES)})")
    return GD_CLASS_A * 4.0 ** CLASSES.index(road_class.upper())


def class_limits(road_class: str) -> tuple[float, float]:
    """Lower and upper ``G_d(n0)`` limits (m^3) of a class: a factor 2 either side of its geometric mean."""
    mean = class_psd(road_class)
    return mean / 2.0, mean * 2.0


def psd(n: np.ndarray, road_class: str) -> np.ndarray:
    """The class's displacement PSD ``G_d(n)`` (m^3) at spatial frequencies ``n`` (cycles/m)."""
    return class_psd(road_class) * (np.asarray(n, float) / N0) ** -WAVINESS


def coherence(n: np.ndarray, track: float) -> np.ndarray:
    """Coherence ``gamma(n) = 2 pi n B K1(2 pi n B)`` of two parallel tracks ``track`` = B metres apart on an
    isotropic road with w = 2 (module docstring); 1 at n = 0."""
    import scipy.special  # here, not at import: a run without a random road never loads scipy

    z = 2.0 * np.pi * np.asarray(n, float) * track
    with np.errstate(invalid="ignore"):
        out = z * scipy.special.k1(np.where(z > 0, z, 1.0))
    return np.where(z > 0, out, 1.0)


def check_seed(seed: object) -> int:
    """``seed`` if it is a non-negative integer (not a bool), else :class:`RoadError`."""
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise RoadError(f"road seed must be a non-negative integer, got {seed!r}")
    return int(seed)


@dataclass(frozen=True, eq=False)
class RoadProfile:
    """Left and right track heights (m) on the grid ``x`` (m), from class, seed and track width (m), with their
    cubic splines (slope zero at the start)."""

    road_class: str
    seed: int
    track: float
    x: np.ndarray
    left: np.ndarray
    right: np.ndarray
    splines: dict[str, CubicSpline] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        from scipy.interpolate import CubicSpline

        splines = {side: CubicSpline(self.x, h, bc_type=((1, 0.0), "not-a-knot"))
                   for side, h in (("left", self.left), ("right", self.right))}  # fmt: skip
        object.__setattr__(self, "splines", splines)

    @property
    def length(self) -> float:
        """Length of the profile (m)."""
        return float(self.x[-1])

    @classmethod
    def generate(cls, road_class: str, seed: int, length: float, track: float) -> RoadProfile:
        """A profile of at least ``length`` metres; the same arguments give the same profile bit for bit."""
        gd0, seed = class_psd(road_class), check_seed(seed)
        if not (np.isfinite(length) and length > TAPER):
            raise RoadError(f"road length must exceed the {TAPER:g} m fade-in, got {length!r} m")
        if not (np.isfinite(track) and track > 0):
            raise RoadError(f"track width must be positive, got {track!r} m")
        n_points = int(2 ** np.ceil(np.log2(length / DX + 1)))
        n = np.fft.rfftfreq(n_points, DX)
        dn = n[1]
        band = (n >= BAND[0]) & (n <= BAND[1])
        amplitude = np.zeros_like(n)
        amplitude[band] = np.sqrt(2.0 * gd0 * (n[band] / N0) ** -WAVINESS * dn)
        rng = np.random.default_rng(seed)
        phase_left, phase_own = rng.uniform(0.0, 2.0 * np.pi, (2, n.size))
        left_c = amplitude * np.exp(1j * phase_left)
        gamma = coherence(n, track)
        right_c = gamma * left_c + np.sqrt(1.0 - gamma**2) * amplitude * np.exp(1j * phase_own)
        x = np.arange(n_points) * DX
        fade = np.where(x < TAPER, 0.5 * (1.0 - np.cos(np.pi * np.minimum(x, TAPER) / TAPER)), 1.0)
        scale = n_points / 2.0  # irfft: a cosine of amplitude A has the coefficient A * N / 2
        left = np.fft.irfft(left_c * scale, n_points) * fade
        right = np.fft.irfft(right_c * scale, n_points) * fade
        return cls(road_class.upper(), seed, float(track), x, left, right)

    def height(self, side: str, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Height (m) and slope (-) of track ``side`` at distance ``s`` (m) from the start; flat before it."""
        s = np.asarray(s, float)
        if np.any(s > self.length):
            raise RoadError(f"the road profile is {self.length:.1f} m long; {float(np.max(s)):.1f} m asked")
        spline, on = self.splines[side], s >= 0.0
        return np.where(on, spline(s), 0.0), np.where(on, spline(s, 1), 0.0)


def wheel_road(profile: RoadProfile, wheels: Mapping[str, tuple[float, str]], speed: float) -> RoadInputs:
    """``road_<w>`` (m) and ``road_rate_<w>`` (m/s) under each wheel at ``speed`` (m/s): ``wheels`` maps a
    wheel suffix to its longitudinal position (m) and track ("left"/"right"); the foremost wheel reaches the
    profile's start at t = 0, each other one (x_front - x_w) / speed later. Evaluated here in numpy; the same
    roads as data (each track's spline) for the reduced models' compiled pass."""
    if not (np.isfinite(speed) and speed > 0):
        raise RoadError(f"speed must be positive, got {speed!r} m/s")
    x_front = max(x for x, _ in wheels.values())

    def inputs(t: np.ndarray) -> dict[str, np.ndarray]:
        t = np.asarray(t, dtype=float)
        out: dict[str, np.ndarray] = {}
        for w, (x, side) in wheels.items():
            height, slope = profile.height(side, speed * t - (x_front - x))
            out[f"road_{w}"] = height
            out[f"road_rate_{w}"] = speed * slope
        return out

    spline = profile.splines
    tracks = {f"road_rate_{w}": Track.cubic(spline[side].x, spline[side].c, speed, x_front - x)
              for w, (x, side) in wheels.items()}  # fmt: skip
    return RoadInputs(inputs, tracks)
