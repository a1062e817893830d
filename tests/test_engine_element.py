"""The compiled wheel–rail element: its patches are the contact models', its kinematics and body loads are those
written out by hand here, and its errors name the wheel.

References: the contact forces of every loaded slot are compared with :meth:`vtsim.contact.ContactModel.solve`
on the element's own contact inputs (the public API, itself tested against closed forms and published solutions in
test_contact_*.py); the creepages with Kalker's definitions evaluated in the test from the element's contact
points and the body velocities (``xi = v.t_x/V``, ``eta = v.t_y/V``, ``phi = omega.n/V``); the body loads with the
sum of the contact forces and their moments about the centre of gravity.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from engine_support import metro_car_at_rest_state
from vtsim.contact import ContactModel, FrictionModel, FrictionProfile, FrictionZone, Material
import vtsim.engine.fast_element as fe
from vtsim.engine.wheel_rail import WheelRailElement, rotation_from_rotation_vector

MATERIAL = Material(E=2.1e11, nu=0.28)


@pytest.fixture(scope="module")
def metro():
    element, (pos, rot, vel, om), layout, _ = metro_car_at_rest_state()
    # Carry the static state (built on the tangent) into the transition curve, 60 m on, where heading and cant
    # change along the car: each body keeps its pose relative to the track frame at its own arc length.
    s_new = pos[:, 0] + 60.0
    frame = layout.frame(s_new)
    rel = pos.copy()
    rel[:, 0] = 0.0
    pos = frame.origin + np.einsum("bij,bj->bi", frame.rotation, rel)
    rot = np.einsum("bij,bjk->bik", frame.rotation, rot)
    vel = np.einsum("bij,bj->bi", frame.rotation, vel)
    om = np.einsum("bij,bj->bi", frame.rotation, om)
    return element, [pos, rot, vel, om]


def _element(base, contact_model, irregularity=None):
    return WheelRailElement(base.wheels, base.table, contact_model, base.layout, base.nominal_half_spacing,
                            irregularity=irregularity, normal_damping=base.normal_damping)


def _random_states(state, n, seed):
    """Physical perturbations of the static state: lateral shifts up to 7 mm (flange contact), yaw and roll of
    a few mrad, lateral and vertical velocities and spin rates of a rolling car."""
    rng = np.random.default_rng(seed)
    pos, rot, vel, om = state
    nb = pos.shape[0]
    for _ in range(n):
        p = pos.copy()
        p[:, 1] += rng.uniform(-7e-3, 7e-3, nb)
        p[:, 2] += rng.uniform(-1e-4, 0.5e-4, nb)
        theta = np.column_stack([rng.uniform(-2e-3, 2e-3, nb), rng.uniform(-0.5, 0.5, nb),
                                 rng.uniform(-5e-3, 5e-3, nb)])
        r = rotation_from_rotation_vector(theta) @ rot
        v = vel.copy()
        v[:, 1] += rng.uniform(-0.1, 0.1, nb)
        v[:, 2] += rng.uniform(-0.02, 0.02, nb)
        w = om.copy()
        w[:, 1] *= 1.0 + rng.uniform(-3e-3, 3e-3, nb)
        w[:, 2] += rng.uniform(-0.05, 0.05, nb)
        yield p, r, v, w


def _close(a, b, name, rtol=1e-10):
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    scale = max(float(np.max(np.abs(b))) if b.size else 0.0, 1e-300)
    err = np.abs(a - b)
    assert np.all(err <= rtol * (np.abs(b) + scale)), f"{name}: max error {err.max():.3g} (scale {scale:.3g})"


def _check(el, states):
    n_live = 0
    for p, r, v, w in states:
        force, moment = el.evaluate(p, r, v, w)
        last = el.last
        live = last["live"]
        n_live += live.size
        k = last["normal_force"].shape[1]
        wheel = live // k
        # the patches are those of the public contact model on the element's own inputs
        ref = el.contact_model.solve(last.contact_input())
        got = last["patches"]
        for key in ("normal_force", "force_x", "force_y", "spin_moment", "penetration", "semi_axis_a",
                    "semi_axis_b", "peak_pressure", "friction_mean"):
            _close(getattr(got, key), getattr(ref, key), "patch " + key)
        # the transmitted forces are the patch forces scaled by the normal damping's share
        sc = last["scale"].ravel()[live]
        _close(last["force_x"].ravel()[live], ref.force_x * sc, "force_x")
        _close(last["force_y"].ravel()[live], ref.force_y * sc, "force_y")
        # Kalker's creepages of the wheel material at the contact point (hand-written here)
        b = el.wheels.body[wheel]
        n = last["normal_global"].reshape(-1, 3)[live]
        # at the wheel's undeformed surface point: the rail point of the table plus gap times the normal
        gap = last["contact_points"].gap.ravel()[live]
        arm = last["position_global"].reshape(-1, 3)[live] + np.minimum(gap, 0.0)[:, None] * n - p[b]
        vc = v[b] + np.cross(w[b], arm)
        tx_track = last["frame_rotation"][wheel][:, :, 0]
        speed = np.maximum(np.abs(np.einsum("ij,ij->i", v[b], tx_track)), 0.1)
        t_x = tx_track - np.einsum("ij,ij->i", n, tx_track)[:, None] * n
        t_x /= np.linalg.norm(t_x, axis=1)[:, None]
        t_y = np.cross(n, t_x)
        _close(last["creepage_x"].ravel()[live], np.einsum("ij,ij->i", vc, t_x) / speed, "creepage_x")
        _close(last["creepage_y"].ravel()[live], np.einsum("ij,ij->i", vc, t_y) / speed, "creepage_y")
        _close(last["spin"].ravel()[live], np.einsum("ij,ij->i", w[b], n) / speed, "spin")
        # body loads: the sum of the contact forces and of their moments about each body's centre of gravity
        fg = last["force_global"]
        pg = last["position_global"]
        f_ref = np.zeros_like(force)
        m_ref = np.zeros_like(moment)
        for i, body in enumerate(el.wheels.body):
            f_ref[body] += fg[i].sum(axis=0)
            m_ref[body] += (np.cross(pg[i] - p[body], fg[i]) + last["spin_moment"][i][:, None] *
                            last["normal_global"][i]).sum(axis=0)
        _close(force, f_ref, "body force")
        _close(moment, m_ref, "body moment")
    assert n_live > 0  # the states do load the contacts


@pytest.mark.parametrize("normal, tangential, options", [
    ("hertz", "fastsim", {}),
    ("hertz", "fastsim", {"bound": "elliptic"}),
    ("hertz", "polach2005", {"k_A": 0.9, "k_S": 0.4}),
    ("hertz", "kalker_linear", {}),
    ("hertz", "shen_hedrick_elkins", {}),
    ("hertz", "fastrip", {}),
    ("mkp_yaw", "fastrip_yaw", {}),
    ("mkp_yaw", "fastsim", {"bound": "elliptic"}),
    ("kik_piotrowski", "fastrip", {"epsilon": 0.6}),
    ("kik_piotrowski", "polach", {}),
])
def test_element_patches_kinematics_and_loads(metro, normal, tangential, options):
    element, state = metro
    cm = ContactModel(normal, tangential, material=MATERIAL, nx=12, ny=10, friction=0.35, **options)
    _check(_element(element, cm), _random_states(state, 4, seed=1))


@pytest.mark.parametrize("normal, tangential", [("hertz", "fastsim"), ("hertz", "polach"),
                                                ("mkp_yaw", "fastrip_yaw")])
def test_element_per_rail_friction_and_irregularity(metro, normal, tangential):
    """A lubricated gauge corner on the left rail only, a low-adhesion zone and the slip-velocity law on the
    right rail, and random rail irregularities."""
    from vtsim.track.irregularity import TrackIrregularity

    element, state = metro
    left = FrictionModel(mu0=0.35, profile=FrictionProfile.zone(-0.04, -0.02, 0.1, 0.35, 0.004, "smooth"))
    right = FrictionModel(mu0=0.3, slip_A=0.4, slip_B=0.6,
                          profile=FrictionProfile(y=(-0.03, 0.0, 0.02), mu=(0.2, 0.32, 0.3)),
                          zones=(FrictionZone(start=55.0, end=70.0, factor=0.5, ramp=3.0),))
    cm = ContactModel(normal, tangential, material=MATERIAL, nx=10, ny=8, friction=(left, right))
    irr = TrackIrregularity.from_spectra(200.0, "german_low", seed=3, wavelength_band=(2.0, 50.0), outside="zero")
    _check(_element(element, cm, irregularity=irr), _random_states(state, 4, seed=5))


def test_log_vec_is_the_logarithm():
    """The vectorised logarithm of the MKP-YAW influence integrals (fdlibm's algorithm, < 1 ulp) against
    numpy's log, from 1e-300 to 1e300 and close to 1."""
    from vtsim.contact.kik_piotrowski import log_vec

    rng = np.random.default_rng(0)
    x = np.concatenate([np.exp(rng.uniform(-690.0, 690.0, 20000)), 1.0 + rng.uniform(-1e-6, 1e-6, 2000),
                        [1.0, 2.0, 0.5, np.sqrt(0.5), np.sqrt(2.0), 1e-300, 1e300]])
    y = x.copy()
    log_vec(y, x.size, np.empty(x.size, dtype=np.int64), np.empty(2 * x.size))
    ref = np.log(x)
    assert np.all(np.abs(y - ref) <= 4.5e-16 * np.abs(ref) + 1e-300)
    assert y[x.size - 7] == 0.0


def test_warm_start_and_distributions(metro):
    """Repeated evaluations keep the warm start of the track projection (the car moves 4 mm a call); a recording
    evaluation solves the loaded patches again with their distributions, with the same forces."""
    element, state = metro
    el = _element(element, ContactModel("hertz", "fastsim", material=MATERIAL, nx=10, ny=10, friction=0.3))
    p, r, v, w = (x.copy() for x in state)
    for _ in range(5):
        p[:, 0] += 0.004
        el.evaluate(p, r, v, w)
        centre = p[el.wheels.body] + r[el.wheels.body][:, :, 1] * el.wheels.lateral_position[:, None]
        origin, rot = el.track.frame(el._s_guess)
        # the projected point lies in the normal plane of the centreline: one warm-started Newton step leaves
        # about kappa ds^2 (1/400 m^-1 x (4 mm)^2 = 4e-8 m)
        assert np.max(np.abs(np.einsum("ij,ij->i", centre - origin, rot[:, :, 0]))) < 1e-7
    guess = el._s_guess.copy()
    el.evaluate(p, r, v, w)
    forces = el.last["patches"]
    el._s_guess = guess  # the same warm start: the same projection and frames
    el.evaluate(p, r, v, w, distributions=True)
    pset = el.last["patches"]
    assert pset.has_distributions
    _close(pset.force_x, forces.force_x, "force_x")
    # the cell tractions integrate to the patch force
    _close(np.sum(pset.traction_x * pset.area, axis=(1, 2)), pset.force_x, "traction sum", rtol=1e-9)


def test_errors_name_the_wheel(metro):
    element, state = metro
    el = _element(element, ContactModel("hertz", "fastsim", material=MATERIAL, nx=8, ny=8, friction=0.3))
    p, r, v, w = (x.copy() for x in state)
    p[:, 1] += 0.2  # far outside the table's lateral range
    with pytest.raises(ValueError, match=r"wheel .* is outside the contact table \(dy -25\.0 to 25\.0 mm"):
        el.evaluate(p, r, v, w)
    p, r, v, w = (x.copy() for x in state)
    v[:, 1] = np.nan  # live patches with non-finite creepages
    with pytest.raises(ValueError, match="non-finite contact input"):
        el.evaluate(p, r, v, w)


def test_only_contact_tables(metro):
    element, _ = metro

    class DirectGeometry:
        """Stands in for a WheelRailPair: geometry evaluated directly, not from a ContactTable."""

        nominal_height = element.table.nominal_height

    with pytest.raises(ValueError, match="expected a vtsim.geometry.ContactTable"):
        WheelRailElement(element.wheels, DirectGeometry(), element.contact_model, element.layout,
                         element.nominal_half_spacing)


_SOLVE_SCRIPT = """
import json, sys
import numpy as np
from vtsim.contact import ContactInput, ContactModel, Material, hertz_from_force
hz = hertz_from_force(np.array([30e3, 60e3]), 1.0, 0.4, Material())
sy = np.tile(np.linspace(-0.02, 0.02, 81), (2, 1))
inp = ContactInput(penetration=hz.penetration, curvature_x=np.full(2, 1.0), curvature_y=np.full(2, 0.4),
                   creepage_x=np.array([1e-3, -2e-3]), creepage_y=np.array([-5e-4, 1e-3]), spin=np.array([0.3, -0.6]),
                   speed=np.full(2, 15.0), rail_direction=np.array([1.0, -1.0]), strip_y=sy, strip_gap=0.4 * sy ** 2,
                   strip_x0=0.01 * sy, strip_radius=np.full_like(sy, 0.46))
out = {}
for n, t in (("hertz", "fastsim"), ("mkp_yaw", "fastrip_yaw"), ("hertz", "polach")):
    ps = ContactModel(n, t, Material(), nx=6, ny=6, friction=0.3).solve(inp)
    out[n + "+" + t] = [ps.force_x.tolist(), ps.force_y.tolist(), ps.spin_moment.tolist()]
json.dump(out, sys.stdout)
"""


@pytest.mark.parametrize("disable", ["1"])
def test_kernels_run_as_python_with_numba_disabled(disable):
    """``NUMBA_DISABLE_JIT=1`` runs the very same kernels as Python: same forces as the compiled run."""
    env = dict(os.environ, NUMBA_DISABLE_JIT=disable, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    py = subprocess.run([sys.executable, "-c", _SOLVE_SCRIPT], env=env, capture_output=True, text=True, timeout=600)
    assert py.returncode == 0, py.stderr
    env["NUMBA_DISABLE_JIT"] = "0"
    jit = subprocess.run([sys.executable, "-c", _SOLVE_SCRIPT], env=env, capture_output=True, text=True, timeout=600)
    assert jit.returncode == 0, jit.stderr
    a, b = json.loads(py.stdout), json.loads(jit.stdout)
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_allclose(a[key], b[key], rtol=1e-12, atol=1e-9, err_msg=key)


@pytest.mark.parametrize("normal, tangential", [("hertz", "fastsim"), ("mkp_yaw", "fastrip_yaw")])
def test_element_reads_roll_slices_as_the_table(metro, normal, tangential):
    """The compiled element's table lookup with roll slices (the flexible track's table) against
    ``ContactTable.contact_points``, the Python form of the same interpolation, for wheels rolled up to 12 mrad
    relative to the rails: between slices, beyond the last and across the tread-to-flange switch."""
    from vtsim.engine.fast_element import FastElement
    from vtsim.params import load_scenario
    from vtsim.simulation import build_geometry

    _, table = build_geometry(load_scenario("metro_curve_R400_slab"))
    assert table.roll.size > 1
    base, state = metro
    cm = ContactModel(normal, tangential, material=MATERIAL, nx=10, ny=8, friction=0.35)
    el = WheelRailElement(base.wheels, table, cm, base.layout, base.nominal_half_spacing,
                          normal_damping=base.normal_damping)
    fe = FastElement(el)
    side = np.asarray(el.wheels.side, dtype=float)
    rng = np.random.default_rng(11)
    n_between = 0
    for p, r, v, w in _random_states(state, 6, seed=7):
        theta = np.zeros((p.shape[0], 3))
        theta[:, 0] = rng.uniform(-0.012, 0.012, p.shape[0])   # wheelset roll about the track's x axis (nearly)
        r = rotation_from_rotation_vector(theta) @ r
        _, _, last = fe.evaluate(p, r, v, w)
        dy, dz, roll, yaw = (np.asarray(last[k]) for k in ("dy", "dz", "roll", "yaw"))
        ref = table.contact_points(side * dy, dz, side * roll, side * yaw, strips=cm.normal_name != "hertz")
        got = last["contact_points"]
        assert np.array_equal(got.active, ref.active)
        on = ref.active
        for name in ("gap", "y_wheel", "rolling_radius", "contact_angle", "curvature_y"):
            _close(getattr(got, name)[on], getattr(ref, name)[on], name, rtol=1e-12)
        if cm.normal_name != "hertz":
            _close(got.strip_gap[on], ref.strip_gap[on], "strip_gap", rtol=1e-12)
        u = (side * roll - table.roll[0]) / (table.roll[1] - table.roll[0])
        n_between += int(np.count_nonzero((u % 1.0 > 0.05) & (u % 1.0 < 0.95)))
    assert n_between > 20


def test_normal_damping_is_bounded_by_the_elastic_force_at_a_contact_onset(metro):
    """A wheelset lowered onto its rails at 50 mm/s, its height scanned across the contacts' onset in 0.5 um steps.
    The transmitted normal force of each loaded slot is the patch (elastic) force plus the dashpot ``c v_n``
    bounded by that force, so a contact's force starts from zero: with a plain dashpot it jumped at the onset by
    ``c v_n`` = 1e5 N s/m x 0.05 m/s = 5 kN (hand calculation), where the Hertz force of the first micrometre is
    about 0.1 kN."""
    el, (pos, rot, vel, om) = metro
    c = el.normal_damping
    b = int(el.wheels.body[0])
    w0 = 0
    tread = []
    for dz in np.arange(150e-6, 0.0, -0.5e-6):
        p, v = pos.copy(), vel.copy()
        p[b, 2] += dz
        v[b, 2] -= 0.05
        el.evaluate(p, rot, v, om)
        last = el.last
        fn = np.asarray(last["normal_force"])
        tread.append(fn[w0].max())
        # the element's rows of the patch (elastic) force and the approach rate
        patch, visc = last._sc[fe.SC_P_NORMAL_FORCE], c * last._sc[fe.SC_APPROACH_RATE]
        loaded = np.asarray(last["active"]) & (patch > 0)
        assert np.all((fn[loaded] >= 0.0) & (fn[loaded] <= 2.0 * patch[loaded] * (1 + 1e-12)))
        free = loaded & (np.abs(visc) < patch)
        np.testing.assert_allclose(fn[free], patch[free] + visc[free], rtol=1e-12)
    tread = np.array(tread)
    on = int(np.argmax(tread > 0.0))
    assert on > 0 and tread[on - 1] == 0.0 and tread.max() > 10e3     # the scan crosses the onset into contact
    assert np.max(np.diff(tread[on - 1:on + 10])) < 500.0             # no step at the onset (5 kN before)
