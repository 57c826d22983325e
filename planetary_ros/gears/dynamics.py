"""The compiled equations of motion: generalized forces and RK4 over a block, its steps fixed
or also ending on every mesh-stiffness switch.

Everything per step runs inside one numba function: the mesh forces (Eqs. 9-13 with the
time-varying stiffness of :func:`mesh_stiffness`), the planet bearings on their carrier pins,
the supports, shafts (Eqs. 22, 23), drive and load, and the probes that sensors are built
from. The mass matrix is diagonal (all coordinates in the fixed frame, :mod:`.model`), so
accelerations are forces divided by masses: no solve per step.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

# Column layout of the mesh table.
(
    M_CENTRAL,
    M_PLANET,
    M_SIGN_PLANET,
    M_RB_CENTRAL,
    M_RB_PLANET,
    M_PSI0,
    M_OMEGA,
    M_KMEAN,
    M_KPP,
    M_EPS,
    M_DAMP,
    M_BACKLASH,
    M_FREQUENCY,
    M_PHASE,
    M_BEARING,
    M_COS_ALPHA,
    M_SIN_ALPHA,
) = range(17)
MESH_COLS = 17
# Column layout of the planet-bearing table (one row per planet).
(
    B_PLANET,
    B_CARRIER,
    B_RADIUS,
    B_OMEGA,
    B_K,
    B_C,
    B_MASS,
    B_COS_PSI0,
    B_SIN_PSI0,
) = range(9)
BEARING_COLS = 9
# Column layout of the two-point spring table (shafts, supports): dof a, dof b (-1 = ground), k, c.
S_A, S_B, S_K, S_C = range(4)


class System(NamedTuple):
    """The assembled model as the compiled loop reads it (:meth:`.model.Model.system`).

    Attributes:
        inv_mass: inverse of the diagonal mass matrix, one per dof.
        meshes, bearings, springs: the mesh, planet-bearing and two-point spring tables.
        force_dof, force_value: constant external forces (static input torque, load).
        inertial: J Omega per dof, for the pseudo-force of a varying nominal speed.
        mesh_errors: (M, E, 3) transmission-error terms per mesh.
        ripple: (eps, w) of the drive's speed ripple.
        profile: (K, 4) knots of the set speed and load in model time, rows (t, s, tau, l)
            (gears.profile.Profile.clock_table); one row (0, 1, 0, 1) at constant speed.
    """

    inv_mass: np.ndarray
    meshes: np.ndarray
    bearings: np.ndarray
    springs: np.ndarray
    force_dof: np.ndarray
    force_value: np.ndarray
    inertial: np.ndarray
    mesh_errors: np.ndarray
    ripple: np.ndarray
    profile: np.ndarray


#: The profile of a constant run: tau = t, full load.
CONSTANT_PROFILE = np.array([[0.0, 1.0, 0.0, 1.0]])


class ProbeTable(NamedTuple):
    """Linear combinations of the state recorded after every step: probe ``idx[j]`` gets
    ``cq[j] q[dof[j]] + cv[j] v[dof[j]]`` for each term j, plus its ``const``."""

    idx: np.ndarray
    dof: np.ndarray
    cq: np.ndarray
    cv: np.ndarray
    const: np.ndarray


class Contact(NamedTuple):
    """Whether each mesh was in contact at the last step, and its count of losses."""

    in_contact: np.ndarray
    losses: np.ndarray


@njit(cache=True, inline="always")
def mesh_stiffness(
    t: float, kmean: float, kpp: float, eps: float, frequency: float, phase: float
) -> float:
    """Rectangular single/double-contact stiffness of one mesh at time t [N/m].

    The cycle starts when a new tooth pair enters (double contact for the first eps - 1 of
    the mesh period), delayed by the mesh's phase: k_n(t) = k(t - gamma_n T_m).
    """
    x = t * frequency - phase
    x -= math.floor(x)
    kmin = kmean - (eps - 1.0) * kpp
    if x < eps - 1.0:
        return kmin + kpp
    return kmin


@njit(cache=True, inline="always")
def profile_clock(
    t: float, profile: np.ndarray, eps: float, w: float
) -> tuple[float, float, float, float]:
    """The nominal clock under a speed and load profile: tau(t), tau', tau'' and the load
    scale l(t). The set speed over the nominal one, s, is linear between knots (its
    integral S quadratic), held before the first and after the last. The drive's ripple is
    relative to the speed it rides on: tau = S + (eps / w) s sin(w t), so
    tau' = s (1 + eps cos(w t)) + (eps / w) s' sin(w t), whose last term (s' eps / w, a
    ramp's acceleration times the ripple's period) is what makes tau exact.
    ``profile`` rows: (t, s, tau, l) (gears.profile)."""
    k = np.searchsorted(profile[:, 0], t, side="right") - 1
    a = 0.0
    if k < 0:
        t0, s0, tau0, l0 = profile[0, 0], profile[0, 1], profile[0, 2], profile[0, 3]
        tau, sd, sdd, load = tau0 + s0 * (t - t0), s0, 0.0, l0
    elif k >= profile.shape[0] - 1:
        tk, sk, tauk, lk = profile[k, 0], profile[k, 1], profile[k, 2], profile[k, 3]
        tau, sd, sdd, load = tauk + sk * (t - tk), sk, 0.0, lk
    else:
        tk, sk, tauk, lk = profile[k, 0], profile[k, 1], profile[k, 2], profile[k, 3]
        span = profile[k + 1, 0] - tk
        a = (profile[k + 1, 1] - sk) / span
        dt = t - tk
        tau = tauk + sk * dt + 0.5 * a * dt * dt
        sd, sdd = sk + a * dt, a
        load = lk + (profile[k + 1, 3] - lk) * dt / span
    if eps != 0.0:
        s = sd
        sn, cs = math.sin(w * t), math.cos(w * t)
        tau += eps / w * s * sn
        sd += eps * s * cs + eps / w * a * sn
        sdd += 2.0 * eps * a * cs - eps * s * w * sn
    return tau, sd, sdd, load


@njit(cache=True)
def clock_at(t: np.ndarray, profile: np.ndarray, eps: float, w: float) -> np.ndarray:
    """tau at every time of ``t`` (:func:`profile_clock`; the encoders' nominal angles)."""
    out = np.empty(t.size)
    for i in range(t.size):
        out[i] = profile_clock(t[i], profile, eps, w)[0]
    return out


@njit(cache=True)
def index_table(springs: np.ndarray, bearings: np.ndarray, meshes: np.ndarray) -> np.ndarray:
    """The tables' dof and slot columns as integers, rows: spring a, spring b, bearing planet,
    bearing carrier, mesh central, mesh planet, mesh bearing (one int conversion per block,
    not per force evaluation)."""
    m = max(springs.shape[0], bearings.shape[0], meshes.shape[0])
    ia = np.zeros((7, m), dtype=np.int64)
    for j in range(springs.shape[0]):
        ia[0, j] = int(springs[j, S_A])
        ia[1, j] = int(springs[j, S_B])
    for j in range(bearings.shape[0]):
        ia[2, j] = int(bearings[j, B_PLANET])
        ia[3, j] = int(bearings[j, B_CARRIER])
    for j in range(meshes.shape[0]):
        ia[4, j] = int(meshes[j, M_CENTRAL])
        ia[5, j] = int(meshes[j, M_PLANET])
        ia[6, j] = int(meshes[j, M_BEARING])
    return ia


# Columns of the per-mesh constants the state forces read, packed contiguous
# (:func:`mesh_constants`).
C_RB_CENTRAL, C_RB_PLANET, C_BACKLASH, C_DAMP = range(4)


@njit(cache=True)
def mesh_constants(meshes: np.ndarray) -> np.ndarray:
    """(M, 4): central base radius, signed planet base radius, half backlash, damping: the
    constants of a mesh's force in one cache line (the mesh table row spans three)."""
    mc = np.empty((meshes.shape[0], 4))
    for j in range(meshes.shape[0]):
        mc[j, C_RB_CENTRAL] = meshes[j, M_RB_CENTRAL]
        mc[j, C_RB_PLANET] = meshes[j, M_SIGN_PLANET] * meshes[j, M_RB_PLANET]
        mc[j, C_BACKLASH] = meshes[j, M_BACKLASH]
        mc[j, C_DAMP] = meshes[j, M_DAMP]
    return mc


class ErrorWaves(NamedTuple):
    """The transmission-error terms a sin(w tau + phi) of ``System.mesh_errors`` by distinct
    frequency: ``freqs`` (U,) [rad/s], and per mesh and term the index of its frequency
    (-1: a = 0) with a cos(phi) and a sin(phi) [m]; ``sin_w``, ``cos_w`` (U,) are scratch.

    a sin(w tau + phi) = a cos(phi) sin(w tau) + a sin(phi) cos(w tau): the terms share far
    fewer frequencies than they number (the eccentricities of a gear and the profile errors
    of a stage ride on a few rates), so one sine and cosine per frequency replaces one per
    term: 8 for 48 terms of a measured-like rig, 27 for 160 of an ISO class 5 one.
    """

    freqs: np.ndarray
    index: np.ndarray
    a_cos: np.ndarray
    a_sin: np.ndarray
    sin_w: np.ndarray
    cos_w: np.ndarray


@njit(cache=True)
def error_waves(mesh_errors: np.ndarray) -> ErrorWaves:
    """Group ``mesh_errors`` (M, E, 3) rows (a, w, phi) by frequency (:class:`ErrorWaves`)."""
    m, e = mesh_errors.shape[0], mesh_errors.shape[1]
    freqs = np.empty(m * e)
    index = np.full((m, e), -1, dtype=np.int64)
    a_cos = np.zeros((m, e))
    a_sin = np.zeros((m, e))
    u = 0
    for j in range(m):
        for k in range(e):
            a = mesh_errors[j, k, 0]
            if a == 0.0:
                continue
            w = mesh_errors[j, k, 1]
            found = -1
            for i in range(u):
                if freqs[i] == w:
                    found = i
                    break
            if found < 0:
                freqs[u] = w
                found = u
                u += 1
            index[j, k] = found
            a_cos[j, k] = a * math.cos(mesh_errors[j, k, 2])
            a_sin[j, k] = a * math.sin(mesh_errors[j, k, 2])
    return ErrorWaves(freqs[:u].copy(), index, a_cos, a_sin, np.empty(u), np.empty(u))


# Columns of the time-only terms per mesh and per bearing (:func:`time_terms`).
G_DX, G_DY, G_DDX, G_DDY, G_K, G_ERR, G_ERR_RATE = range(7)
GEO_MESH_COLS = 7
P_COS, P_SIN, P_OMEGA = range(3)
GEO_BEARING_COLS = 3


@njit(cache=True, fastmath=True, inline="always")
def time_terms(
    tau: float,
    tau_dot: float,
    meshes: np.ndarray,
    bearings: np.ndarray,
    mean_only: bool,
    geo_mesh: np.ndarray,
    geo_bearing: np.ndarray,
) -> None:
    """Everything in the forces that depends on time alone, into ``geo_mesh`` (M, 7) and
    ``geo_bearing`` (B, 3): the turning lines of action and their rates, the mesh stiffness
    (mean stiffness when ``mean_only``), the planet angles; the transmission errors zero
    (:func:`error_terms` adds them).

    RK4 evaluates the forces four times a step at three distinct times, and the end of one
    step is the start of the next, so these terms are computed twice a step, not four times.
    """
    # Planet angles psi_n(t) = psi_n + Omega t: one sine and cosine per distinct carrier
    # speed (planets of a stage share it) rotates each planet's psi_n.
    # (A flag, not NaN, marks "none yet": fastmath assumes no NaNs.)
    have = False
    last_om = 0.0
    co, so = 1.0, 0.0
    for j in range(bearings.shape[0]):
        om = bearings[j, B_OMEGA]
        if not have or om != last_om:
            have = True
            co = math.cos(om * tau)
            so = math.sin(om * tau)
            last_om = om
        c0 = bearings[j, B_COS_PSI0]
        s0 = bearings[j, B_SIN_PSI0]
        geo_bearing[j, P_COS] = c0 * co - s0 * so
        geo_bearing[j, P_SIN] = s0 * co + c0 * so
        geo_bearing[j, P_OMEGA] = om * tau_dot
    # The line of action is the planet angle turned by -+alpha.
    for j in range(meshes.shape[0]):
        k = int(meshes[j, M_BEARING])
        om = meshes[j, M_OMEGA] * tau_dot
        ca_ = meshes[j, M_COS_ALPHA]
        sa_ = meshes[j, M_SIN_ALPHA]
        pc = geo_bearing[k, P_COS]
        ps = geo_bearing[k, P_SIN]
        cos_ang = pc * ca_ - ps * sa_
        sin_ang = ps * ca_ + pc * sa_
        geo_mesh[j, G_DX] = -sin_ang
        geo_mesh[j, G_DY] = cos_ang
        geo_mesh[j, G_DDX] = -om * cos_ang  # d/dt of the turning line of action
        geo_mesh[j, G_DDY] = -om * sin_ang
        if mean_only:
            geo_mesh[j, G_K] = meshes[j, M_KMEAN]
        else:
            geo_mesh[j, G_K] = mesh_stiffness(
                tau,
                meshes[j, M_KMEAN],
                meshes[j, M_KPP],
                meshes[j, M_EPS],
                meshes[j, M_FREQUENCY],
                meshes[j, M_PHASE],
            )
        geo_mesh[j, G_ERR] = 0.0
        geo_mesh[j, G_ERR_RATE] = 0.0


@njit(cache=True, fastmath=True, inline="always")
def error_terms(tau: float, tau_dot: float, waves: ErrorWaves, geo_mesh: np.ndarray) -> None:
    """The transmission errors at ``tau`` into ``geo_mesh``'s error columns (after
    :func:`time_terms`). Apart, so that a perfect gear set's kernel does not carry them."""
    freqs, index, a_cos, a_sin, sin_w, cos_w = waves
    for i in range(freqs.size):
        sin_w[i] = math.sin(freqs[i] * tau)
        cos_w[i] = math.cos(freqs[i] * tau)
    for j in range(index.shape[0]):
        err = 0.0
        err_rate = 0.0
        for e in range(index.shape[1]):
            i = index[j, e]
            if i >= 0:
                sw = sin_w[i]
                cw = cos_w[i]
                err += a_cos[j, e] * sw + a_sin[j, e] * cw
                err_rate += freqs[i] * tau_dot * (a_cos[j, e] * cw - a_sin[j, e] * sw)
        geo_mesh[j, G_ERR] = err
        geo_mesh[j, G_ERR_RATE] = err_rate


@njit(cache=True, fastmath=True, inline="always")
def state_forces(
    tau_ddot: float,
    q: np.ndarray,
    v: np.ndarray,
    mc: np.ndarray,
    bearings: np.ndarray,
    springs: np.ndarray,
    force_dof: np.ndarray,
    force_value: np.ndarray,
    inertial: np.ndarray,
    mean_only: bool,
    geo_mesh: np.ndarray,
    geo_bearing: np.ndarray,
    out: np.ndarray,
    mesh_load: np.ndarray,
    mesh_deflection: np.ndarray,
    ia: np.ndarray,
) -> None:
    """Generalized forces at (q, v) into ``out`` given the time-only terms of
    :func:`time_terms` and the mesh constants ``mc`` of :func:`mesh_constants`; each mesh's
    force and deflection L into ``mesh_load`` and ``mesh_deflection``. See :func:`forces`."""
    out[:] = 0.0
    for j in range(force_dof.size):
        out[force_dof[j]] += force_value[j]
    if tau_ddot != 0.0:
        for i in range(inertial.size):
            out[i] -= inertial[i] * tau_ddot
    # Two-point springs and dampers (supports to ground when b < 0).
    for j in range(springs.shape[0]):
        a = ia[0, j]
        b = ia[1, j]
        if b >= 0:
            f = springs[j, S_K] * (q[a] - q[b]) + springs[j, S_C] * (v[a] - v[b])
            out[a] -= f
            out[b] += f
        else:
            out[a] -= springs[j, S_K] * q[a] + springs[j, S_C] * v[a]
    # Planet bearings on the carrier pins, and the planets' centripetal load.
    for j in range(bearings.shape[0]):
        p = ia[2, j]
        c = ia[3, j]
        r = bearings[j, B_RADIUS]
        om = geo_bearing[j, P_OMEGA]
        cp = geo_bearing[j, P_COS]
        sp = geo_bearing[j, P_SIN]
        # Pin displacement: carrier translation plus its rotation times the pin radius.
        rx = q[c] - r * q[c + 2] * sp - q[p]
        ry = q[c + 1] + r * q[c + 2] * cp - q[p + 1]
        drx = v[c] - r * v[c + 2] * sp - r * q[c + 2] * om * cp - v[p]
        dry = v[c + 1] + r * v[c + 2] * cp - r * q[c + 2] * om * sp - v[p + 1]
        # The damper acts on the relative velocity seen in the rotating pin frame.
        drx += om * ry
        dry -= om * rx
        fx = bearings[j, B_K] * rx + bearings[j, B_C] * drx
        fy = bearings[j, B_K] * ry + bearings[j, B_C] * dry
        out[p] += fx
        out[p + 1] += fy
        out[c] -= fx
        out[c + 1] -= fy
        out[c + 2] -= r * (-sp * fx + cp * fy)
        centripetal = bearings[j, B_MASS] * r * om * om
        out[p] += centripetal * cp
        out[p + 1] += centripetal * sp
        if tau_ddot != 0.0:
            tangential = bearings[j, B_MASS] * r * bearings[j, B_OMEGA] * tau_ddot
            out[p] += tangential * sp
            out[p + 1] -= tangential * cp
    # Meshes (Eqs. 9-13).
    for j in range(mc.shape[0]):
        c = ia[4, j]
        p = ia[5, j]
        dx = geo_mesh[j, G_DX]
        dy = geo_mesh[j, G_DY]
        rbc = mc[j, C_RB_CENTRAL]
        rbp = mc[j, C_RB_PLANET]
        ux = q[c] - q[p]
        uy = q[c + 1] - q[p + 1]
        deflection = dx * ux + dy * uy + rbc * q[c + 2] + rbp * q[p + 2] + geo_mesh[j, G_ERR]
        rate = (
            dx * (v[c] - v[p])
            + dy * (v[c + 1] - v[p + 1])
            + geo_mesh[j, G_DDX] * ux
            + geo_mesh[j, G_DDY] * uy
            + rbc * v[c + 2]
            + rbp * v[p + 2]
            + geo_mesh[j, G_ERR_RATE]
        )
        b = mc[j, C_BACKLASH]
        damp = mc[j, C_DAMP]
        kt = geo_mesh[j, G_K]
        if mean_only:
            # The static problem: mean stiffness on the loaded flank, no dead zone.
            f = kt * (deflection - b) + damp * rate
        elif deflection > b:
            f = kt * (deflection - b) + damp * rate
        elif deflection < -b:
            f = kt * (deflection + b) + damp * rate
        else:
            f = 0.0
        mesh_load[j] = f
        mesh_deflection[j] = deflection
        out[c] -= f * dx
        out[c + 1] -= f * dy
        out[c + 2] -= f * rbc
        out[p] += f * dx
        out[p + 1] += f * dy
        out[p + 2] -= f * rbp


@njit(cache=True)
def forces(
    tau: float,
    tau_dot: float,
    tau_ddot: float,
    q: np.ndarray,
    v: np.ndarray,
    system: System,
    mean_only: bool,
    out: np.ndarray,
    mesh_load: np.ndarray,
    mesh_deflection: np.ndarray,
    ia: np.ndarray,
) -> None:
    """Generalized forces at (t, q, v) into ``out``; each mesh's force and deflection L
    into ``mesh_load`` and ``mesh_deflection``.

    ``mean_only`` gives the static problem: mean mesh stiffness, every mesh on its loaded
    flank (no dead zone), which is linear in (q, v). ``ia`` is :func:`index_table`.

    The nominal motion runs on the nominal-time clock tau(t) (tau = t at constant speed;
    with drive speed ripple tau' = 1 + eps cos(w t)): every member's nominal angle is its
    nominal speed times tau. Coordinates are deviations from that motion, so each rotation
    carries the pseudo-force -J Omega tau'' (``inertial`` holds J Omega per dof) and each
    planet its nominal acceleration's, centripetal and tangential. ``mesh_errors`` (M, E, 3)
    holds per mesh E terms a sin(w tau + phi) [m] of transmission error added to L
    (eccentricities, profile error); rows with a = 0 cost nothing.
    """
    meshes, bearings = system.meshes, system.bearings
    geo_mesh = np.empty((meshes.shape[0], GEO_MESH_COLS))
    geo_bearing = np.empty((bearings.shape[0], GEO_BEARING_COLS))
    time_terms(tau, tau_dot, meshes, bearings, mean_only, geo_mesh, geo_bearing)
    error_terms(tau, tau_dot, error_waves(system.mesh_errors), geo_mesh)
    state_forces(
        tau_ddot,
        q,
        v,
        mesh_constants(meshes),
        bearings,
        system.springs,
        system.force_dof,
        system.force_value,
        system.inertial,
        mean_only,
        geo_mesh,
        geo_bearing,
        out,
        mesh_load,
        mesh_deflection,
        ia,
    )


@njit(cache=True, fastmath=True, inline="always")
def switching_instants(
    ta: float, tb: float, tau_a: float, tau_b: float, meshes: np.ndarray, cuts: np.ndarray
) -> int:
    """The times in (ta, tb) at which any mesh's stiffness switches, sorted into ``cuts``;
    returns how many (instants closer than 1e-9 of the step are one; ``cuts`` full, the
    rest are left out: :func:`cut_capacity` sizes it so that they never are).

    Mesh j switches when x = tau f_j - gamma_j crosses an integer (a pair enters: double
    contact) or an integer plus eps_j - 1 (single contact again), :func:`mesh_stiffness`.
    tau is taken as linear across the step: its bend moves an instant by about
    tau'' h^2 / (8 tau'), at h = 19.5 us 2e-12 s with the measured-like ripple, 1e-9 s on a
    100-10 000 rpm ramp in 0.1 s, 7e-8 s (0.3 % of the step) with a 40 % ripple at 500 Hz.
    """
    n = 0
    span = tb - ta
    merge = 1e-9 * span
    for j in range(meshes.shape[0]):
        f = meshes[j, M_FREQUENCY]
        phase = meshes[j, M_PHASE]
        e1 = meshes[j, M_EPS] - 1.0
        x0 = tau_a * f - phase
        x1 = tau_b * f - phase
        if x1 <= x0:
            continue
        k = math.floor(x0)
        while k <= x1:
            for xs in (k, k + e1):
                if x0 < xs < x1:
                    t = ta + (xs - x0) / (x1 - x0) * span
                    if t - ta <= merge or tb - t <= merge:
                        continue
                    # Insert in order; an instant already there (in-phase planets) once.
                    pos = n
                    while pos > 0 and cuts[pos - 1] > t:
                        pos -= 1
                    if (pos > 0 and t - cuts[pos - 1] <= merge) or (
                        pos < n and cuts[pos] - t <= merge
                    ):
                        continue
                    if n == cuts.size:
                        return n
                    for m in range(n, pos, -1):
                        cuts[m] = cuts[m - 1]
                    cuts[pos] = t
                    n += 1
            k += 1.0
    return n


@njit(cache=True)
def cut_capacity(meshes: np.ndarray, profile: np.ndarray, ripple: np.ndarray, h: float) -> int:
    """How many switching instants a step of ``h`` can hold: mesh j switches twice per
    period of 1 / (f_j tau'), so at most 2 (floor(f_j dtau) + 1) times while the clock
    advances dtau <= h max tau'. By :func:`profile_clock`,
    |tau'| <= max|s| (1 + |eps|) + |eps / w| max|s'|, s' the steepest knot-to-knot slope."""
    top_s = 0.0
    top_slope = 0.0
    for k in range(profile.shape[0]):
        top_s = max(top_s, abs(profile[k, 1]))
        if k + 1 < profile.shape[0]:
            span = profile[k + 1, 0] - profile[k, 0]
            top_slope = max(top_slope, abs(profile[k + 1, 1] - profile[k, 1]) / span)
    top = top_s * (1.0 + abs(ripple[0]))
    if ripple[0] != 0.0:
        top += abs(ripple[0] / ripple[1]) * top_slope
    n = 1
    for j in range(meshes.shape[0]):
        n += 2 * (int(meshes[j, M_FREQUENCY] * top * h) + 2)
    return n


@njit(cache=True, fastmath=True)
def integrate_block(
    step0: int,
    h: float,
    steps: int,
    q: np.ndarray,
    v: np.ndarray,
    system: System,
    table: ProbeTable,
    probes: np.ndarray,
    contact: Contact,
    switch: bool,
) -> None:
    """Advance (q, v) in place by ``steps`` steps of ``h`` from time ``step0 * h``: classical
    RK4 steps, each (``switch``) cut at every mesh-stiffness switching instant inside it
    into RK4 steps that each see one stiffness per mesh (:func:`switching_instants`).

    Time is counted in whole steps, so a run cut into blocks of any sizes computes the same
    times, and the same numbers, as one long block. The clock (speed profile, ripple) is
    :func:`profile_clock`'s.

    After each step of ``h``, the probes of ``table`` go to ``probes[k, step]``. A mesh
    found out of contact (|L| <= b) at the start of a step of ``h`` after being in contact
    increments its count in ``contact.losses``.
    """
    inv_mass, meshes, bearings, springs = (
        system.inv_mass,
        system.meshes,
        system.bearings,
        system.springs,
    )
    force_dof, force_value, inertial = system.force_dof, system.force_value, system.inertial
    ripple, profile = system.ripple, system.profile
    probe_idx, probe_dof, probe_cq, probe_cv, probe_const = table
    in_contact, contact_losses = contact
    n = q.size
    nm = meshes.shape[0]
    nb = bearings.shape[0]
    f = np.empty(n)
    load = np.empty(nm)
    defl = np.empty(nm)
    # Time-only terms at the step's start, middle and end; the end becomes the next start.
    g0m = np.empty((nm, GEO_MESH_COLS))
    g0b = np.empty((nb, GEO_BEARING_COLS))
    gmm = np.empty((nm, GEO_MESH_COLS))
    gmb = np.empty((nb, GEO_BEARING_COLS))
    g1m = np.empty((nm, GEO_MESH_COLS))
    g1b = np.empty((nb, GEO_BEARING_COLS))
    k1q = np.empty(n)
    k1v = np.empty(n)
    k2q = np.empty(n)
    k2v = np.empty(n)
    k3q = np.empty(n)
    k3v = np.empty(n)
    k4v = np.empty(n)
    qt = np.empty(n)
    vt = np.empty(n)
    cuts = np.empty(cut_capacity(meshes, profile, ripple, h))
    eps = ripple[0]
    wr = ripple[1]
    ia = index_table(springs, bearings, meshes)
    mc = mesh_constants(meshes)
    waves = error_waves(system.mesh_errors)
    errors = waves.freqs.size > 0
    # The constant forces (static input torque, load) scale with the profile's load.
    fv0 = np.empty(force_value.size)
    fvm = np.empty(force_value.size)
    fve = np.empty(force_value.size)
    tau, td, tdd, l0 = profile_clock(step0 * h, profile, eps, wr)
    fv0[:] = force_value * l0
    time_terms(tau, td, meshes, bearings, False, g0m, g0b)
    if errors:
        error_terms(tau, td, waves, g0m)
    tau_e = tau
    le = l0
    for s in range(steps):
        pieces = 0
        if switch:
            tau_b = profile_clock((step0 + s + 1) * h, profile, eps, wr)[0]
            pieces = switching_instants(
                (step0 + s) * h, (step0 + s + 1) * h, tau_e, tau_b, meshes, cuts
            )
        for c in range(pieces + 1):
            if pieces == 0:
                hc = h
                t_mid = (step0 + s + 0.5) * h
                t_end = (step0 + s + 1) * h
            else:
                ta = (step0 + s) * h if c == 0 else cuts[c - 1]
                t_end = cuts[c] if c < pieces else (step0 + s + 1) * h
                hc = t_end - ta
                t_mid = ta + 0.5 * hc
            tau_m, td_m, tdd_m, lm = profile_clock(t_mid, profile, eps, wr)
            tau_e, td_e, tdd_e, le = profile_clock(t_end, profile, eps, wr)
            for j in range(force_value.size):
                fvm[j] = force_value[j] * lm
                fve[j] = force_value[j] * le
            time_terms(tau_m, td_m, meshes, bearings, False, gmm, gmb)
            time_terms(tau_e, td_e, meshes, bearings, False, g1m, g1b)
            if errors:
                error_terms(tau_m, td_m, waves, gmm)
                error_terms(tau_e, td_e, waves, g1m)
            if switch:
                # One stiffness per mesh across the piece: its middle's.
                for j in range(nm):
                    g0m[j, G_K] = gmm[j, G_K]
                    g1m[j, G_K] = gmm[j, G_K]
            state_forces(
                tdd,
                q,
                v,
                mc,
                bearings,
                springs,
                force_dof,
                fv0,
                inertial,
                False,
                g0m,
                g0b,
                f,
                load,
                defl,
                ia,
            )
            if c == 0:
                for j in range(nm):
                    now = abs(defl[j]) > meshes[j, M_BACKLASH]
                    if in_contact[j] and not now:
                        contact_losses[j] += 1
                    in_contact[j] = now
            for i in range(n):
                k1q[i] = v[i]
                k1v[i] = f[i] * inv_mass[i]
                qt[i] = q[i] + 0.5 * hc * k1q[i]
                vt[i] = v[i] + 0.5 * hc * k1v[i]
            state_forces(
                tdd_m,
                qt,
                vt,
                mc,
                bearings,
                springs,
                force_dof,
                fvm,
                inertial,
                False,
                gmm,
                gmb,
                f,
                load,
                defl,
                ia,
            )
            for i in range(n):
                k2q[i] = vt[i]
                k2v[i] = f[i] * inv_mass[i]
                qt[i] = q[i] + 0.5 * hc * k2q[i]
                vt[i] = v[i] + 0.5 * hc * k2v[i]
            state_forces(
                tdd_m,
                qt,
                vt,
                mc,
                bearings,
                springs,
                force_dof,
                fvm,
                inertial,
                False,
                gmm,
                gmb,
                f,
                load,
                defl,
                ia,
            )
            for i in range(n):
                k3q[i] = vt[i]
                k3v[i] = f[i] * inv_mass[i]
                qt[i] = q[i] + hc * k3q[i]
                vt[i] = v[i] + hc * k3v[i]
            state_forces(
                tdd_e,
                qt,
                vt,
                mc,
                bearings,
                springs,
                force_dof,
                fve,
                inertial,
                False,
                g1m,
                g1b,
                f,
                load,
                defl,
                ia,
            )
            for i in range(n):
                k4v[i] = f[i] * inv_mass[i]
                q[i] += hc / 6.0 * (k1q[i] + 2.0 * k2q[i] + 2.0 * k3q[i] + vt[i])
                v[i] += hc / 6.0 * (k1v[i] + 2.0 * k2v[i] + 2.0 * k3v[i] + k4v[i])
            # The end of this piece is the start of the next.
            g0m, g1m = g1m, g0m
            g0b, g1b = g1b, g0b
            fv0, fve = fve, fv0
            tdd = tdd_e
        # Probes and contact bookkeeping at the end of the step; the probes' static parts
        # (the input torque's) scale with the load as the forces do.
        for k in range(probes.shape[0]):
            probes[k, s] = probe_const[k] * le
        for j in range(probe_idx.size):
            d = probe_dof[j]
            probes[probe_idx[j], s] += probe_cq[j] * q[d] + probe_cv[j] * v[d]
