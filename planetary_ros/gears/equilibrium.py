"""Static equilibrium under load: the starting state of every run.

The backlash dead zone is over 100 times wider than the working deflection (0.18 mm
against ~1 um: the rig's 463 N per planet on 4.5e8 N/m), so a run started at rest would fly
through the backlash and ring for seconds. Instead the run starts where every loaded mesh
sits at L = b + F/k: the solve of F(q) = 0 on the mean-stiffness model at t = 0 with every
mesh on its loaded flank, which is linear in q, and with the planets' steady rotation
(their fixed-frame deflection turns with the carrier).

Gear errors larger than the working deflection (a pin position error of a few um, graded
gears: :mod:`.accuracy`) open some meshes even at rest: a planet whose pin sits ahead
carries nothing, and the others share its load. So the mesh forces are piecewise linear
(k (L - b) on the flank, nothing off it) and the static state is found by a damped
semismooth Newton iteration (:func:`static_equilibrium`). An open mesh keeps a vanishing
stiffness (:data:`OPEN_MESH_STIFFNESS` of its own) so a planet with both meshes open still
has a defined rotation (it then rests where both meshes are equally open).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from planetary_ros.gears.dynamics import (
    B_OMEGA,
    B_PLANET,
    M_BACKLASH,
    M_CENTRAL,
    M_DAMP,
    M_KMEAN,
    forces,
    index_table,
)
from planetary_ros.gears.errors import ModelError
from planetary_ros.gears.model import Model

#: Stiffness an open mesh keeps in the static solve, relative to its own [-]: 1e-9 of
#: 5e8 N/m on a few um is a micro-newton, nothing against the ~500 N of a loaded mesh.
OPEN_MESH_STIFFNESS = 1e-9
#: The static state is found when no force or torque of the residual exceeds this share of
#: the largest mesh load [-] (1e-9 of ~500 N: half a micronewton).
RESIDUAL_TOLERANCE = 1e-9
#: L within this of b is on the flank [m] (rounding; a pull of k 1e-12 m is a milli-newton).
FLANK_TOLERANCE_M = 1e-12
#: Newton steps before giving up (a few suffice; a cycling open set would need forever).
MAX_PASSES = 100


@dataclass(frozen=True)
class Equilibrium:
    """The starting state and what it says about the meshes.

    Attributes:
        q, v: displacements and velocities.
        mesh_deflection_m: L of every mesh [m] (b + F/k when loaded).
        mesh_force_n: static force of every mesh [N].
    """

    q: np.ndarray
    v: np.ndarray
    mesh_deflection_m: np.ndarray
    mesh_force_n: np.ndarray


def _residual(
    model: Model,
    q: np.ndarray,
    v: np.ndarray,
    load: np.ndarray,
    deflection: np.ndarray | None = None,
) -> np.ndarray:
    out = np.empty(model.n)
    # The nominal clock at t = 0: tau' = 1 + eps with a drive speed ripple (tau'' = 0).
    forces(
        0.0,
        1.0 + model.ripple[0],
        0.0,
        q,
        v,
        model.system(),
        True,
        out,
        load,
        np.empty(load.size) if deflection is None else deflection,
        index_table(model.springs, model.bearings, model.meshes),
    )
    return out


def steady_velocity(model: Model, q: np.ndarray) -> np.ndarray:
    """Velocities of the steady state: the planets' deflections turn with their carrier."""
    v = np.zeros(model.n)
    for row in model.bearings:
        p = int(row[B_PLANET])
        om = row[B_OMEGA] * (1.0 + model.ripple[0])
        v[p] = -om * q[p + 1]
        v[p + 1] = om * q[p]
    return v


def _solve(model: Model) -> np.ndarray:
    """q of the static problem with every mesh of ``model`` on its loaded flank."""
    n = model.n
    load = np.empty(model.meshes.shape[0])
    q = np.zeros(n)
    # Linear in (q, v(q)): one Newton step is exact; a second cleans rounding.
    for _ in range(2):
        r = _residual(model, q, steady_velocity(model, q), load)
        jac = np.empty((n, n))
        scale = 1e-6
        for k in range(n):
            dq = q.copy()
            dq[k] += scale
            jac[:, k] = (_residual(model, dq, steady_velocity(model, dq), load) - r) / scale
        q = q - np.linalg.solve(jac, r)
    return q


def _with_open(model: Model, open_: np.ndarray) -> Model:
    """``model`` with the ``open_`` meshes' stiffness switched (almost) off (the static
    problem has no mesh damping at all: :func:`_undamped`)."""
    meshes = model.meshes.copy()
    meshes[open_, M_KMEAN] *= OPEN_MESH_STIFFNESS
    return dataclasses.replace(model, meshes=meshes)


def _undamped(model: Model) -> Model:
    """``model`` without mesh damping (the static problem)."""
    meshes = model.meshes.copy()
    meshes[:, M_DAMP] = 0.0
    return dataclasses.replace(model, meshes=meshes)


def _refused(model: Model, open_: np.ndarray) -> bool:
    """Whether the open meshes say the torque flow is wrong rather than the gears
    imperfect: any open mesh of a perfect gear set, or a stage's sun (or ring) meshes all
    open, which leaves the stage without a torque path."""
    if not open_.any():
        return False
    if model.mesh_errors.shape[1] == 0:
        return True
    central = model.meshes[:, M_CENTRAL]
    return any(open_[central == c].all() for c in np.unique(central))


def _state(
    model: Model, q: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(residual, velocity, deflection, open, load) of the true, piecewise problem at ``q``:
    every mesh that ``q`` puts off its loaded flank (L < b) carries (almost) nothing."""
    v = steady_velocity(model, q)
    load = np.empty(model.meshes.shape[0])
    deflection = np.empty(load.size)
    _residual(model, q, v, load, deflection)  # L does not depend on the stiffness
    # An unloaded gear set rests just on its flanks, L = b up to rounding: that is contact.
    open_ = deflection < model.meshes[:, M_BACKLASH] - FLANK_TOLERANCE_M
    r = _residual(_with_open(model, open_), q, v, load, deflection)
    return r, v, deflection, open_, load


def static_equilibrium(model: Model) -> Equilibrium:
    """The loaded static state at t = 0, open meshes (errors beyond the deflection)
    carrying no load.

    A damped semismooth Newton iteration on the piecewise-linear problem: from the state
    with every mesh loaded, each step solves the linear problem of the meshes the current
    state leaves open and moves towards it only as far as the true residual (open meshes
    found again at the new state) falls. Without the damping the open set can cycle: a
    planet on the edge of contact opens, the others take its load and press it back.

    Raises:
        ModelError: a mesh off its loaded flank without gear errors, or with them every
            sun or every ring mesh of a stage (the torque flow is not the one the model
            assumes), or a state that does not settle.
    """
    # Static: no mesh damping. A turning gear error moves L even in the steady state, and its
    # damping force, present on the flank and gone off it, would make the forces jump at
    # L = b, where a planet on the edge of contact then has no consistent state at all.
    model = _undamped(model)
    q = _solve(model)
    r, v, deflection, open_, load = _state(model, q)
    scale = max(float(np.abs(load).max()), 1.0)  # [N]: the residual's size is the loads'
    for _ in range(MAX_PASSES):
        size = float(np.abs(r).max())
        if size <= RESIDUAL_TOLERANCE * scale:
            break
        step = _solve(_with_open(model, open_)) - q
        t = 1.0
        while True:
            trial = _state(model, q + t * step)
            if float(np.abs(trial[0]).max()) < (1 - 1e-4 * t) * size or t < 1e-6:
                break
            t *= 0.5
        q = q + t * step
        r, v, deflection, open_, load = trial
    else:
        raise ModelError(
            f"{model.cfg.source}: operating: the static state does not settle "
            f"(residual {float(np.abs(r).max()):.3g} after {MAX_PASSES} steps)"
        )
    backlash = model.meshes[:, M_BACKLASH]
    if _refused(model, open_):
        worst = int(np.argmin(deflection - backlash))
        raise ModelError(
            f"{model.cfg.source}: operating: the static state leaves mesh {worst} off its "
            "loaded flank (the torque flow this model assumes: sun drives, ring reacts)"
        )
    load[open_] = 0.0
    return Equilibrium(q, v, deflection.copy(), load.copy())
