"""The truck's scenario options (seed 002): speed, controller, rig form, the road (the half-sine bump or an ISO 8608
random road) and the comfort tolerance, and its sweeps."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from bondbench.mjcf.names import WHEELS
from bondbench.mjcf.truck.control import MODES
from bondbench.reduced.vehicle import RoadInputs, Track

from ..comfort import ComfortError, check_duration, weighting
from ..roads import CLASSES, RoadProfile, wheel_road
from ..scenarios import TableReader, is_number

RIGS = ("vertical", "drive")  # road under each tyre | tyre contact over a bump geometry
SAMPLE_RATE = 500.0  # Hz: divides both truck timesteps (1/3 ms and 0.5 ms); scenarios' default
KEYS = frozenset({"speed_kmh", "control", "rig", "bump_height", "bump_length", "road_class", "road_seed",
                  "comfort_aw"})  # fmt: skip
LOWEST_WEIGHTING = "Wk"  # the comfort weightings (Wk, Wd, We) share the lowest band limit, 0.4 Hz
ROAD_MARGIN = 10.0  # m of profile beyond the front wheel's travel


@dataclass(frozen=True)
class TruckOptions:
    """Speed (km/h), control mode (mjcf/truck/control.py MODES), rig form, bump height and length (m); an ISO 8608
    ``road_class`` (A-H, None: the bump) with its ``road_seed``; ``comfort_aw``: the largest relative difference
    of the comfort values between the models (None: comfort not checked)."""

    speed_kmh: float
    control: str = "passive"
    rig: str = "vertical"
    bump_height: float = 0.03
    bump_length: float = 1.0
    road_class: str | None = None
    road_seed: int = 1
    comfort_aw: float | None = None

    @property
    def speed(self) -> float:
        """Truck speed (m/s)."""
        return self.speed_kmh / 3.6

    def road(
        self, wheel_x: dict[str, float], wheel_y: dict[str, float] | None = None, duration: float = 0.0
    ) -> RoadInputs:
        """Road displacement and rate under each tyre: the ISO 8608 road of ``road_class`` (which needs each
        wheel's lateral position ``wheel_y`` (m) and the run's ``duration`` (s)), else the bump below.

        ``wheel_x`` is each wheel's longitudinal position (m) from the MJCF; the bump reaches the front
        wheels at t = 0 and wheel w at t0_w = (x_front - x_w) / V (the rear ones at A/V). Evaluated in numpy;
        the same road as data (a half-sine track a wheel) for the reduced model's compiled pass.
        """
        if self.road_class is not None:
            if wheel_y is None:
                raise ValueError("a random road needs each wheel's lateral position (wheel_y)")
            wheels = {w: (wheel_x[w], "left" if wheel_y[w] > 0 else "right") for w in WHEELS}
            track = max(wheel_y.values()) - min(wheel_y.values())
            length = self.speed * duration + ROAD_MARGIN
            return wheel_road(random_road(self.road_class, self.road_seed, length, track), wheels, self.speed)
        height, length, speed = self.bump_height, self.bump_length, self.speed
        x_front = max(wheel_x.values())
        delays = {w: (x_front - wheel_x[w]) / speed for w in WHEELS}

        def inputs(t: np.ndarray) -> dict[str, np.ndarray]:
            t = np.asarray(t, dtype=float)
            out: dict[str, np.ndarray] = {}
            for w in WHEELS:
                phase = np.pi * speed * (t - delays[w]) / length
                on = (phase >= 0.0) & (phase <= np.pi)
                road, rate = np.zeros(phase.shape), np.zeros(phase.shape)
                road[on] = height * np.sin(phase[on])  # only where the tyre is on the bump (a short part of a run)
                rate[on] = height * np.pi * speed / length * np.cos(phase[on])
                out[f"road_{w}"], out[f"road_rate_{w}"] = road, rate
            return out

        return RoadInputs(inputs, {f"road_rate_{w}": Track.half_sine(height, length, speed, delays[w]) for w in WHEELS})


@cache
def random_road(road_class: str, seed: int, length: float, track: float) -> RoadProfile:
    """One profile per (class, seed, length, track): both models and the log receive the same object."""
    return RoadProfile.generate(road_class, seed, length, track)


def parse(reader: TableReader, table: dict, after: int) -> TruckOptions:
    """The truck keys of a scenario table, checked (file, key and line in every error)."""
    road_class, seed = table.get("road_class"), table.get("road_seed", 1)
    if road_class is not None and (not isinstance(road_class, str) or road_class not in CLASSES):
        raise reader.fail("road_class", f"unknown ISO 8608 road class {road_class!r} (classes: "
                          f"{', '.join(CLASSES)})", after)  # fmt: skip
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise reader.fail("road_seed", f"must be a non-negative integer, got {seed!r}", after)
    comfort_aw = reader.number(table, "comfort_aw", after, 0.0) if "comfort_aw" in table else None
    rig = reader.choice(table, "rig", after, RIGS, "vertical")
    if road_class is not None and rig != "vertical":
        raise reader.fail("road_class", 'random roads run on the vertical rig only (rig = "vertical")', after)
    if (road_class is not None or comfort_aw is not None) and is_number(table.get("duration")):
        try:
            check_duration(table["duration"], weighting(LOWEST_WEIGHTING))
        except ComfortError as err:
            raise reader.fail("duration", str(err), after) from None
    return TruckOptions(
        speed_kmh=reader.number(table, "speed_kmh", after, 0.0),
        control=reader.choice(table, "control", after, tuple(MODES), "passive"),
        rig=rig,
        bump_height=reader.number(table, "bump_height", after, 0.0, 0.03),
        bump_length=reader.number(table, "bump_length", after, 0.0, 1.0),
        road_class=road_class,
        road_seed=seed,
        comfort_aw=comfort_aw,
    )


def expand_sweep(reader: TableReader, table: dict, after: int) -> list[dict]:
    """A truck ``[[sweep]]``: one scenario table per (speed, control), named ``<name>_<speed>kmh_<control>``."""
    speeds = table.get("speeds_kmh")
    controls = table.get("controls", ["passive"])
    if not isinstance(speeds, list) or not speeds or not all(is_number(v) for v in speeds):
        raise reader.fail("speeds_kmh", "a sweep needs a non-empty list of speeds (km/h, numbers)", after)
    if not isinstance(controls, list) or not controls:
        raise reader.fail("controls", "must be a non-empty list of controller names", after)
    base = {k: v for k, v in table.items() if k not in ("speeds_kmh", "controls")}
    out = []
    for speed in speeds:
        for control in controls:
            entry = dict(base, speed_kmh=speed, control=control)
            entry["name"] = f"{base.get('name', 'sweep')}_{speed:g}kmh_{control}".replace(".", "p")
            out.append(entry)
    return out
