"""The nonlinear two-stage model: equilibrium, power balance, the tuning law in its spectra
(the paper's Figs. 10-12), energy, convergence under step refinement, modal structure, streaming."""

import dataclasses

import numpy as np
import pytest
import yaml

from planetary_ros.gears.config import from_dict, load_config
from planetary_ros.gears.dynamics import (
    B_C,
    B_OMEGA,
    M_BACKLASH,
    M_CENTRAL,
    M_DAMP,
    M_KPP,
    M_OMEGA,
    M_PLANET,
    S_C,
    Contact,
    ProbeTable,
    integrate_block,
)
from planetary_ros.gears.equilibrium import static_equilibrium
from planetary_ros.gears.model import assemble
from planetary_ros.gears.modes import natural_modes, stiffness_matrix
from planetary_ros.gears.phasing import law, translational_lines_hz
from planetary_ros.gears.presets import accuracy_grade, measured_like
from planetary_ros.gears.profile import ramp
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.gears.simulator import Simulator
from tests.helpers.gear_signals import line_amplitude, record

#: Harmonics 1..5 of each mesh frequency, as the paper's figures show them.
HARMONICS = 5

BUNDLED = ["model1", "model2", "model3", "rig"]


@pytest.mark.parametrize("name", BUNDLED)
def test_static_equilibrium_carries_the_static_mesh_loads(name):
    model = assemble(load_config(name))
    eq = static_equilibrium(model)
    n_sun = model.meshes[:, M_DAMP].size // 2
    for i, sk in enumerate(model.kin.stages):
        rows = [
            j for j in range(n_sun * 2) if int(model.meshes[j, 0]) == model.dofs.member(i, "sun")
        ]
        ring = [
            j for j in range(n_sun * 2) if int(model.meshes[j, 0]) == model.dofs.member(i, "ring")
        ]
        np.testing.assert_allclose(eq.mesh_force_n[rows], sk.sun_mesh_force_n, rtol=0.02)
        np.testing.assert_allclose(eq.mesh_force_n[ring], sk.ring_mesh_force_n, rtol=0.02)
    assert np.all(eq.mesh_deflection_m > model.meshes[:, M_BACKLASH])


def test_steady_power_balance_input_against_output():
    sim, data, _ = record("rig")
    names = [c.name for c in sim.channels]
    kin = sim.model.kin
    p_in = data[names.index("input_torque")].mean() * 2 * np.pi * kin.input_hz
    p_out = data[names.index("output_torque")].mean() * 2 * np.pi * kin.output_hz
    assert p_in == pytest.approx(p_out, rel=0.01)
    assert p_in == pytest.approx(kin.input_power_w, rel=0.01)


def _law_table(name: str, channel_suffix: str, substeps: int = 2):
    """{(member, class, family, l): amplitude} from the simulated reference channels."""
    sim, data, _ = record(name, substeps)
    fs = sim.sensors.sample_rate_hz
    names = [c.name for c in sim.channels]
    kin = sim.model.kin
    cfg = sim.cfg
    table = {}
    for member in ("sun1", "sun2"):
        x = data[names.index(f"{member}_{channel_suffix}")] if channel_suffix else None
        theta = data[names.index(f"{member}_theta")]
        for e in law(cfg, HARMONICS):
            sk, stage = kin.stages[e.stage - 1], cfg.stages[e.stage - 1]
            f_line = e.harmonic * sk.mesh_hz
            # Both fixed-frame lines for translation (one of them carries a TE harmonic).
            sides = [f_line + sk.carrier_hz, abs(f_line - sk.carrier_hz)]
            if x is not None:
                table[(member, "T", e.stage, e.harmonic)] = (
                    e.translational,
                    max(line_amplitude(x, fs, f) for f in sides),
                )
            table[(member, "R", e.stage, e.harmonic)] = (
                e.rotational,
                line_amplitude(theta, fs, f_line),
            )
            assert len(
                translational_lines_hz(e.harmonic, sk.mesh_hz, sk.carrier_hz, e.k, stage.planets)
            ) == (1 if e.translational == "TE" else 0)
    return table


def _check_40db(table, table_base_radius):
    for (member, cls, family, harmonic), (predicted, amp) in table.items():
        if predicted in ("TE", "RE"):
            continue
        same = [
            a
            for (m, c, f, _), (p, a) in table.items()
            if (m, c, f) == (member, cls, family) and p in ("TE", "RE")
        ]
        channel = [
            a
            for (m, c, _, _), (p, a) in table.items()
            if (m, c) == (member, cls) and p in ("TE", "RE")
        ]
        if same or channel:
            ref = max(same) if same else max(channel)
        else:
            # No excited translation at all (both stages in phase): hold it against the
            # member's excited torsion seen at its base circle, r_b theta.
            rotational = [
                a for (m, c, _, _), (p, a) in table.items() if (m, c) == (member, "R") and p == "RE"
            ]
            ref = table_base_radius[member] * max(rotational)
        level = 20 * np.log10(amp / ref)
        assert level <= -40, f"{member} {cls} family {family} l={harmonic}: {level:.1f} dB"


@pytest.mark.parametrize("name", BUNDLED)
def test_suppressed_harmonics_are_40_db_below_excited_ones(name):
    cfg = load_config(name)
    radii = {f"sun{i + 1}": s.base_radius_m("sun") for i, s in enumerate(cfg.stages)}
    _check_40db(_law_table(name, "x"), radii)


def _acc_levels(name: str) -> dict:
    """{(family, l): (predicted, amplitude)} of sun 1's housing accelerometer, x."""
    sim, data, _ = record(name)
    acc = data[[c.name for c in sim.channels].index("sun1_acc_x")]
    fs = sim.sensors.sample_rate_hz
    levels = {}
    for e in law(sim.cfg, HARMONICS):
        sk = sim.model.kin.stages[e.stage - 1]
        f = e.harmonic * sk.mesh_hz
        sides = (f + sk.carrier_hz, abs(f - sk.carrier_hz))
        levels[(e.stage, e.harmonic)] = (
            e.translational,
            max(line_amplitude(acc, fs, x) for x in sides),
        )
    return levels


@pytest.mark.parametrize("name", BUNDLED)
def test_housing_accelerometers_show_the_same_law(name):
    levels = _acc_levels(name)
    excited = [a for p, a in levels.values() if p == "TE"]
    suppressed = [a for p, a in levels.values() if p == "TS"]
    if not excited:
        # Both stages in phase (model 2): nothing excites translation; hold its lines
        # against model 1's excited ones, same rig, same sensor.
        excited = [a for p, a in _acc_levels("model1").values() if p == "TE"]
    assert 20 * np.log10(max(suppressed) / max(excited)) <= -40


def test_translational_te_line_sits_on_the_side_the_law_names():
    sim, data, _ = record("rig")
    names = [c.name for c in sim.channels]
    fs = sim.sensors.sample_rate_hz
    x = data[names.index("sun1_x")]
    sk = sim.model.kin.stages[0]
    for e in law(sim.cfg, HARMONICS):
        if e.stage != 1 or e.translational != "TE":
            continue
        (named,) = translational_lines_hz(e.harmonic, sk.mesh_hz, sk.carrier_hz, e.k, 4)
        other = 2 * e.harmonic * sk.mesh_hz - named
        assert line_amplitude(x, fs, named) > 30 * line_amplitude(x, fs, other)


def test_harmonic_amplitudes_converge_under_step_refinement():
    coarse = _law_table("rig", "x", substeps=2)
    fine = _law_table("rig", "x", substeps=8)
    for key, (predicted, amp) in coarse.items():
        if predicted in ("TE", "RE"):
            assert amp == pytest.approx(fine[key][1], rel=0.01), key


def _conservative(model):
    """The model with no damping, constant stiffness, no backlash, at zero speed."""
    model.meshes[:, M_OMEGA] = 0.0
    model.meshes[:, M_DAMP] = 0.0
    model.meshes[:, M_KPP] = 0.0
    model.meshes[:, M_BACKLASH] = 0.0
    model.bearings[:, B_OMEGA] = 0.0
    model.bearings[:, B_C] = 0.0
    model.springs[:, S_C] = 0.0
    return model


@pytest.mark.parametrize("switch", [False, True], ids=["rk4", "rk4-switch"])
def test_energy_is_conserved_without_damping_and_parametric_terms(switch):
    # rk4-switch still cuts its steps at the (now equal) stiffness switches: the pieces
    # must conserve energy as the whole steps do.
    model = _conservative(assemble(load_config("rig")))
    k = stiffness_matrix(model)
    f_ext = np.zeros(model.n)
    f_ext[model.force_dof] = model.force_value
    q_eq = np.linalg.solve(k, f_ext)
    # Release from the static deflection under 1.5 times the load.
    q = np.linalg.solve(k, 1.5 * f_ext)
    v = np.zeros(model.n)

    def energy(q, v):
        dq = q - q_eq
        return 0.5 * v @ (model.mass * v) + 0.5 * dq @ k @ dq

    e0 = energy(q, v)
    # A step well under the default: RK4's own loss on the highest (6 kHz) modes scales
    # as h^4 and must not hide a non-conservative force.
    h = 1.0 / 409600
    steps = 4096
    empty = np.zeros(0, dtype=np.int64)
    none = ProbeTable(empty, empty, np.zeros(0), np.zeros(0), np.zeros(0))
    probes = np.zeros((0, steps))
    contact = Contact(
        np.ones(model.meshes.shape[0], dtype=np.bool_),
        np.zeros(model.meshes.shape[0], dtype=np.int64),
    )
    worst = 0.0
    for block in range(100):  # 1 s
        integrate_block(
            block * steps, h, steps, q, v, model.system(), none, probes, contact, switch
        )
        worst = max(worst, abs(energy(q, v) - e0) / e0)
    assert worst < 1e-6


def test_stiffness_matrix_is_symmetric_and_positive_definite():
    model = assemble(load_config("rig"))
    k = stiffness_matrix(model)
    raw_asym = np.abs(k - k.T).max() / np.abs(k).max()
    assert raw_asym < 1e-9
    assert np.linalg.eigvalsh(k).min() > 0  # drive and supports ground every rigid motion


def _one_stage(planets: int, zs: int, zr: int, zp: int):
    raw = yaml.safe_load(load_config("rig").to_yaml())
    raw["stages"] = raw["stages"][:1]
    raw["stages"][0].update(planets=planets)
    raw["stages"][0]["sun"]["teeth"] = zs
    raw["stages"][0]["ring"]["teeth"] = zr
    raw["stages"][0]["planet"]["teeth"] = zp
    del raw["shafts"]
    return from_dict(raw, f"one-stage N={planets}")


@pytest.mark.parametrize(
    ("planets", "zs", "zr", "zp"), [(3, 27, 75, 24), (4, 27, 77, 25), (5, 25, 75, 25)]
)
def test_modal_multiplicities_follow_the_cyclic_structure(planets, zs, zr, zp):
    modes = natural_modes(_one_stage(planets, zs, zr, zp))
    kinds = {}
    for m in modes:
        kinds.setdefault(m.type, []).append(m.multiplicity)
    assert "mixed" not in kinds
    assert set(kinds["rotational"]) == {1}
    assert set(kinds["translational"]) == {2}
    # 3 (N + 3) dofs plus the load rotor: 6 + 1 rotational, 6 translational pairs,
    # 3 planet frequencies of multiplicity N - 3.
    assert len(kinds["rotational"]) == 7
    assert len(kinds["translational"]) == 12
    if planets >= 4:
        assert len(kinds["planet"]) == 3 * (planets - 3)
        assert set(kinds["planet"]) == {planets - 3}
    else:
        assert "planet" not in kinds


def test_two_stage_modal_structure():
    modes = natural_modes(load_config("rig"))
    kinds = {}
    for m in modes:
        kinds.setdefault(m.type, []).append(m)
    assert len(kinds["rotational"]) == 13
    assert len(kinds["translational"]) == 24 and {
        m.multiplicity for m in kinds["translational"]
    } == {2}
    assert sorted(m.stage for m in kinds["planet"]) == [1, 1, 1, 2, 2, 2]


@pytest.mark.parametrize("integrator", ["rk4-switch", "rk4"])
@pytest.mark.parametrize("run", ["constant", "ramp, measured-like"])
def test_blocks_stream_identically_whatever_their_size(integrator, run):
    # The second run moves the clock off model time (a ramp and the drive's ripple) and
    # adds gear errors and noise: what each block carries over to the next.
    cfg = load_config("model2")
    sensors, kwargs = SensorConfig(integrator=integrator), {}
    if run != "constant":
        settings = measured_like(0)
        sensors = dataclasses.replace(settings.sensors, integrator=integrator)
        rpm = cfg.operating.input_speed_rpm
        kwargs = {
            "imperfections": settings.imperfections,
            "profile": ramp(rpm, 2 * rpm, 0.03, cfg.operating.load_torque_nm),
        }
    a = Simulator(cfg, sensors, settle_s=0.05, **kwargs)
    b = Simulator(cfg, sensors, settle_s=0.05, **kwargs)
    one = a.next_block(1000)
    parts = [b.next_block(n) for n in (1, 99, 250, 650)]
    np.testing.assert_allclose(
        np.concatenate([p.data for p in parts], axis=1), one.data, rtol=0, atol=0
    )
    assert parts[0].start_s == 0.0
    assert parts[1].start_s == pytest.approx(1 / 25600)
    ticks = np.concatenate([np.concatenate([e.ticks for e in p.encoders[:1]]) for p in parts])
    np.testing.assert_array_equal(ticks, one.encoders[0].ticks)
    assert [p.encoders[0].first_edge_index for p in parts][1] == parts[0].encoders[
        0
    ].first_edge_index + parts[0].encoders[0].ticks.size


def test_encoder_edges_give_the_shaft_speed():
    sim, _, blocks = record("rig")
    kin = sim.model.kin
    for shaft, speed in (("input", kin.input_hz), ("output", kin.output_hz)):
        ticks = np.concatenate([e.ticks for b in blocks for e in b.encoders if e.shaft == shaft])
        assert np.all(np.diff(ticks.astype(np.int64)) > 0)
        edges_per_rev = 1024 * 4
        measured = (ticks.size - 1) / edges_per_rev / ((int(ticks[-1]) - int(ticks[0])) / 80e6)
        assert measured == pytest.approx(speed, rel=1e-5)


def _mesh_deflections(model, q: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(L, b): the deflection L of every mesh (rows) in every state (columns of ``q``, at
    times ``t``) and each mesh's half backlash b, from docs/model.md's formulas and the
    config rather than the compiled forces. Sun-planet L = d_s.(u_s - u_p) + r_bs theta_s +
    r_bp theta_p, d_s = (-sin(psi - a), cos(psi - a)); ring-planet L = d_r.(u_r - u_p) +
    r_br theta_r - r_bp theta_p, d_r with psi + a; psi the planet's angle, turning with its
    carrier; plus the transmission error of the drawn gear errors."""
    cfg, dofs = model.cfg, model.dofs
    out = np.empty((model.meshes.shape[0], t.size))
    backlash = np.empty(model.meshes.shape[0])
    for j, row in enumerate(model.meshes):
        c, p = int(row[M_CENTRAL]), int(row[M_PLANET])
        (i, n), kind = next(
            ((i, n), kind)
            for i, stage in enumerate(cfg.stages)
            for n in range(stage.planets)
            for kind in ("sun", "ring")
            if dofs.planet(i, n) == p and dofs.member(i, kind) == c
        )
        stage = cfg.stages[i]
        alpha = stage.pressure_angle_rad
        psi = 2 * np.pi * n / stage.planets + 2 * np.pi * model.kin.stages[i].carrier_hz * t
        angle = psi - alpha if kind == "sun" else psi + alpha
        sign = 1.0 if kind == "sun" else -1.0
        backlash[j] = (stage.sun_mesh if kind == "sun" else stage.ring_mesh).half_backlash_m
        out[j] = (
            -np.sin(angle) * (q[c] - q[p])
            + np.cos(angle) * (q[c + 1] - q[p + 1])
            + stage.base_radius_m(kind) * q[c + 2]
            + sign * stage.base_radius_m("planet") * q[p + 2]
        )
        for a, w, phi in model.mesh_errors[j]:
            out[j] += a * np.sin(w * t + phi)
    return out, backlash


def test_contact_losses_are_counted_per_mesh():
    """The rig with ISO 1328 class 6 gears loses contact hundreds of times in a tenth of a
    second (errors of several um against ~1 um of working deflection). A loss is a mesh in
    contact (|L| > b) at one step's start and in the backlash dead zone (|L| <= b) at the
    next, counted from output time 0 (the settle before it is not the run). Here every
    step's state of the same run is recorded, L recomputed from it by the documented
    formulas and the exits counted per mesh: the simulator's counts must be these. They are
    compared exactly, bar step starts with |L| within 1e-15 m of b, where the two sums'
    rounding (~1e-19 m) could decide differently; L moves by ~1e-9 m a step, so there are
    none in practice."""
    cfg = load_config("rig")
    settings = accuracy_grade(6, seed=7)
    settle_s, samples = 0.02, 2560
    sim = Simulator(cfg, settings.sensors, settle_s=settle_s, imperfections=settings.imperfections)
    losses = sim.next_block(samples).contact_losses
    # The same run from its static state, every state recorded (time counts in whole
    # steps: any cut of the run into blocks gives the same numbers).
    ref = Simulator(cfg, settings.sensors, settle_s=0.0, imperfections=settings.imperfections)
    model = ref.model
    assert not np.any(model.ripple) and ref.profile is None  # tau = t
    sub = ref.sensors.substeps
    settle_steps = round(settle_s * ref.sensors.sample_rate_hz) * sub
    steps = settle_steps + samples * sub
    n = model.n
    every_dof = ProbeTable(np.arange(n), np.arange(n), np.ones(n), np.zeros(n), np.zeros(n))
    q, v = ref.q.copy(), ref.v.copy()
    ends = np.empty((n, steps))
    integrate_block(
        0,
        ref.h,
        steps,
        q,
        v,
        model.system(),
        every_dof,
        ends,
        Contact(ref.in_contact.copy(), np.zeros(model.meshes.shape[0], np.int64)),
        ref.sensors.integrator == "rk4-switch",
    )
    starts = np.column_stack([ref.q, ends[:, :-1]])  # the state at each step's start
    deflection, backlash = _mesh_deflections(model, starts, np.arange(steps) * ref.h)
    margin = np.abs(deflection) - backlash[:, None]
    in_contact = margin > 0
    left = in_contact[:, settle_steps - 1 : -1] & ~in_contact[:, settle_steps:]
    want = left.sum(axis=1)
    unsure = (np.abs(margin[:, settle_steps - 1 :]) < 1e-15).sum(axis=1)
    assert losses.shape == (16,)
    assert want.sum() > 300, want  # the run does lose contact
    assert np.all(np.abs(losses - want) <= unsure), (losses.tolist(), want.tolist())


def test_an_unloaded_rig_starts_and_runs():
    """With no load the gear set carries nothing. It starts resting on its loaded flanks
    with the backlash just taken up (every mesh at L = b, no mesh force: equilibrium.py),
    and runs at the set speed near that state, the output shaft carrying the load's torque
    (none) and the drive next to none. Not quite none: the carriers sit turned by a
    backlash's worth (2.6e-3 and 4.3e-3 rad), and the planets' centripetal forces, acting
    at the nominal pins, then turn them (about N m_p R^2 Omega_c^2 theta_c, 0.6 N m at the
    input); so the input torque is held within 1 % of the rated one, the tolerance of the
    power balance under load."""
    rated = load_config("rig")
    raw = yaml.safe_load(rated.to_yaml())
    raw["operating"]["load_torque_nm"] = 0.0
    cfg = from_dict(raw, "no load")
    sim = Simulator(cfg)
    model = sim.model
    backlash = model.meshes[:, M_BACKLASH]
    rated_kin = assemble(rated).kin
    # Starts: on the flanks, unloaded.
    eq = static_equilibrium(model)
    np.testing.assert_allclose(eq.mesh_deflection_m, backlash, rtol=0, atol=1e-15)
    least_rated_load = min(min(s.sun_mesh_force_n, s.ring_mesh_force_n) for s in rated_kin.stages)
    assert np.abs(eq.mesh_force_n).max() < 1e-9 * least_rated_load
    assert model.kin.input_torque_nm == 0.0
    # Runs: 0.2 s after the settle.
    blocks = [sim.next_block(2560) for _ in range(2)]
    data = np.concatenate([b.data for b in blocks], axis=1)
    names = [c.name for c in sim.channels]

    def channel(name):
        return data[names.index(name)]

    assert np.all(np.isfinite(data))
    for shaft, speed in (("input", model.kin.input_hz), ("output", model.kin.output_hz)):
        ticks = np.concatenate([e.ticks for b in blocks for e in b.encoders if e.shaft == shaft])
        seconds = (int(ticks[-1]) - int(ticks[0])) / 80e6
        assert (ticks.size - 1) / 4096 / seconds == pytest.approx(speed, rel=1e-5), shaft
    assert abs(channel("output_torque").mean()) < 1e-3
    assert abs(channel("input_torque").mean()) < 0.01 * rated_kin.input_torque_nm
    # Near the static state: the central members neither move off their centres by more
    # than a tenth of a micron (the loaded working deflection is ~1 um) nor turn by more
    # than a tenth of the backlash along their lines of action.
    for i, stage in enumerate(cfg.stages):
        for member in ("sun", "ring", "carrier"):
            d = model.dofs.member(i, member)
            name = f"{member}{i + 1}"
            for axis in ("x", "y"):
                assert np.abs(channel(f"{name}_{axis}")).max() < 1e-7, (name, axis)
            radius = stage.center_distance_m if member == "carrier" else stage.base_radius_m(member)
            turned = np.abs(channel(f"{name}_theta") - eq.q[d + 2]).max() * radius
            assert turned < 0.1 * backlash.min(), (name, turned)
