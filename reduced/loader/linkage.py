"""The loader's planar lift and Z-bar tilt linkage solved kinematically: circle intersections in closed form.

Points are (x, z) in the front frame (m), taken from the MJCF's pin sites at qpos0. The lift length fixes the
boom (triangle boom pivot - lift base - boom lift pin); in boom coordinates the tilt length fixes the bell crank
(triangle tilt base - crank pivot - crank tilt pin), the crank fixes its lower pin, and the four-bar crank pivot
- crank link pin - link/bucket pin - bucket pin fixes the bucket. Every triangle keeps the assembly branch of
qpos0. Angles are counter-clockwise in the x-z plane (boom raise and bucket roll-back positive).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numba import njit

Point = tuple[float, float]


PIN = np.dtype([("x", np.float64), ("z", np.float64)])
"""A point (x, z) in the front frame, or the offset from one point to another (m)."""

TRIANGLE = np.dtype([(name, np.float64) for name in ("base", "base_angle", "arm", "arm_angle", "side")])
"""An arm turning about a pivot, its pin held at a length from a base, at qpos0: the base from the pivot
(distance m, angle rad), the pin from the pivot (distance m, angle rad), and the side (+-1) of pivot -> base the
pin is on (the assembly branch kept)."""

GEOMETRY = np.dtype([
    ("boom_pivot", PIN),
    ("lift", TRIANGLE),  # boom pivot - lift cylinder base - boom lift pin
    ("tilt", TRIANGLE),  # crank pivot - tilt cylinder base - crank tilt pin (boom coordinates)
    ("crank_pivot", PIN),
    ("crank_link", PIN),  # crank link pin from the crank pivot
    ("bucket_pin", PIN),
    ("bucket", TRIANGLE),  # bucket pin - crank link pin - link/bucket pin
    ("link_length", np.float64),
    ("payload", PIN),  # payload centre from the bucket pin
    ("bucket_com", PIN),  # from the bucket pin
    ("boom_com", PIN),  # from the boom pivot
    ("boom_mass", np.float64),  # kg
    ("bucket_mass", np.float64),
    ("boom_angle0", np.float64),  # boom pivot -> bucket pin above horizontal (rad)
    ("lip_angle0", np.float64),  # bucket pin -> bucket lip above horizontal
])  # fmt: skip
"""What the kernels need of the linkage, one record built by :attr:`Linkage.geometry` (front frame x-z; m, rad,
kg; a structured dtype so that the compiled kernels read it by name). The bucket triangle's base is the crank
link pin at qpos0: the kernels put it where the crank turns it, and the link holds the bucket's pin at
``link_length`` from it."""


@dataclass(frozen=True)
class Linkage:
    """Pin positions at qpos0, (x, z) in the front frame (m); names as the MJCF sites."""

    boom_pivot: Point
    lift_cyl_base: Point
    boom_lift_pin: Point
    bucket_pin: Point
    crank_pivot: Point
    tilt_cyl_base: Point
    crank_tilt_pin: Point
    crank_link_pin: Point
    link_bucket_pin: Point
    link_bucket_pin_b: Point
    bucket_lip: Point
    payload: Point
    boom_com: Point  # centre of mass of the parts carried by the boom, bucket excluded
    bucket_com: Point
    boom_mass: float  # kg
    bucket_mass: float

    SITES = ("boom_pivot", "lift_cyl_base", "boom_lift_pin", "bucket_pin", "crank_pivot", "tilt_cyl_base",
             "crank_tilt_pin", "crank_link_pin", "link_bucket_pin", "link_bucket_pin_b", "bucket_lip",
             "payload")  # fmt: skip

    @classmethod
    def from_sites(cls, position: Callable[[str], np.ndarray], masses: dict[str, tuple[float, np.ndarray]]) -> Linkage:
        """Build from ``position(site)``: a site's (x, y, z) in the front frame (m), and ``masses``: "boom" and
        "bucket" -> (mass kg, centre of mass (x, y, z) in the front frame)."""
        pins = {n: (float(position(n)[0]), float(position(n)[2])) for n in cls.SITES}
        parts = {f"{k}_com": (float(c[0]), float(c[2])) for k, (_, c) in masses.items()}
        return cls(**pins, **parts, boom_mass=masses["boom"][0], bucket_mass=masses["bucket"][0])

    def p(self, name: str) -> np.ndarray:
        return np.array(getattr(self, name))

    @property
    def lift_length0(self) -> float:
        """Lift cylinder length at qpos0, pin to pin (m)."""
        return float(np.linalg.norm(self.p("boom_lift_pin") - self.p("lift_cyl_base")))

    @property
    def tilt_length0(self) -> float:
        """Tilt cylinder length at qpos0, pin to pin (m)."""
        return float(np.linalg.norm(self.p("crank_tilt_pin") - self.p("tilt_cyl_base")))

    @cached_property
    def geometry(self) -> np.ndarray:
        """The fixed lengths, angles, branch signs, offsets and masses of the kernels: one :data:`GEOMETRY` record
        (an array of one, which a compiled kernel takes at the cost of an array)."""
        o, q, c = self.p("boom_pivot"), self.p("bucket_pin"), self.p("crank_pivot")
        e0 = self.p("crank_link_pin")

        def triangle(pivot: np.ndarray, base: str, arm_pin: str) -> tuple[float, ...]:
            v, arm = self.p(base) - pivot, self.p(arm_pin) - pivot
            return np.hypot(*v), _angle(v), np.hypot(*arm), _angle(arm), np.sign(v[0] * arm[1] - v[1] * arm[0])

        g = np.zeros(1, GEOMETRY)
        g["boom_pivot"] = tuple(o)
        g["lift"] = triangle(o, "lift_cyl_base", "boom_lift_pin")
        g["tilt"] = triangle(c, "tilt_cyl_base", "crank_tilt_pin")
        g["crank_pivot"] = tuple(c)
        g["crank_link"] = tuple(e0 - c)
        g["bucket_pin"] = tuple(q)
        g["bucket"] = triangle(q, "crank_link_pin", "link_bucket_pin_b")
        g["link_length"] = np.hypot(*(self.p("link_bucket_pin") - e0))
        g["payload"] = tuple(self.p("payload") - q)
        g["bucket_com"] = tuple(self.p("bucket_com") - q)
        g["boom_com"] = tuple(self.p("boom_com") - o)
        g["boom_mass"], g["bucket_mass"] = self.boom_mass, self.bucket_mass
        g["boom_angle0"], g["lip_angle0"] = _angle(q - o), _angle(self.p("bucket_lip") - q)
        return g

    def solve(self, lift_length: np.ndarray, tilt_length: np.ndarray) -> dict[str, np.ndarray]:
        """Boom and bucket for cylinder lengths (m, arrays alike).

        Returns ``boom`` and ``bucket`` rotations from qpos0 (rad), ``boom_angle`` (pivot -> bucket pin above
        horizontal) and ``bucket_angle`` (bucket pin -> lip relative to the boom) in rad, and the payload centre
        ``load_x``, ``load_z`` and the implement's (boom and bucket) centre of mass ``implement_x``,
        ``implement_z`` (m, front frame). A length the linkage cannot reach gives NaN.
        """
        lift, tilt = np.broadcast_arrays(np.asarray(lift_length, float), np.asarray(tilt_length, float))
        out = np.empty((len(POSE), lift.size))
        _solve(self.geometry, np.ravel(lift), np.ravel(tilt), out)
        return {name: out[k].reshape(lift.shape) for k, name in enumerate(POSE)}

    def solve_with_rates(self, lift_length: np.ndarray, tilt_length: np.ndarray) -> np.ndarray:
        """:meth:`solve` for 1-D arrays of cylinder lengths (m) as rows ``POSE`` followed by the rows ``RATES``:
        the derivatives of the load and implement points by the lift and then the tilt length (m/m, in closed form
        through the circle intersections)."""
        lift = np.ascontiguousarray(lift_length, float)
        out = np.empty((len(POSE) + len(RATES), len(lift)))
        _solve_with_rates(self.geometry, lift, np.ascontiguousarray(tilt_length, float), out)
        return out

    def holding_forces(
        self, lift_length: np.ndarray, tilt_length: np.ndarray, payload_mass: np.ndarray, gravity: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Push (N) each cylinder needs to hold the implement and ``payload_mass`` (kg) still: dV/dL of their
        potential energy, by virtual work (the heights' derivatives of :meth:`solve_with_rates`)."""
        lift, tilt, mass = (np.ravel(np.asarray(v, float)) for v in np.broadcast_arrays(lift_length, tilt_length,
                                                                                          payload_mass))  # fmt: skip
        out = np.empty((2, lift.size))
        _holding(self.geometry, lift, tilt, mass * gravity, gravity, out)
        return out[0], out[1]

    def loaded(self, lift_length: np.ndarray, tilt_length: np.ndarray, payload_mass: np.ndarray, gravity: float,
               stiffness: tuple[float, float], lift_stops: tuple[float, float],
               tilt_stops: tuple[float, float]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
        """The linkage under its loads for commanded cylinder lengths (m) and the ``payload_mass`` held (kg, each
        sample's): each cylinder shortened by its holding push (:meth:`holding_forces`) over its ``stiffness``
        (lift, tilt, N/m), not past its stops (min, max, m), then :meth:`solve_with_rates`. Returns those rows and
        the loaded lift and tilt lengths (m), each sample from its own lengths alone (a sample like the one
        before is copied)."""
        n = len(lift_length)
        out, lengths = np.empty((len(POSE) + len(RATES), n)), np.empty((2, n))
        _loaded(self.geometry, np.ascontiguousarray(lift_length, float), np.ascontiguousarray(tilt_length, float),
                np.ascontiguousarray(payload_mass, float) * gravity, gravity, *stiffness, *lift_stops, *tilt_stops,
                out, lengths)  # fmt: skip
        return out, lengths[0], lengths[1]


POSE = ("boom", "bucket", "boom_angle", "bucket_angle", "load_x", "load_z", "implement_x", "implement_z")
POINTS = ("load_x", "load_z", "implement_x", "implement_z")  # the POSE rows that move with the cylinders
RATES = tuple(f"{k}_per_{n}" for n in ("lift", "tilt") for k in POINTS)


def _angle(v: np.ndarray) -> float:
    return float(np.arctan2(v[1], v[0]))


@njit(cache=True)
def _swing(dist: float, base_angle: float, arm: float, arm_angle: float, side: float, length: float) -> float:
    """Rotation (rad) of an arm about its pivot putting its pin at ``length`` from the base (law of cosines)."""
    gamma = math.acos((arm * arm + dist * dist - length * length) / (2.0 * arm * dist))
    return base_angle + side * gamma - arm_angle


@njit(cache=True)
def _turn(t: np.void, length: float) -> float:
    """:func:`_swing` of a :data:`TRIANGLE` record ``t`` with its base where it is at qpos0."""
    return _swing(t.base, t.base_angle, t.arm, t.arm_angle, t.side, length)


@njit(cache=True)
def _bucket(g: np.void, tilt: float) -> tuple[float, float]:
    """The bucket's rotation on the boom (rad) for a tilt length (m), from the :data:`GEOMETRY` record ``g``, and its
    derivative by the tilt length (rad/m, through the crank's and the four-bar's circle intersections)."""
    crank = _turn(g.tilt, tilt)
    if tilt != tilt or crank != crank:
        return np.nan, np.nan
    c, s = math.cos(crank), math.sin(crank)
    ex = g.crank_pivot.x + c * g.crank_link.x - s * g.crank_link.z - g.bucket_pin.x  # crank link pin from bucket pin
    ez = g.crank_pivot.z + s * g.crank_link.x + c * g.crank_link.z - g.bucket_pin.z
    b = g.bucket
    bucket = _swing(math.hypot(ex, ez), math.atan2(ez, ex), b.arm, b.arm_angle, b.side, g.link_length)
    dex, dez = -s * g.crank_link.x - c * g.crank_link.z, c * g.crank_link.x - s * g.crank_link.z  # per crank rad
    d2 = ex * ex + ez * ez
    d = math.sqrt(d2)
    q = (b.arm * b.arm + d2 - g.link_length * g.link_length) / (2.0 * b.arm * d)
    dq = (d2 - b.arm * b.arm + g.link_length * g.link_length) / (2.0 * b.arm * d2)  # dq / d(distance)
    per_crank = (ex * dez - ez * dex) / d2 - b.side * dq * (ex * dex + ez * dez) / d / math.sqrt(1.0 - q * q)
    return bucket, per_crank * _arm_rate(g.tilt, tilt)


@njit(cache=True)
def _pose(g: np.void, lift: float, tilt: float):
    """Boom and bucket rotations (rad) and the load and implement points (x, z, m) for one pair of lengths, from
    the :data:`GEOMETRY` record ``g``."""
    return _points(g, lift, _turn(g.lift, lift), _bucket(g, tilt)[0])


@njit(cache=True)
def _points(g: np.void, lift: float, boom: float, bucket: float):
    """:func:`_pose` from the boom's and the bucket's rotations (rad)."""
    if lift != lift or boom != boom or bucket != bucket:
        return np.nan, np.nan, np.nan, np.nan, np.nan, np.nan
    return _turned(g, boom, bucket, math.cos(boom), math.sin(boom), math.cos(bucket), math.sin(bucket))


@njit(cache=True)
def _turned(g: np.void, boom: float, bucket: float, co: float, so: float, cb: float, sb: float):
    """:func:`_points` of finite rotations (rad) with their cosines and sines."""
    qx, qz = g.bucket_pin.x - g.boom_pivot.x, g.bucket_pin.z - g.boom_pivot.z  # bucket pin from the boom pivot
    lx, lz = qx + cb * g.payload.x - sb * g.payload.z, qz + sb * g.payload.x + cb * g.payload.z
    kx, kz = qx + cb * g.bucket_com.x - sb * g.bucket_com.z, qz + sb * g.bucket_com.x + cb * g.bucket_com.z
    mb, mk = g.boom_mass, g.bucket_mass
    ix, iz = (mb * g.boom_com.x + mk * kx) / (mb + mk), (mb * g.boom_com.z + mk * kz) / (mb + mk)
    o = g.boom_pivot
    return (
        boom,
        bucket,
        o.x + co * lx - so * lz,
        o.z + so * lx + co * lz,
        o.x + co * ix - so * iz,
        o.z + so * ix + co * iz,
    )


@njit(cache=True)
def _solve(geometry: np.ndarray, lift: np.ndarray, tilt: np.ndarray, out: np.ndarray) -> None:
    g = geometry[0]
    for i in range(lift.shape[0]):
        _fill(g, _pose(g, lift[i], tilt[i]), out, i)


@njit(cache=True)
def _fill(g: np.void, pose, out: np.ndarray, i: int) -> None:
    """Column ``i`` of the POSE rows of ``out`` from one :func:`_pose`."""
    boom, bucket, lx, lz, ix, iz = pose
    rel = g.lip_angle0 - g.boom_angle0 + bucket
    out[0, i], out[1, i], out[2, i] = boom, bucket, g.boom_angle0 + boom
    out[3, i] = (rel + math.pi) % (2.0 * math.pi) - math.pi
    out[4, i], out[5, i], out[6, i], out[7, i] = lx, lz, ix, iz


@njit(cache=True)
def _arm_rate(t: np.void, length: float) -> float:
    """d :func:`_turn` / d length (rad/m): the arm's angle against its pin's distance from the base."""
    q = (t.arm * t.arm + t.base * t.base - length * length) / (2.0 * t.arm * t.base)
    return t.side * length / (t.arm * t.base * math.sqrt(1.0 - q * q))


@njit(cache=True)
def _pose_rates(g: np.void, lift: float, tilt: float, out: np.ndarray, i: int) -> None:
    """Column ``i`` of the POSE and RATES rows of ``out`` for one pair of lengths: :func:`_fill`, then the load and
    implement points' derivatives by the lengths through the chain of circle intersections (the boom turns with
    the lift length alone, the bucket on the boom with the tilt length alone)."""
    boom, (bucket, bucket_rate) = _turn(g.lift, lift), _bucket(g, tilt)
    if lift != lift or boom != boom or bucket != bucket:
        _fill(g, _points(g, lift, boom, bucket), out, i)
        co, so = cb, sb = math.nan, math.nan
    else:  # the rotations' cosines and sines once, for the points and their rates
        co, so, cb, sb = math.cos(boom), math.sin(boom), math.cos(bucket), math.sin(bucket)
        _fill(g, _turned(g, boom, bucket, co, so, cb, sb), out, i)
    boom_rate = _arm_rate(g.lift, lift)  # rad/m
    # a point p turned by the boom about its pivot moves along perp(p - pivot) per boom rad; turned by the bucket
    # about its pin (on the boom), along the boom's turn of perp(p - pin)
    o = g.boom_pivot
    share = g.bucket_mass / (g.boom_mass + g.bucket_mass)
    for r, (px, pz, weight) in enumerate(((g.payload.x, g.payload.z, 1.0), (g.bucket_com.x, g.bucket_com.z, share))):
        lx, lz = weight * (-(sb * px + cb * pz)), weight * (cb * px - sb * pz)  # perp(R(bucket) p), boom frame
        out[8 + 2 * r, i] = -(out[5 + 2 * r, i] - o.z) * boom_rate
        out[9 + 2 * r, i] = (out[4 + 2 * r, i] - o.x) * boom_rate
        out[12 + 2 * r, i] = (co * lx - so * lz) * bucket_rate
        out[13 + 2 * r, i] = (so * lx + co * lz) * bucket_rate


@njit(cache=True)
def _solve_with_rates(geometry: np.ndarray, lift: np.ndarray, tilt: np.ndarray, out: np.ndarray) -> None:
    """POSE rows, then the derivatives of the POINTS (POSE rows 4-7) by lift and by tilt (:func:`_pose_rates`)."""
    g = geometry[0]
    for i in range(lift.shape[0]):
        _pose_rates(g, lift[i], tilt[i], out, i)


@njit(cache=True)
def _holding(
    geometry: np.ndarray, lift: np.ndarray, tilt: np.ndarray, payload: np.ndarray, gravity: float, out
) -> None:
    """Rows of ``out``: the lift and the tilt cylinder's holding push (N) for payload weights ``payload`` (N)."""
    g = geometry[0]
    rows = np.empty((16, 1))
    for i in range(lift.shape[0]):
        _pose_rates(g, lift[i], tilt[i], rows, 0)
        out[0, i], out[1, i] = _pushes(g, rows, payload[i], gravity)


@njit(cache=True)
def _pushes(g: np.void, rows: np.ndarray, payload: float, gravity: float) -> tuple[float, float]:
    """The lift and tilt holding pushes (N) from column 0 of :func:`_pose_rates`'s ``rows``: the payload's weight
    ``payload`` (N) and the implement's times their heights' derivatives by each length (virtual work)."""
    implement = (g.boom_mass + g.bucket_mass) * gravity
    return (payload * rows[9, 0] + implement * rows[11, 0], payload * rows[13, 0] + implement * rows[15, 0])


@njit(cache=True)
def _loaded(geometry, lift, tilt, payload, gravity, k_lift, k_tilt, lift_low, lift_high, tilt_low, tilt_high, out,
            lengths) -> None:  # fmt: skip
    """:meth:`Linkage.loaded`, a sample at a time (``payload``: the weight held, N)."""
    g = geometry[0]
    rows = np.empty((16, 1))
    for i in range(lift.shape[0]):
        if i > 0 and lift[i] == lift[i - 1] and tilt[i] == tilt[i - 1] and payload[i] == payload[i - 1]:
            out[:, i] = out[:, i - 1]
            lengths[:, i] = lengths[:, i - 1]
            continue
        _pose_rates(g, lift[i], tilt[i], rows, 0)
        f_lift, f_tilt = _pushes(g, rows, payload[i], gravity)
        lengths[0, i] = min(max(lift[i] - f_lift / k_lift, lift_low), lift_high)
        lengths[1, i] = min(max(tilt[i] - f_tilt / k_tilt, tilt_low), tilt_high)
        _pose_rates(g, lengths[0, i], lengths[1, i], out, i)
