"""Benchmark: does advancing several runs together pay? Runs per core-second, batched or not.

A sweep's points are independent runs of one gear set at different operating points. On
one core they can go one after another (the simulator's kernel, ``integrate_block``) or
together: every array gains a trailing run axis and each operation of the force
evaluation and of the RK4 step runs over the runs at once, in the SIMD lanes (this
machine: AVX-512, 8 doubles). This measures the second against the first on the rig's
equations (fixed RK4 steps, 2 a sample at 25.6 kHz, constant speed, perfect gears, no
sensors: the integrator alone), for batches of 1-16 runs at speeds 1400-2900 rpm, and
checks that a batch computes each run's own state (to 1e-9 of its largest coordinate).

    .venv/bin/python bench/batch.py          # BATCH_S=0.5 simulated seconds per run

The last line is a JSON object: runs per core-second of the serial kernel and of each
batch size, and their ratio.
"""

from __future__ import annotations

from planetary_ros.process_setup import one_blas_thread

one_blas_thread()

import json
import math
import os
import time

import numpy as np
from numba import njit

from planetary_ros.gears import dynamics as d
from planetary_ros.gears.config import load_config
from planetary_ros.gears.dynamics import Contact, ProbeTable, integrate_block
from planetary_ros.gears.profile import constant
from planetary_ros.gears.simulator import Simulator

SPEEDS = [1400.0 + 100.0 * i for i in range(16)]


@njit(cache=True, fastmath=True, inline="always")
def _time_terms(tau, meshes, bearings, gm, gb):
    """dynamics.time_terms over runs (constant speed, no gear errors); tables (rows, cols, R)."""
    runs = tau.size
    co, so = np.empty(runs), np.empty(runs)
    for j in range(bearings.shape[0]):
        # One sine and cosine per carrier speed (a stage's planets share it), as the kernel.
        if j == 0 or bearings[j, d.B_OMEGA, 0] != bearings[j - 1, d.B_OMEGA, 0]:
            for r in range(runs):
                co[r] = math.cos(bearings[j, d.B_OMEGA, r] * tau[r])
                so[r] = math.sin(bearings[j, d.B_OMEGA, r] * tau[r])
        for r in range(runs):
            c0, s0 = bearings[j, d.B_COS_PSI0, r], bearings[j, d.B_SIN_PSI0, r]
            gb[j, d.P_COS, r] = c0 * co[r] - s0 * so[r]
            gb[j, d.P_SIN, r] = s0 * co[r] + c0 * so[r]
            gb[j, d.P_OMEGA, r] = bearings[j, d.B_OMEGA, r]
    for j in range(meshes.shape[0]):
        k = int(meshes[j, d.M_BEARING, 0])
        for r in range(runs):
            om = meshes[j, d.M_OMEGA, r]
            ca, sa = meshes[j, d.M_COS_ALPHA, r], meshes[j, d.M_SIN_ALPHA, r]
            pc, ps = gb[k, d.P_COS, r], gb[k, d.P_SIN, r]
            cos_ang = pc * ca - ps * sa
            sin_ang = ps * ca + pc * sa
            gm[j, d.G_DX, r] = -sin_ang
            gm[j, d.G_DY, r] = cos_ang
            gm[j, d.G_DDX, r] = -om * cos_ang
            gm[j, d.G_DDY, r] = -om * sin_ang
            x = tau[r] * meshes[j, d.M_FREQUENCY, r] - meshes[j, d.M_PHASE, r]
            x -= math.floor(x)
            e1 = meshes[j, d.M_EPS, r] - 1.0
            kpp = meshes[j, d.M_KPP, r]
            kmin = meshes[j, d.M_KMEAN, r] - e1 * kpp
            gm[j, d.G_K, r] = kmin + kpp if x < e1 else kmin


@njit(cache=True, fastmath=True, inline="always")
def _forces(q, v, meshes, bearings, springs, fd, fv, gm, gb, ia, out):
    """dynamics.state_forces over runs (constant speed, no gear errors); (dof, R) arrays."""
    runs = q.shape[1]
    out[:] = 0.0
    for j in range(fd.size):
        for r in range(runs):
            out[fd[j], r] += fv[j, r]
    for j in range(springs.shape[0]):
        a, b = ia[0, j], ia[1, j]
        if b >= 0:
            for r in range(runs):
                f = springs[j, d.S_K, r] * (q[a, r] - q[b, r]) + springs[j, d.S_C, r] * (
                    v[a, r] - v[b, r]
                )
                out[a, r] -= f
                out[b, r] += f
        else:
            for r in range(runs):
                out[a, r] -= springs[j, d.S_K, r] * q[a, r] + springs[j, d.S_C, r] * v[a, r]
    for j in range(bearings.shape[0]):
        p, c = ia[2, j], ia[3, j]
        for r in range(runs):
            rad = bearings[j, d.B_RADIUS, r]
            om, cp, sp = gb[j, d.P_OMEGA, r], gb[j, d.P_COS, r], gb[j, d.P_SIN, r]
            rx = q[c, r] - rad * q[c + 2, r] * sp - q[p, r]
            ry = q[c + 1, r] + rad * q[c + 2, r] * cp - q[p + 1, r]
            drx = v[c, r] - rad * v[c + 2, r] * sp - rad * q[c + 2, r] * om * cp - v[p, r]
            dry = v[c + 1, r] + rad * v[c + 2, r] * cp - rad * q[c + 2, r] * om * sp - v[p + 1, r]
            drx += om * ry
            dry -= om * rx
            fx = bearings[j, d.B_K, r] * rx + bearings[j, d.B_C, r] * drx
            fy = bearings[j, d.B_K, r] * ry + bearings[j, d.B_C, r] * dry
            cen = bearings[j, d.B_MASS, r] * rad * om * om
            out[p, r] += fx + cen * cp
            out[p + 1, r] += fy + cen * sp
            out[c, r] -= fx
            out[c + 1, r] -= fy
            out[c + 2, r] -= rad * (-sp * fx + cp * fy)
    for j in range(meshes.shape[0]):
        c, p = ia[4, j], ia[5, j]
        for r in range(runs):
            dx, dy = gm[j, d.G_DX, r], gm[j, d.G_DY, r]
            rbc = meshes[j, d.M_RB_CENTRAL, r]
            rbp = meshes[j, d.M_SIGN_PLANET, r] * meshes[j, d.M_RB_PLANET, r]
            ux, uy = q[c, r] - q[p, r], q[c + 1, r] - q[p + 1, r]
            defl = dx * ux + dy * uy + rbc * q[c + 2, r] + rbp * q[p + 2, r]
            rate = (
                dx * (v[c, r] - v[p, r])
                + dy * (v[c + 1, r] - v[p + 1, r])
                + gm[j, d.G_DDX, r] * ux
                + gm[j, d.G_DDY, r] * uy
                + rbc * v[c + 2, r]
                + rbp * v[p + 2, r]
            )
            b = meshes[j, d.M_BACKLASH, r]
            f = gm[j, d.G_K, r] * (defl - min(max(defl, -b), b))
            if abs(defl) > b:
                f += meshes[j, d.M_DAMP, r] * rate
            out[c, r] -= f * dx
            out[c + 1, r] -= f * dy
            out[c + 2, r] -= f * rbc
            out[p, r] += f * dx
            out[p + 1, r] += f * dy
            out[p + 2, r] -= f * rbp


@njit(cache=True, fastmath=True)
def rk4_batch(step0, h, steps, q, v, inv_mass, meshes, bearings, springs, fd, fv, ia):
    """Fixed RK4 steps of R runs at once; q, v, inv_mass (dof, R)."""
    n, runs = q.shape
    nm, nb = meshes.shape[0], bearings.shape[0]
    out = np.empty((n, runs))
    g0m = np.empty((nm, d.GEO_MESH_COLS, runs))
    gmm = np.empty((nm, d.GEO_MESH_COLS, runs))
    g1m = np.empty((nm, d.GEO_MESH_COLS, runs))
    g0b = np.empty((nb, d.GEO_BEARING_COLS, runs))
    gmb = np.empty((nb, d.GEO_BEARING_COLS, runs))
    g1b = np.empty((nb, d.GEO_BEARING_COLS, runs))
    k1q, k1v, k2q, k2v = (
        np.empty((n, runs)),
        np.empty((n, runs)),
        np.empty((n, runs)),
        np.empty((n, runs)),
    )
    k3q, k3v, qt, vt = (
        np.empty((n, runs)),
        np.empty((n, runs)),
        np.empty((n, runs)),
        np.empty((n, runs)),
    )
    tau = np.full(runs, step0 * h)
    _time_terms(tau, meshes, bearings, g0m, g0b)
    for s in range(steps):
        tau[:] = (step0 + s + 0.5) * h
        _time_terms(tau, meshes, bearings, gmm, gmb)
        tau[:] = (step0 + s + 1) * h
        _time_terms(tau, meshes, bearings, g1m, g1b)
        _forces(q, v, meshes, bearings, springs, fd, fv, g0m, g0b, ia, out)
        for i in range(n):
            for r in range(runs):
                k1q[i, r] = v[i, r]
                k1v[i, r] = out[i, r] * inv_mass[i, r]
                qt[i, r] = q[i, r] + 0.5 * h * k1q[i, r]
                vt[i, r] = v[i, r] + 0.5 * h * k1v[i, r]
        _forces(qt, vt, meshes, bearings, springs, fd, fv, gmm, gmb, ia, out)
        for i in range(n):
            for r in range(runs):
                k2q[i, r] = vt[i, r]
                k2v[i, r] = out[i, r] * inv_mass[i, r]
                qt[i, r] = q[i, r] + 0.5 * h * k2q[i, r]
                vt[i, r] = v[i, r] + 0.5 * h * k2v[i, r]
        _forces(qt, vt, meshes, bearings, springs, fd, fv, gmm, gmb, ia, out)
        for i in range(n):
            for r in range(runs):
                k3q[i, r] = vt[i, r]
                k3v[i, r] = out[i, r] * inv_mass[i, r]
                qt[i, r] = q[i, r] + h * k3q[i, r]
                vt[i, r] = v[i, r] + h * k3v[i, r]
        _forces(qt, vt, meshes, bearings, springs, fd, fv, g1m, g1b, ia, out)
        for i in range(n):
            for r in range(runs):
                acc = out[i, r] * inv_mass[i, r]
                q[i, r] += h / 6.0 * (k1q[i, r] + 2.0 * k2q[i, r] + 2.0 * k3q[i, r] + vt[i, r])
                v[i, r] += h / 6.0 * (k1v[i, r] + 2.0 * k2v[i, r] + 2.0 * k3v[i, r] + acc)
        g0m, g1m = g1m, g0m
        g0b, g1b = g1b, g0b


def _stack(arrays: list[np.ndarray]) -> np.ndarray:
    return np.ascontiguousarray(np.stack(arrays, axis=-1))


def main() -> None:
    seconds = float(os.environ.get("BATCH_S", "0.5"))
    cfg = load_config("rig")
    sims = [Simulator(cfg, profile=constant(s, cfg.operating.load_torque_nm)) for s in SPEEDS]
    h, step0 = sims[0].h, sims[0]._step
    steps = round(seconds / h)
    systems = [s._system for s in sims]
    ia = d.index_table(systems[0].springs, systems[0].bearings, systems[0].meshes)
    empty = np.zeros(0, dtype=np.int64)
    no_probes = ProbeTable(empty, empty, np.zeros(0), np.zeros(0), np.zeros(0))

    def serial(count: int) -> tuple[float, list[np.ndarray]]:
        """Wall time of ``count`` runs one after another, and their end states."""
        ends = []
        start = time.process_time()
        for sim in sims[:count]:
            q, v = sim.q.copy(), sim.v.copy()
            nm = sim.model.meshes.shape[0]
            contact = Contact(np.ones(nm, dtype=np.bool_), np.zeros(nm, dtype=np.int64))
            integrate_block(
                step0, h, steps, q, v, sim._system, no_probes, np.zeros((0, steps)), contact, False
            )
            ends.append(q)
        return time.process_time() - start, ends

    def batched(count: int) -> tuple[float, np.ndarray]:
        sel = systems[:count]
        args = (
            _stack([s.q for s in sims[:count]]),
            _stack([s.v for s in sims[:count]]),
            _stack([s.inv_mass for s in sel]),
            _stack([s.meshes for s in sel]),
            _stack([s.bearings for s in sel]),
            _stack([s.springs for s in sel]),
            sel[0].force_dof,
            _stack([s.force_value for s in sel]),
            ia,
        )
        start = time.process_time()
        rk4_batch(step0, h, steps, *args)
        return time.process_time() - start, args[0]

    serial(1)
    batched(2)  # compiled, warm
    wall, ends = serial(len(SPEEDS))
    results = {"serial": round(len(SPEEDS) * seconds / wall, 2)}
    print(f"serial kernel: {results['serial']} runs per core-second ({seconds:g} s each)")
    for count in (1, 2, 4, 8, 16):
        wall, q = batched(count)
        for r in range(count):
            scale = np.abs(ends[r]).max()
            assert np.abs(q[:, r] - ends[r]).max() <= 1e-9 * scale, (count, r)
        rate = count * seconds / wall
        results[f"batch_{count}"] = round(rate, 2)
        print(
            f"batch of {count:2d}: {rate:.2f} runs per core-second, "
            f"{rate / results['serial']:.2f}x the serial kernel"
        )
    best = max((k for k in results if k != "serial"), key=results.get)
    ratio = round(results[best] / results["serial"], 2)
    summary = {"simulated_s_per_run": seconds, "runs_per_core_second": results}
    print(json.dumps({**summary, "best": best, "best_ratio": ratio}))


if __name__ == "__main__":
    main()
