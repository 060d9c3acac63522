"""The extended loader's compiled stage-input pipeline and signals (reduced/loader/pipeline.py) against the numpy
pipeline kept here as the independent reference (:class:`NumpyPipeline`: model.py's ``_stage_inputs`` and
``_signals`` with the extended variant's numpy formulas, as tests/test_truck_loop.py keeps the truck's Python loop):
the same input rows, grid values, signals and poses to 1e-12 of each one's scale, on whole runs, on bumps and on
stretches that start where a step interface's would (after the payload's release, at the articulation limit, in
lever ramps, on a bump's flank)."""

import math

import numpy as np
import pytest

from bondbench.compare.loader import runs
from bondbench.compare.registry import builtin
from bondbench.mjcf.loader.names import INPUTS
from bondbench.mjcf.names import WHEELS, evaluate_inputs
from bondbench.reduced.loader.extended import LATERAL, TURNS, ExtendedLoader
from bondbench.reduced.loader.linkage import POSE
from bondbench.reduced.loader.loads import backward, mass_properties, planar_loads
from bondbench.reduced.loader.loads import lag as _lag
from bondbench.reduced.loader.model import ReducedLoader
from bondbench.reduced.loader.operator import Kinematics, Start
from bondbench.reduced.loader.params import LoaderParams
from bondbench.reduced.loader.pipeline import tilt_height
from bondbench.reduced.loader.stepper import ReducedLoaderStepper

TIGHT = 1e-12  # relative to each array's scale: the two pipelines differ at most by their libraries' round-off


def _close(a, b, what: str) -> None:
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape, what
    scale = max(float(np.nanmax(np.abs(b))) if b.size else 0.0, 1e-300)
    np.testing.assert_allclose(a, b, rtol=0, atol=TIGHT * scale, err_msg=what)
    np.testing.assert_array_equal(np.isnan(a), np.isnan(b), err_msg=what)


# --- the numpy pipeline: the independent reference (the package's pipeline before it was compiled) -----------------


def front_ratio(p: LoaderParams, artic: np.ndarray) -> np.ndarray:
    """The front axle centre's speed over the rear one's in a steady turn at articulation ``artic`` (rad):
    (lr + lf cos alpha) / (lf + lr cos alpha), as the full model's drives take it."""
    return (p.lr + p.lf * np.cos(artic)) / (p.lf + p.lr * np.cos(artic))


def _principal(jx: np.ndarray, jxy: np.ndarray, jy: np.ndarray, home: dict[str, float]) -> dict[str, np.ndarray]:
    """The roll-pitch inertia [[jx, jxy], [jxy, jy]] (kg m^2) as the graph takes it: axes 1 and 2 turned by theta
    (tan 2 theta = 2 jxy / (jx - jy), axis 1 the one nearer roll) with inertias I1, I2, on I elements of the home
    pose's ``jx``, ``jy`` (where jxy = 0): chassis (wx, wy) = R(theta) diag(k1, k2) (core.wx, core.wy), k_i =
    sqrt(I_i home / I_i), so that the chassis sees R diag(I1, I2) R^T, the tensor."""
    with np.errstate(divide="ignore", invalid="ignore"):  # jx = jy: 45 degrees, or none without a product
        theta = np.where(jxy == 0.0, 0.0, 0.5 * np.arctan(2.0 * jxy / (jx - jy)))
    c, s = np.cos(theta), np.sin(theta)
    i1 = c * c * jx + 2.0 * s * c * jxy + s * s * jy
    i2 = s * s * jx - 2.0 * s * c * jxy + c * c * jy
    k1, k2 = np.sqrt(home["jx"] / i1), np.sqrt(home["jy"] / i2)
    return {"tilt_wx_wx": c * k1, "tilt_wx_wy": -s * k2, "tilt_wy_wx": s * k1, "tilt_wy_wy": c * k2}


class NumpyPipeline(ExtendedLoader):
    """The extended loader with the numpy stage-input pipeline and signals (model.py's ``_stage_inputs`` and
    ``_signals`` with these hooks): the formulas the compiled kernels took, kept here as their reference. The bump
    passes (:meth:`ExtendedLoader._bump_passes`) and the effective roads are the package's own (bump-only)."""

    _stage_rows = ReducedLoader._stage_rows
    _signals_at = ReducedLoader._signals_at

    def _mass_properties(self, p: LoaderParams, artic: np.ndarray, link: np.ndarray, held: np.ndarray) -> dict:
        """On the grid: total ``mass`` (kg), centre of mass ``com`` (n, 3; m from the home centre of mass,
        rear-frame axes), ``jx`` (about the centre of mass, less the axle's), ``jy``, ``jz`` and the product ``jxy``
        (the tensor's xy element, kg m^2), the points ``implement`` and ``payload`` (n, 3), the payload's mass held
        (kg), ``rows``: those of :func:`.loads.mass_properties` (per rigid part, rear group, front group, implement
        and payload: its centre and own yaw inertia), and ``masses``: the parts' masses (parts, n, kg)."""
        mm, n = self.mass_model, len(artic)
        front = np.array(p.front_origin)
        points = np.empty((4, 3, n))
        for j, centre in enumerate((mm.rear.com, mm.front.com)):
            points[j] = np.asarray(centre)[:, None]
        for j, (kx, kz) in ((2, ("implement_x", "implement_z")), (3, ("load_x", "load_z"))):
            points[j, 0], points[j, 1], points[j, 2] = (
                front[0] + link[POSE.index(kx)],
                front[1],
                front[2] + link[POSE.index(kz)],
            )
        m_p = p.payload_mass * held.astype(float)
        masses = np.empty((4, n))
        masses[0], masses[1], masses[2], masses[3] = (
            mm.rear.mass,
            mm.front.mass,
            p.linkage.boom_mass + p.linkage.bucket_mass,
            m_p,
        )
        rows = np.empty((8 + 4 * 4, n))
        mass_properties(np.ascontiguousarray(artic, float), points, TURNS, masses, self._inertias, mm.pin[0], mm.pin[1],
                        p.axle.inertia, rows)  # fmt: skip
        return {
            "mass": rows[0],
            "com": rows[1:4].T,
            "jx": rows[4],
            "jy": rows[5],
            "jz": rows[6],
            "jxy": rows[7],
            "implement": rows[16:19].T,
            "payload": rows[20:23].T,
            "m_p": m_p,
            "rows": rows,
            "masses": masses,
        }

    def _home_inputs(self) -> dict[str, float]:
        lk = self.params.linkage
        zero = np.zeros(1)
        cmd = Kinematics(zero, np.array([lk.lift_length0]), np.array([lk.tilt_length0]), np.ones(1, bool))
        link, _, _ = self._linkage(cmd.lift_length, cmd.tilt_length, cmd.held)
        grid: dict = {"artic_rate": zero}
        values = self._extended_inputs(cmd, link, zero, {w: zero for w in WHEELS}, 1.0, grid)
        self._com_home = grid["com"][0].copy()  # the centre of mass at equilibrium, payload held as loaded
        return {k: float(v[0]) for k, v in values.items()}

    def _travel_speed(self, commanded: np.ndarray, cmd: Kinematics, h: float, grid: dict) -> np.ndarray:
        """The path's speed V (m/s, the rear axle's centre) as the velocity-servo drives give it. Each axle's drive
        line is a damper c_a at its contacts (:func:`drive_damping`) pulling the axle's speed along its heading to
        the command, and its wheels' spin damping a damper b_a pulling it to rest (:func:`wheel_spin`): the rear
        axle's command is ``commanded`` V_c, the front one's V_c f(alpha_r) (the full model's drive law, f the
        front axle's speed ratio of :func:`front_ratio`, alpha_r the steering request). On the path the front axle
        runs at V f(alpha) - e, e = lr lf sin(alpha) alpha' / (lr cos(alpha) + lf) (articulating slows it), so the
        machine's mass M (payload while held) and its wheels' spin inertia J (as a mass at the contacts) follow
        (M + J) dV/dt = c_r V_c - (c_r + b_r) V + f (c_f V_c f(alpha_r) - (c_f + b_f) (V f - e)) (+ the bump
        flanks' force): a lag of (M + J) / (c_r + b_r + (c_f + b_f) f^2), 0.31 s loaded in the built-in MJCF. What
        each axle's dampers then still pull, its speed on the path less c_a / (c_a + b_a) of its command, enters its
        fore-aft restraint (``drive_slip_<axle>``), so the drives' forces act at the ground, axle by axle."""
        p, mm = self.params, self.mass_model
        cr, cf = (mm.drive_damping[a] for a in ("rear", "front"))
        br, bf = (mm.spin[a][1] for a in ("rear", "front"))
        grid["artic_rate"] = rate = self._artic_rate(cmd, grid)
        request = cmd.artic + p.drives.steer_lag * rate if cmd.request is None else cmd.request
        ratio, ratio_cmd = front_ratio(p, cmd.artic), front_ratio(p, request)
        slow = p.lr * p.lf * np.sin(cmd.artic) * rate / (p.lr * np.cos(cmd.artic) + p.lf)
        commanded = np.ascontiguousarray(commanded, float)
        c = cr + br + (cf + bf) * ratio**2
        # a step interface's stretch starts where the last one's values were: the speed (each pass's, on bumps),
        # and each pass's path and road (grid["passes"] keeps them)
        start = grid.get("start") or {}
        if not np.all(c > 0):
            speed = commanded
        else:
            target = (cr * commanded + ratio * (cf * commanded * ratio_cmd + (cf + bf) * slow)) / c
            tau = (self._home["mass"] - p.payload_mass * (~cmd.held) + sum(j for j, _ in mm.spin.values())) / c
            speed = _lag(target, tau, h, start.get("first_speed", start.get("speed", math.nan)))
            grid["speed_rate"] = (target - speed) / tau
            if len(self.profiles.x):  # on bumps: the package's own passes (bump-only, not a copy)
                speed, grid["speed_rate"] = self._bump_passes(target, tau, c, speed, cmd.artic, grid["turning"], h,
                                                              start, grid)  # fmt: skip
        grid["axle_speed"] = {"rear": speed, "front": speed * ratio - slow}
        share = {a: mm.drive_damping[a] / (mm.drive_damping[a] + mm.spin[a][1]) for a in LATERAL}
        grid["drive_slip"] = {axle: grid["axle_speed"][axle] - commanded * scale * share[axle]
                              for axle, scale in (("rear", 1.0), ("front", ratio_cmd))}  # fmt: skip
        return speed

    def _artic_rate(self, cmd: Kinematics, grid: dict) -> np.ndarray:
        """The articulation's rate (rad/s) on the grid: the steering drive's first-order lag tau pulls it toward the
        request at (request - alpha) / tau (each stage's rate from that stage alone); the path's causal difference
        (``grid["turning"]``) where there is no lag or no request."""
        tau = self.params.drives.steer_lag
        if cmd.request is not None and tau > 0:
            return (cmd.request - cmd.artic) / tau
        return grid["turning"]

    def _grid_inputs(self, cmd, link, track, speed, rate, h, grid) -> dict[str, np.ndarray]:
        return self._extended_inputs(cmd, link, speed, rate, h, grid)

    def _extended_inputs(self, cmd, link, speed, rate, h, grid) -> dict[str, np.ndarray]:
        """The extended graph's inputs on the grid (step ``h`` s); keeps the smooth centre-of-mass path in
        ``grid["com"]``."""
        p, home = self.params, self._home
        props = self._mass_properties(p, cmd.artic, link, cmd.held)
        mass, com = props["mass"], props["com"]
        # the smooth path of the centre of mass in the frame: the payload's release moves it at once, but moves
        # nothing physically, so its jump is taken out of every rate and every position shift
        smooth = com.copy()
        if np.any(~cmd.held):
            jump = (grid.get("start") or {}).get("release_jump")  # a step interface's stretch after the release
            if jump is None:
                at = slice(k := int(np.argmax(~cmd.held)), k + 1)  # the release's sample, the payload still in
                jump = (self._mass_properties(p, cmd.artic[at], link[:, at], np.ones(1, bool))["com"] - com[at])[0]
            grid["release_jump"] = jump
            smooth = np.where(cmd.held[:, None], com, com + jump)
        grid["com"], grid["jump"] = smooth, com - smooth
        drift = np.empty(len(smooth))  # the centre of mass's vertical rate in the frame (m/s)
        backward(np.ascontiguousarray(smooth[:, 2]), h, drift)
        out = {"scale_mass": np.sqrt(home["mass"] / mass), "scale_jz": np.sqrt(home["jz"] / props["jz"]),
               "weight": mass * p.gravity, **_principal(props["jx"], props["jxy"], props["jy"], home)}  # fmt: skip
        zero = np.zeros(len(speed))
        for axle in LATERAL:
            out[f"drive_slip_{axle}"] = grid.get("drive_slip", {}).get(axle, zero)
            out[f"axle_speed_{axle}"] = grid.get("axle_speed", {}).get(axle, speed)
        c, s = np.cos(cmd.artic), np.sin(cmd.artic)
        px, py = self.mass_model.pin
        for w, (ax, ay) in p.anchors.items():
            if w[0] == "f":  # turned about the hinge
                ax, ay = px + c * (ax - px) - s * (ay - py), py + s * (ax - px) + c * (ay - py)
            out[f"lever_x_{w}"], out[f"lever_y_{w}"] = ax - com[:, 0], ay - com[:, 1]
            out[f"road_rate_{w}"] = rate[w] + drift
        height = p.com[2] + com[:, 2]  # the centre of mass above the ground (m)
        # the lateral restraints' levers: the front axle's ground point (x, y from the centre of mass, height
        # below it) along the front axle; the rear axle's centre and the pivot's height (the ground point then
        # follows the oscillating axle, TF in the graph)
        gx = 0.5 * (out["lever_x_fl"] + out["lever_x_fr"])
        gy = 0.5 * (out["lever_y_fl"] + out["lever_y_fr"])
        rx, ry = (0.5 * (out[f"lever_{k}_rl"] + out[f"lever_{k}_rr"]) for k in "xy")
        out["roll_drop_front"] = height - p.tyre_radius["fl"]  # over the front treads' centres (flat ground)
        out["roll_drop_rear"] = height - p.rear_frame_origin[2]  # over the axle pivot
        out.update(lat_front_u=-s, lat_front_s=c, lat_front_wx=c * height, lat_front_wy=s * height,
                   lat_front_wz=s * gy + c * gx, lat_rear_wx=height - p.rear_frame_origin[2], lat_rear_wz=rx,
                   long_front_u=c, long_front_s=s, long_front_wx=s * height, long_front_wy=-c * height,
                   long_front_wz=s * gx - c * gy, long_rear_wy=-height, long_rear_wz=-ry)  # fmt: skip
        # d'Alembert: the planar accelerations of the parts in the path's motion (fore-aft on the surge, lateral on
        # the sway, their moments about the CoM), the implement's and payload's accelerations in the frame as
        # moments about the CoM
        force, roll, pitch, yaw_moment = self._planar_loads(props, cmd, grid, speed, h)
        out["surge_force"], out["sway_force"] = force[0], force[1]
        # on each axle's treads, between its fore-aft tyre springs and the ground: what spinning the wheels up
        # takes from the traction; on bumps, the flanks' inputs, and a wheel rolls along its road's surface: on a
        # slope s it spins sqrt(1 + s^2) faster for the same speed along the heading, and the axle's drive (through
        # its open differential: the wheels' mean) sees that
        bumps = bool(len(self.profiles.x))
        if bumps:
            out.update(self._flank_inputs(rate, out, c, s, grid.get("height", {}), h))
        accel = np.empty(len(speed))
        for axle in LATERAL:
            rolling = out[f"axle_speed_{axle}"]
            if bumps:
                wheels = [w for w in WHEELS if w[0] == axle[0]]
                rolling = rolling * sum(np.sqrt(1.0 + out[f"slope_{w}"] ** 2) for w in wheels) / len(wheels)
                out[f"drive_slip_{axle}"] = out[f"drive_slip_{axle}"] + rolling - out[f"axle_speed_{axle}"]
            backward(np.ascontiguousarray(rolling, float), h, accel)
            out[f"tread_force_{axle}"] = -self.mass_model.spin[axle][0] * accel
        accel = self._implement_accelerations(cmd, link, h)
        for name, mk in (("implement", p.linkage.boom_mass + p.linkage.bucket_mass), ("payload", props["m_p"])):
            ax, az = accel[name]
            d = props[name] - com
            fx, fy, fz = -mk * c * ax, -mk * s * ax, -mk * az
            out["surge_force"], out["sway_force"] = out["surge_force"] + fx, out["sway_force"] + fy
            roll = roll + d[:, 1] * fz - d[:, 2] * fy
            pitch = pitch + d[:, 2] * fx - d[:, 0] * fz
            yaw_moment = yaw_moment + d[:, 0] * fy - d[:, 1] * fx
        out["roll_moment"], out["pitch_moment"], out["yaw_moment"] = roll, pitch, yaw_moment
        return out

    def _flank_inputs(self, rate: dict, out: dict, c: np.ndarray, s: np.ndarray, heights: dict, h: float) -> dict:
        """The bump flanks' inputs on the grid (step ``h`` s) for :func:`build_extended_graph`: each wheel's road
        slope along its axle's heading, ``slope_<w>`` = its effective road's rate ``rate[w]`` (m/s) over the axle's
        speed along the path (``out["axle_speed_<axle>"]``; zero below 0.05 m/s, where the rate tells no slope),
        its rate along the heading ``curve_<w>`` (1/m: its causal rate over the axle's speed), and the levers
        ``fore_<w>_<axis>`` of the chassis' pitch (and, on the front axle turned by alpha, c = cos alpha,
        s = sin alpha, roll) rates at the tread sphere's centre, its radius plus the road's height ``heights[w]``
        (m) above the axle's ground point."""
        p, result, bend = self.params, {}, np.empty(len(c))
        for w in WHEELS:
            axle = next(a for a in LATERAL if a[0] == w[0])
            speed = out[f"axle_speed_{axle}"]
            moving = np.abs(speed) > 0.05
            slope = np.divide(rate[w], speed, out=np.zeros(len(c)), where=moving)
            backward(slope, h, bend)
            result[f"slope_{w}"] = slope
            result[f"curve_{w}"] = np.divide(bend, speed, out=np.zeros(len(c)), where=moving)
            above = p.tyre_radius[w] + heights.get(w, 0.0)
            if axle == "front":
                result[f"fore_{w}_wy"], result[f"fore_{w}_wx"] = c * above, -s * above
            else:
                result[f"fore_{w}_wy"] = above + 0.0 * c
        return result

    def _planar_loads(self, props: dict, cmd: Kinematics, grid: dict, speed: np.ndarray, h: float):
        """The d'Alembert loads of the path's planar motion on the grid (step ``h`` s): the rear axle's centre O
        moving at ``speed`` (m/s) along the rear frame's heading psi, the front half turned by ``cmd.artic`` (rad,
        at ``grid["artic_rate"]`` rad/s) about the hinge. A rear-half point at r from O accelerates by a_O + psi''
        z x r - psi'^2 r, a front-half one at pin + d by a_O + psi'' z x pin - psi'^2 pin + (psi'' + alpha'') z x d
        - (psi' + alpha')^2 d (rear-frame axes, a_O = (V', V psi')), V' the drive line's lag's rate
        (``grid["speed_rate"]``, a causal difference without it), alpha'' the steering drive's
        (:meth:`_artic_accel`) and psi'' the derivative of the path's yaw rate through them. Returns the force (x,
        y, N) at the centre of mass and the roll, pitch and yaw moments (N m) about it of -m a of every part (and of
        each part's own yaw inertia), :func:`.loads.planar_loads`."""
        n, p = len(speed), self.params
        artic, artic_rate = cmd.artic, np.ascontiguousarray(grid["artic_rate"], float)
        speed = np.ascontiguousarray(speed, float)
        along = grid.get("speed_rate")
        if along is None:
            along = np.empty(n)
            backward(speed, h, along)
        along = np.ascontiguousarray(along, float)
        artic_accel = self._artic_accel(cmd, artic_rate, grid, h)
        # the path's yaw rate psi' = N / D as the path takes it (:mod:`.steering`), N = V sin(alpha) - lf alpha',
        # D = lr cos(alpha) + lf, and its derivative (N' - psi' D') / D from the rates above
        sin, cos = np.sin(artic), np.cos(artic)
        across = p.lr * cos + p.lf
        turn = (speed * sin - p.lf * artic_rate) / across
        turn_rate = (
            along * sin + speed * cos * artic_rate - p.lf * artic_accel + turn * p.lr * sin * artic_rate
        ) / across
        origin = np.array(p.rear_frame_origin[:2]) - np.array(p.com[:2])  # O from the home centre of mass (m)
        out = np.empty((5, n))
        planar_loads(props["rows"], TURNS, props["masses"], artic_rate, turn, turn_rate,
                     artic_accel, speed, along, origin[0], origin[1], *self.mass_model.pin, out)  # fmt: skip
        return out[:2], out[2], out[3], out[4]

    def _artic_accel(self, cmd: Kinematics, artic_rate: np.ndarray, grid: dict, h: float) -> np.ndarray:
        """The articulation's acceleration (rad/s^2) on the grid (step ``h`` s): the steering drive's lag tau pulls
        its rate alpha' = (r - alpha) / tau toward the request's, alpha'' = (r' - alpha') / tau, r' the request's
        rate-limited slope into each stage (from the last stretch's request before the first, the start's, or
        the run's start at rest); a causal difference of ``artic_rate`` where there is no lag or no request."""
        tau = self.params.drives.steer_lag
        if cmd.request is None or not tau > 0:
            accel = np.empty(len(artic_rate))
            backward(artic_rate, h, accel)
            return accel
        start = (grid.get("start") or {}).get("kinematics", Start())
        slope = np.diff(cmd.request, prepend=start.request) / h
        return (slope - artic_rate) / tau

    def _implement_accelerations(self, cmd, link, h) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Accelerations (x, z, m/s^2, front frame) of the implement's and payload's points from the cylinder
        accelerations through the linkage's derivatives (velocity-squared terms neglected, as seed 000's loads)."""
        n = len(cmd.artic)
        rate, a_lift, a_tilt = np.empty(n), np.empty(n), np.empty(n)
        backward(np.ascontiguousarray(cmd.lift_length, float), h, rate)
        backward(rate, h, a_lift)
        backward(np.ascontiguousarray(cmd.tilt_length, float), h, rate)
        backward(rate, h, a_tilt)
        base = len(POSE)
        out = {}
        for name, r in (("payload", base), ("implement", base + 2)):
            out[name] = (link[r] * a_lift + link[r + 4] * a_tilt, link[r + 1] * a_lift + link[r + 5] * a_tilt)
        return out

    def _com_shift(self, grid: dict, n: int) -> tuple[np.ndarray, ...]:
        """The smooth centre-of-mass path's shift from equilibrium (x, y, z, m, rear-frame axes) on the grid, then
        the release's jump of the centre of mass (x, y, m) that the smooth path leaves out."""
        com, jump = grid["com"] - self._com_home, grid["jump"]
        return com[:, 0], com[:, 1], com[:, 2], jump[:, 0], jump[:, 1]

    def _rear_frame(self, x: np.ndarray, artic: np.ndarray, point: tuple[float, float], shift: tuple, hubs: dict):
        """The rear frame's pose from the wheel centres' heights ``hubs`` (m from equilibrium), not from the chassis
        states (whose integrals are no pose once the lever arms move: d/dt (y wx) is not y d/dt wx): the vertical
        displacement from equilibrium (m) of its ``point`` ((x, y) from the centre of mass at alpha = 0, at the
        axle pivot's height) and its absolute roll and pitch (rad). See :meth:`_hub_pose`."""
        p, (z0, roll, pitch, _) = self.params, self._hub_pose(artic, hubs)
        local = np.array([point[0] + p.com[0] - p.rear_frame_origin[0], point[1] + p.com[1] - p.rear_frame_origin[1]])
        rest = self._hub_rest
        rise = z0 + tilt_height(roll, pitch, (*local, 0.0)) - rest[0] - tilt_height(*rest[1:3], (*local, 0.0))
        return rise, roll, pitch

    def _chassis_signals(self, x: np.ndarray, artic: np.ndarray, shift: tuple, hubs: dict) -> dict[str, np.ndarray]:
        """Rear-frame heave (its centre of mass), roll and pitch, and the axle's roll, from equilibrium, all from
        the wheel centres' heights (:meth:`_hub_pose`)."""
        z0, roll, pitch, axle = self._hub_pose(artic, hubs)
        r0, rest = self._hub_rest, self.mass_model.rear_frame_com
        heave = z0 + tilt_height(roll, pitch, rest) - r0[0] - tilt_height(r0[1], r0[2], rest)
        return {"heave": heave, "roll": roll - r0[1], "pitch": pitch - r0[2], "axle_roll": axle - r0[3]}

    def _hub_pose(self, artic: np.ndarray, hubs: dict) -> tuple[np.ndarray, ...]:
        """The rear frame's pose from the four wheel centres' heights, as the full model's joints make it: the rear
        frame Ry(pitch) Rx(roll) (yaw aside) stands on the rear axle's pivot (its origin) and, through the vertical
        articulation hinge, on the front axle (the front wheel centres turned by alpha about the pin); the rear
        wheel centres sit on the axle, rolled by the axle angle about the frame's x axis through the pivot. Returns
        the pivot's height (m, above the ground datum), roll, pitch and axle roll (rad), absolute; ``hubs``: each
        wheel centre's height from equilibrium (m), on the ground R - compression at equilibrium. Three fixed-point
        passes (the wheel centres' heights from the pivot, zero in the built-in MJCF, enter through cos terms)."""
        return self._solve_hub_pose(artic, hubs)


def numpy_twin(model: ExtendedLoader) -> NumpyPipeline:
    """The reference of ``model``: the same MJCF, bumps and mass model on the numpy pipeline."""
    return NumpyPipeline(model.params, model.bumps, model.mass_model)


@pytest.fixture(scope="module")
def loader():
    model = runs.reduced_loader(None, (), "extended")
    assert not len(model.profiles.x)  # flat ground
    return model


@pytest.fixture(scope="module")
def reference(loader):
    return numpy_twin(loader)


@pytest.fixture(scope="module")
def bumpy():
    """The loaded bump crossing (both axles over the bump) on its first 6 s, with its reference."""
    model = runs.reduced_loader(None, runs.bumps(builtin()["loader_bump_loaded"]), "extended")
    assert len(model.profiles.x)
    return model, numpy_twin(model)


def test_the_home_pose_and_equilibrium_are_the_references(loader, reference, bumpy):
    """The home inputs (the kernel on the home pose) and so the equilibrium: bit for bit the numpy pipeline's."""
    for fast, slow in ((loader, reference), bumpy):
        np.testing.assert_array_equal(fast.u_home, slow.u_home)
        np.testing.assert_array_equal(fast.x_eq, slow.x_eq)
        assert fast._home == slow._home


def _levers(name: str, duration: float | None = None, dt: float = 0.01) -> tuple[dict, float]:
    """A scenario's levers on the stage grid of RK4 steps ``dt`` (s) and the stage step (s)."""
    s = builtin()[name]
    n = 2 * int(round((duration or s.duration) / dt)) + 1
    return evaluate_inputs(runs.inputs(s), np.arange(n) * (0.5 * dt), INPUTS, "test"), 0.5 * dt


def _both(loader, reference, u: dict, h: float, start: dict | None = None) -> tuple:
    """(rows, grid) of the compiled and of the numpy pipeline on the same levers and start."""
    compiled, numpy = ({"start": start} if start else {}), ({"start": start} if start else {})
    return (loader._stage_rows(u, h, compiled), compiled), (reference._stage_rows(u, h, numpy), numpy)


def _same_grids(fast: dict, slow: dict) -> None:
    for k in ("artic", "lift_length", "tilt_length", "request"):
        _close(getattr(fast["cmd"], k), getattr(slow["cmd"], k), f"cmd.{k}")
    np.testing.assert_array_equal(fast["cmd"].held, slow["cmd"].held)
    for j in range(2):
        _close(fast["cmd"].extension[j], slow["cmd"].extension[j], "extension")
        _close(fast["cmd"].followed[j], slow["cmd"].followed[j], "followed")
    for k in ("link", "lift", "tilt", "speed", "turning", "artic_rate", "speed_rate", "com", "jump"):
        _close(fast[k], slow[k], k)
    for k in ("x", "y", "yaw"):
        _close(getattr(fast["track"], k), getattr(slow["track"], k), f"track.{k}")
    for w, (x, y) in slow["track"].wheels.items():
        _close(fast["track"].wheels[w][0], x, f"wheel {w} x")
        _close(fast["track"].wheels[w][1], y, f"wheel {w} y")
    assert ("release_jump" in fast) == ("release_jump" in slow)
    if "release_jump" in slow:
        _close(fast["release_jump"], slow["release_jump"], "release_jump")
    for w in WHEELS:
        _close(fast["height"][w], slow["height"][w], f"road height {w}")
    assert ("passes" in fast) == ("passes" in slow)
    if "passes" in slow:  # on bumps: the path's passes (the same function on the same speeds)
        _close(fast["first_speed"], slow["first_speed"], "first_speed")
        for a, b in zip(fast["passes"], slow["passes"], strict=True):
            _close(a["speed"], b["speed"], "pass speed")
            for w in WHEELS:
                _close(a["height"][w], b["height"][w], f"pass road {w}")


def _same_rows(loader, fast: np.ndarray, slow: np.ndarray) -> None:
    assert fast.shape == slow.shape
    for j, name in enumerate(loader.system.inputs):
        _close(fast[:, j], slow[:, j], name)


@pytest.mark.parametrize(
    "name",
    ["loader_work_cycle", "loader_turn", "loader_raise_unload", "loader_artic_40_slow_loaded", "loader_steer_rolling"],
)
def test_compiled_pipeline_is_the_numpy_one_on_whole_runs(loader, reference, name):
    """Whole runs: lever ramps of every kind, the payload's release, the articulation at its 40 degree limit."""
    u, h = _levers(name)
    (fast, fg), (slow, sg) = _both(loader, reference, u, h)
    _same_rows(loader, fast, slow)
    _same_grids(fg, sg)
    assert np.all(np.isfinite(fast))
    if name == "loader_raise_unload":  # the release happens on the run: its jump is found and taken out
        assert not fg["cmd"].held.all() and np.abs(fg["release_jump"]).max() > 1e-3
    if name == "loader_artic_40_slow_loaded":  # steered to near the joint's limit
        assert fg["cmd"].artic.max() > 0.95 * loader.params.operator.artic_limit


def test_compiled_pipeline_at_the_articulation_limit(loader, reference):
    """Steering asked beyond the articulation's limit, both ways, while lifting: the request stops at the limit."""
    u, h = _levers("loader_steer_rolling")
    limit = loader.params.operator.artic_limit
    u = {
        **u,
        "steer": 3.0 * u["steer"] / max(np.abs(u["steer"]).max(), 1e-9) * limit,
        "lift_lever": np.ones_like(u["steer"]),
    }
    (fast, fg), (slow, sg) = _both(loader, reference, u, h)
    assert fg["cmd"].request.max() == limit and fg["cmd"].request.min() == -limit
    _same_rows(loader, fast, slow)
    _same_grids(fg, sg)


def _same_signals(loader, reference, u: dict, h: float) -> dict:
    """The signals and poses of a run from each pipeline's grid with the same states and outputs, compared; returns
    the compiled signals."""
    (rows, fg), (_, sg) = _both(loader, reference, u, h)
    dt, every = 2 * h, 10
    x, y, error = loader.system.advance(loader.x_eq.copy(), rows, dt, (len(rows) - 1) // 2, every // 2)
    assert error is None
    ends = np.arange(len(x)) * every
    t = ends * h
    fast, fast_poses = loader._signals_at(t, x, y, fg, ends, True)
    slow, slow_poses = reference._signals_at(t, x, y, sg, ends, True)
    assert fast.keys() == slow.keys() and fast_poses.keys() == slow_poses.keys()
    for k in slow:
        _close(fast[k], slow[k], k)
    for k in slow_poses:
        _close(fast_poses[k], slow_poses[k], k)
    none, no_poses = loader._signals_at(t, x, y, fg, ends, False)
    assert no_poses == {} and all(np.array_equal(none[k], fast[k]) for k in fast)
    return fast


def test_compiled_signals_are_the_numpy_ones(loader, reference):
    """The signals and poses of a whole run (payload released, implement moving, turning)."""
    fast = _same_signals(loader, reference, *_levers("loader_work_cycle"))
    assert np.ptp(fast["heave"]) > 1e-3 and np.ptp(fast["roll"]) > 1e-4  # the chassis moves: not all zero


def test_compiled_pipeline_and_signals_on_bumps(bumpy):
    """On a bump crossing (both axles over it, loaded): the rows (the flanks' slopes, rates and levers among them),
    the path's passes, the effective roads, the signals and poses (the terrain and the roads under the wheels)."""
    model, reference = bumpy
    u, h = _levers("loader_bump_loaded", 6.0)
    (fast, fg), (slow, sg) = _both(model, reference, u, h)
    _same_rows(model, fast, slow)
    _same_grids(fg, sg)
    slopes = fast[:, [model.system.inputs.index(f"slope_{w}") for w in WHEELS]]
    assert np.abs(slopes).max() > 0.1 and np.all(np.isfinite(fast))  # the wheels climb the bump's flanks
    signals = _same_signals(model, reference, u, h)
    assert max(np.ptp(signals[f"tyre_defl_{w}"]) for w in WHEELS) > 5e-3  # m: the bump moves the tyres


@pytest.mark.parametrize("at", [0.45, 0.7], ids=["climbing", "descending"])
def test_compiled_stretch_on_a_bump_from_a_step_interfaces_start(bumpy, at):
    """A stretch on the bump from the stepper's start (the passes' paths, roads and speeds carried over): the
    reference's values from the same start, and the whole run's."""
    model, reference = bumpy
    u, h = _levers("loader_bump_loaded", 6.0)
    j = int(at * len(u["steer"]))
    stepper = ReducedLoaderStepper(model, 0.02)
    (whole, grid), _ = _both(model, reference, u, h)
    stepper._grid = grid
    start = stepper._start(j)
    assert len(start["passes"]) == 2
    tail = {k: v[j:] for k, v in u.items()}
    (fast, fg), (slow, sg) = _both(model, reference, tail, h, start)
    _same_rows(model, fast, slow)
    _same_grids(fg, sg)
    scale = np.maximum(np.abs(whole).max(axis=0), 1e-12)
    assert np.all(np.abs(fast[4:] - whole[j + 4 :]) <= 1e-9 * scale)


@pytest.mark.parametrize("at", [0.3, 0.55, 0.8], ids=["lifting", "after_release", "dumping"])
def test_compiled_stretch_from_a_step_interfaces_start(loader, reference, at):
    """A stretch that starts where the stepper's would (its _start from the last stretch): the numpy pipeline's
    values from the same start, in the lift, after the release (the jump carried over) and while dumping."""
    u, h = _levers("loader_work_cycle")
    n = len(u["steer"])
    j = int(at * n)
    stepper = ReducedLoaderStepper(loader, 0.02)
    (_, grid), _ = _both(loader, reference, {k: v[: j + 1] for k, v in u.items()}, h)
    stepper._grid = grid
    start = stepper._start(j)
    tail = {k: v[j:] for k, v in u.items()}
    if not start["held"]:
        tail["unload"] = np.ones(len(tail["unload"]))
        assert "release_jump" in start
    (fast, fg), (slow, sg) = _both(loader, reference, tail, h, start)
    _same_rows(loader, fast, slow)
    _same_grids(fg, sg)
    # and the stretch continues the whole run: the same stages as one call from t = 0 (causal pipeline)
    (whole, _), _ = _both(loader, reference, u, h)
    scale = np.maximum(np.abs(whole).max(axis=0), 1e-12)
    assert np.all(np.abs(fast[4:] - whole[j + 4 :]) <= 1e-9 * scale)


def test_released_payload_inside_a_stretch_and_after(loader, reference):
    """The payload released inside a stretch: its jump found at the release's stage, taken out of the smooth
    centre of mass from there on (the raw one keeps it); the stretch after it carries it in ``start``
    (test_compiled_stretch_from_a_step_interfaces_start)."""
    u, h = _levers("loader_raise_unload")
    (_, fg), _ = _both(loader, reference, u, h)
    held = fg["cmd"].held
    k = int(np.argmax(~held))
    assert 0 < k < len(held) - 1
    jump = fg["jump"]
    assert np.abs(fg["release_jump"]).max() > 1e-3  # the payload's mass leaves the centre of mass at once
    np.testing.assert_array_equal(jump[:k], 0.0)
    _close(jump[k:], np.broadcast_to(-fg["release_jump"], jump[k:].shape), "jump after the release")


@pytest.mark.parametrize("variant", ["extended", "paper"])
def test_prepare_ahead_changes_nothing(variant):
    """A real-time loop's prepare (the next stretch made a tick ahead, run in the next tick) gives the very samples
    of stepping alone, through held levers, lever ramps and the release (the work cycle's first 12 s)."""
    s = builtin()["loader_work_cycle"]
    model = runs.reduced_loader(None, (), variant)
    period = 0.02
    n = int(round(12.0 / period))
    levers = runs.inputs(s)(np.arange(n + 1) * period)
    plain, ahead = ReducedLoaderStepper(model, period), ReducedLoaderStepper(model, period)
    made = 0
    for k in range(n):
        action = {name: float(levers[name][k]) for name in INPUTS}
        plain.step(action)
        ahead.step(action)
        ahead.prepare({name: float(levers[name][k + 1]) for name in INPUTS})
        made += ahead._ahead is not None
        assert plain.signals() == ahead.signals(), k
        if k % 25 == 0:
            assert all(np.array_equal(v, ahead.poses()[b]) for b, v in plain.poses().items()), k
    assert made > 10  # stretches were made ahead (the levers stay for long stretches of the cycle)
