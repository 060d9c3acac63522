"""The loader's planar lift and Z-bar tilt linkage solved kinematically: circle intersections in closed form.

Points are (x, z) in the front frame (m), taken from the MJCF's pin sites at qpos0. The lift length fixes the
boom (triangle boom pivot - lift base - boom lift pin); in boom coordinates the tilt length fixes the bell crank
(triangle tilt base - crank pivot - crank tilt pin), the crank fixes its lower pin, and the four-bar crank pivot
- crank link pin - link/bucket pin - bucket pin fixes the bucket. Every triangle keeps the assembly branch of
qpos0. Angles are counter-clockwise in the x-z plane (boom raise and bucket roll-back positive).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

Point = tuple[float, float]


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

    SITES = ("boom_pivot", "lift_cyl_base", "boom_lift_pin", "bucket_pin", "crank_pivot", "tilt_cyl_base",
             "crank_tilt_pin", "crank_link_pin", "link_bucket_pin", "link_bucket_pin_b", "bucket_lip", "payload")  # fmt: skip

    @classmethod
    def from_sites(cls, position: Callable[[str], np.ndarray]) -> Linkage:
        """Build from ``position(site)``: a site's (x, y, z) in the front frame (m)."""
        return cls(**{n: (float(position(n)[0]), float(position(n)[2])) for n in cls.SITES})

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

    def solve(self, lift_length: np.ndarray, tilt_length: np.ndarray) -> dict[str, np.ndarray]:
        """Boom and bucket for cylinder lengths (m, arrays alike).

        Returns ``boom`` and ``bucket`` rotations from qpos0 (rad), ``boom_angle`` (pivot -> bucket pin above
        horizontal) and ``bucket_angle`` (bucket pin -> lip relative to the boom) in rad, and the payload centre
        ``load_x``, ``load_z`` (m, front frame). A length the linkage cannot reach gives NaN.
        """
        o, q = self.p("boom_pivot"), self.p("bucket_pin")
        boom = _swing(o, self.p("lift_cyl_base"), self.p("boom_lift_pin"), np.asarray(lift_length, float))
        c = self.p("crank_pivot")
        crank = _swing(c, self.p("tilt_cyl_base"), self.p("crank_tilt_pin"), np.asarray(tilt_length, float))
        e = c[:, None] + _rotate(self.p("crank_link_pin") - c, crank)  # boom coordinates at qpos0
        fb0 = self.p("link_bucket_pin_b")
        link = np.linalg.norm(self.p("link_bucket_pin") - self.p("crank_link_pin"))
        bucket = _swing(q, e, fb0, link, reference=self.p("crank_link_pin"))
        load = q[:, None] + _rotate(self.p("payload") - q, bucket)
        load = o[:, None] + _rotate(load - o[:, None], boom)
        boom_angle = _angle(q - o) + boom
        bucket_angle = _angle(self.p("bucket_lip") - q) - _angle(q - o) + bucket
        return {
            "boom": boom,
            "bucket": bucket,
            "boom_angle": boom_angle,
            "bucket_angle": np.angle(np.exp(1j * bucket_angle)),
            "load_x": load[0],
            "load_z": load[1],
        }


def _angle(v: np.ndarray) -> np.ndarray:
    return np.arctan2(v[1], v[0])


def _rotate(v: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotate 2-vector(s) ``v`` by ``angle`` (counter-clockwise); returns shape (2, n)."""
    v = np.asarray(v, float).reshape(2, -1)
    c, s = np.cos(angle), np.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1]])


def _swing(
    pivot: np.ndarray,
    base: np.ndarray,
    pin: np.ndarray,
    length: np.ndarray | float,
    reference: np.ndarray | None = None,
) -> np.ndarray:
    """Rotation (rad) about ``pivot`` that puts ``pin`` (qpos0) at ``length`` from ``base``.

    ``base`` may be an array of points (2, n). The assembly branch is that of qpos0, where ``base`` was at
    ``reference`` (default: ``base`` itself).
    """
    base = np.asarray(base, float).reshape(2, -1) if np.ndim(base) > 1 else np.asarray(base, float)[:, None]
    ref = base[:, 0] if reference is None else reference
    arm0 = pin - pivot
    r = np.linalg.norm(arm0)
    to_base = base - pivot[:, None]
    dist = np.hypot(to_base[0], to_base[1])
    with np.errstate(invalid="ignore"):
        gamma = np.arccos((r**2 + dist**2 - np.asarray(length) ** 2) / (2 * r * dist))
    ref_vec = ref - pivot
    side = np.sign(ref_vec[0] * arm0[1] - ref_vec[1] * arm0[0])  # which side of pivot->base the pin is
    arm = _angle(to_base) + side * gamma
    rot = arm - _angle(arm0)
    return np.angle(np.exp(1j * rot))
