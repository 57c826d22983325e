"""Benchmark: the simulator's compiled RK4 against scipy's solve_ivp on the same equations.

The peer is what a Python user would write: the rig's equations of motion as one numpy
function (the forces of gears.dynamics, vectorised over meshes, planet bearings and
springs, scattered with ``np.bincount``) handed to ``scipy.integrate.solve_ivp`` with RK45
and with LSODA, sampled at the DAQ rate through its dense output. All start from the same
state (the simulator's, at output time 0, after the equilibrium and the settle) and cover
the same simulated seconds in the same process.

Accuracy: the excited lines (the law's TE sideband and RE line of l = 1..5 of both
stages) of sun 1's x and theta, each a tone fit over the span, against the converged
solution from the same state: the ``rk4-switch`` integrator at 16 steps a sample, whose
state after 10 ms is held here against RK45 at rtol 1e-10 on the peer's equations
("reference_check": 5.8e-10 of the largest coordinate measured), and against which fixed RK4
at 8 steps a sample is shown too (0.48 % measured on these lines: its steps straddle the
stiffness switches, docs/model.md, "Integrators"). Each peer's tolerance is tightened from loose
until every excited line is within 0.2 %; its time there is the peer's figure. (The
anti-alias filter on the simulator's channels changes these lines by under 1e-7 below
3.4 kHz, so the peer's unfiltered samples compare.)

    .venv/bin/python bench/peer_solve_ivp.py        # PEER_S=0.5 simulated seconds (default)

The last line is a JSON object: for each of the simulator's integrators at 2 steps a
sample (all sensors on) and each peer, the worst excited-line error and wall time, the
peers' tolerance and right-hand-side evaluations, and each peer's wall time over the
simulator's (its default integrator).
"""

from __future__ import annotations

import os

from planetary_ros.process_setup import one_blas_thread

one_blas_thread()

import json
import time

import numpy as np
from scipy.integrate import solve_ivp

from planetary_ros.gears import dynamics as d
from planetary_ros.gears.config import load_config
from planetary_ros.gears.sensors import INTEGRATORS, SensorConfig
from planetary_ros.gears.simulator import Simulator
from planetary_ros.runs.convergence import CONVERGED, amplitudes, from_state, law_lines, run_from

#: The accuracy every integrator must keep on the excited lines [-].
TOLERANCE = 0.002
#: Relative tolerances tried, loose to tight (absolute: this times each coordinate's scale).
RTOLS = (1e-4, 1e-5, 1e-6, 1e-7)
#: The reference's check: RK45 this tight over this span from the same state.
CHECK_RTOL = 1e-10
CHECK_S = 0.01


class NumpyRig:
    """The equations of gears.dynamics.forces at constant speed, written with numpy."""

    def __init__(self, sim: Simulator) -> None:
        s = sim._system
        self.n = sim.q.size
        self.inv_mass = s.inv_mass
        m, b, sp = s.meshes, s.bearings, s.springs
        self.m = m
        self.central = m[:, d.M_CENTRAL].astype(int)
        self.planet = m[:, d.M_PLANET].astype(int)
        self.mesh_bearing = m[:, d.M_BEARING].astype(int)
        self.rbc = m[:, d.M_RB_CENTRAL]
        self.rbp = m[:, d.M_SIGN_PLANET] * m[:, d.M_RB_PLANET]
        self.kmin = m[:, d.M_KMEAN] - (m[:, d.M_EPS] - 1.0) * m[:, d.M_KPP]
        self.b = b
        self.bp = b[:, d.B_PLANET].astype(int)
        self.bc = b[:, d.B_CARRIER].astype(int)
        grounded = sp[:, d.S_B] < 0
        self.sa = sp[~grounded, d.S_A].astype(int)
        self.sb = sp[~grounded, d.S_B].astype(int)
        self.sk, self.sc = sp[~grounded, d.S_K], sp[~grounded, d.S_C]
        self.ga = sp[grounded, d.S_A].astype(int)
        self.gk, self.gc = sp[grounded, d.S_K], sp[grounded, d.S_C]
        self.f_const = np.bincount(s.force_dof, s.force_value, minlength=self.n)
        self.evaluations = 0

    def _scatter(self, idx: np.ndarray, w: np.ndarray) -> np.ndarray:
        return np.bincount(idx, w, minlength=self.n)

    def __call__(self, t: float, y: np.ndarray) -> np.ndarray:
        self.evaluations += 1
        n, m, b = self.n, self.m, self.b
        q, v = y[:n], y[n:]
        out = self.f_const.copy()
        # Springs and supports.
        f = self.sk * (q[self.sa] - q[self.sb]) + self.sc * (v[self.sa] - v[self.sb])
        out += self._scatter(self.sb, f) - self._scatter(self.sa, f)
        out -= self._scatter(self.ga, self.gk * q[self.ga] + self.gc * v[self.ga])
        # Planet bearings on the turning carrier pins.
        om = b[:, d.B_OMEGA]
        co, so = np.cos(om * t), np.sin(om * t)
        cp = b[:, d.B_COS_PSI0] * co - b[:, d.B_SIN_PSI0] * so
        sp = b[:, d.B_SIN_PSI0] * co + b[:, d.B_COS_PSI0] * so
        p, c, r = self.bp, self.bc, b[:, d.B_RADIUS]
        rx = q[c] - r * q[c + 2] * sp - q[p]
        ry = q[c + 1] + r * q[c + 2] * cp - q[p + 1]
        drx = v[c] - r * v[c + 2] * sp - r * q[c + 2] * om * cp - v[p] + om * ry
        dry = v[c + 1] + r * v[c + 2] * cp - r * q[c + 2] * om * sp - v[p + 1] - om * rx
        fx = b[:, d.B_K] * rx + b[:, d.B_C] * drx
        fy = b[:, d.B_K] * ry + b[:, d.B_C] * dry
        cen = b[:, d.B_MASS] * r * om * om
        out += self._scatter(p, fx + cen * cp) + self._scatter(p + 1, fy + cen * sp)
        out -= self._scatter(c, fx) + self._scatter(c + 1, fy)
        out -= self._scatter(c + 2, r * (-sp * fx + cp * fy))
        # Meshes: turning lines of action, rectangular stiffness, backlash.
        k = self.mesh_bearing
        cos_a = cp[k] * m[:, d.M_COS_ALPHA] - sp[k] * m[:, d.M_SIN_ALPHA]
        sin_a = sp[k] * m[:, d.M_COS_ALPHA] + cp[k] * m[:, d.M_SIN_ALPHA]
        dx, dy = -sin_a, cos_a
        omm = m[:, d.M_OMEGA]
        x = t * m[:, d.M_FREQUENCY] - m[:, d.M_PHASE]
        x -= np.floor(x)
        kt = self.kmin + m[:, d.M_KPP] * (x < m[:, d.M_EPS] - 1.0)
        c, p = self.central, self.planet
        ux, uy = q[c] - q[p], q[c + 1] - q[p + 1]
        defl = dx * ux + dy * uy + self.rbc * q[c + 2] + self.rbp * q[p + 2]
        rate = (
            dx * (v[c] - v[p])
            + dy * (v[c + 1] - v[p + 1])
            - omm * cos_a * ux
            - omm * sin_a * uy
            + self.rbc * v[c + 2]
            + self.rbp * v[p + 2]
        )
        gap = m[:, d.M_BACKLASH]
        engaged = np.abs(defl) > gap
        fm = np.where(engaged, kt * (defl - np.clip(defl, -gap, gap)) + m[:, d.M_DAMP] * rate, 0.0)
        out -= self._scatter(c, fm * dx) + self._scatter(c + 1, fm * dy)
        out -= self._scatter(c + 2, fm * self.rbc) + self._scatter(p + 2, fm * self.rbp)
        out += self._scatter(p, fm * dx) + self._scatter(p + 1, fm * dy)
        return np.concatenate((v, out * self.inv_mass))


def check_reference(
    sim: Simulator, rig: NumpyRig, t0: float, y0: np.ndarray, scale: np.ndarray
) -> dict:
    """The converged integrator's coordinates after CHECK_S from ``sim``'s state ``y0`` at
    model time ``t0``, against RK45 at CHECK_RTOL on the peer's equations: the largest
    difference over the largest coordinate."""
    integrator, substeps = CONVERGED
    ours = from_state(sim, SensorConfig(integrator=integrator, substeps=substeps))
    ours.next_block(round(CHECK_S * sim.sensors.sample_rate_hz))
    sol = solve_ivp(rig, (t0, t0 + CHECK_S), y0, "RK45", rtol=CHECK_RTOL, atol=CHECK_RTOL * scale)
    q = sol.y[: rig.n, -1]
    diff = float(np.max(np.abs(ours.q - q)) / np.max(np.abs(q)))
    print(
        f"reference ({integrator} at {substeps} steps a sample) against RK45 at rtol "
        f"{CHECK_RTOL:g} after {CHECK_S * 1e3:g} ms: {diff:.1e} of the largest coordinate"
    )
    return {"rtol": CHECK_RTOL, "span_s": CHECK_S, "relative_difference": diff}


def main() -> None:
    seconds = float(os.environ.get("PEER_S", "0.5"))
    sim = Simulator(load_config("rig"))
    fs = sim.sensors.sample_rate_hz
    # Sun 1's excited lines: the peer's state gives its x and theta directly.
    lines = [line for line in law_lines(sim) if line.member == "sun1" and line.excited]
    # Compiled code warm, then the reference and the simulator on the same span.
    default = SensorConfig().integrator
    for integrator in INTEGRATORS:
        Simulator(sim.cfg, SensorConfig(integrator=integrator)).next_block(1280)
    integrator, substeps = CONVERGED
    reference, _, ref_wall = run_from(
        sim, SensorConfig(integrator=integrator, substeps=substeps), seconds, lines
    )
    ours = {}
    runs = [(name, name, 2) for name in INTEGRATORS] + [("rk4 at 8 steps a sample", "rk4", 8)]
    for key, integrator, substeps in runs:
        sensors = SensorConfig(integrator=integrator, substeps=substeps)
        amps, _, wall = run_from(sim, sensors, seconds, lines)
        err = float(np.max(np.abs(amps / reference - 1)))
        ours[key] = {"worst_excited_error_pct": round(100 * err, 4), "wall_s": round(wall, 3)}
        print(
            f"simulator {integrator}, {substeps} steps a sample: worst excited line "
            f"{100 * err:.3f} %, {wall:.3f} s"
        )
    our_wall = ours[default]["wall_s"]
    rig = NumpyRig(sim)
    # The peer's equations against the compiled ones at the simulator's state.
    check = np.empty(rig.n)
    ia = d.index_table(sim._system.springs, sim._system.bearings, sim._system.meshes)
    nm = sim._system.meshes.shape[0]
    t0 = sim._step * sim.h
    d.forces(t0, 1.0, 0.0, sim.q, sim.v, sim._system, False, check, np.empty(nm), np.empty(nm), ia)
    accel = check * rig.inv_mass
    mismatch = np.max(np.abs(rig(t0, np.concatenate((sim.q, sim.v)))[rig.n :] - accel))
    assert mismatch <= 1e-9 * np.max(np.abs(accel)), mismatch
    y0 = np.concatenate((sim.q, sim.v))
    scale = np.maximum(np.abs(y0), 1e-9)  # each coordinate's own size
    reference_check = check_reference(sim, rig, t0, y0, scale)
    t_eval = t0 + np.arange(1, round(seconds * fs) + 1) / fs
    dof = sim.model.dofs.member(0, "sun")
    results = {}
    for method in ("RK45", "LSODA"):
        best = None
        for rtol in RTOLS:
            rig.evaluations = 0
            start = time.perf_counter()
            span = (t0, t_eval[-1])
            sol = solve_ivp(rig, span, y0, method, t_eval=t_eval, rtol=rtol, atol=rtol * scale)
            wall = time.perf_counter() - start
            if not sol.success:
                print(f"{method} rtol {rtol:g}: {sol.message}")
                break
            amps = amplitudes(sol.y[[dof, dof + 2]], ["sun1_x", "sun1_theta"], fs, lines)
            err = float(np.max(np.abs(amps / reference - 1)))
            print(
                f"{method} rtol {rtol:g}: worst excited line {100 * err:.3f} %, "
                f"{rig.evaluations} evaluations, {wall:.1f} s"
            )
            if err > TOLERANCE:
                continue
            best = {
                "rtol": rtol,
                "worst_excited_error_pct": round(100 * err, 4),
                "evaluations": rig.evaluations,
                "wall_s": round(wall, 2),
                "ratio_to_simulator": round(wall / our_wall, 1),
            }
            break
        results[method] = best
    print(
        f"{seconds:g} s of the rig: simulator ({default}, 2 steps a sample, all sensors) "
        f"{our_wall:.3f} s; "
        + "; ".join(
            f"{k} {v['wall_s']} s at rtol {v['rtol']:g} ({v['ratio_to_simulator']}x)"
            if v
            else f"{k}: no tolerance tried met 0.2 %"
            for k, v in results.items()
        )
    )
    print(
        json.dumps(
            {
                "simulated_s": seconds,
                "simulator": ours,
                "simulator_default": default,
                "reference_wall_s": round(ref_wall, 3),
                "reference_check": reference_check,
                "solve_ivp": results,
            }
        )
    )


if __name__ == "__main__":
    main()
