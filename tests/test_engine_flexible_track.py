"""The vehicle on flexible track: the engine's coupling of the wheel–rail element to the track window.

Reference values: the beam on an elastic foundation (Hetenyi, Beams on elastic foundation, 1946; the rail's
deflection under a point load F is w(x) = F beta / (2 k) exp(-beta x) (cos beta x + sin beta x), beta = (k / 4 E I)^(1/4)),
superposed over the wheels; and the vehicle's static wheel loads (statics, a hand-checkable sum of weights).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vtsim.engine.assemble import TrackWindow
from vtsim.params import load_scenario
from vtsim.simulation import simulate
from vtsim.vehicle.build import build_topology

from engine_support import compare_force_function_paths, coordinate_step

TANGENT = ('[layout]\nsections = [{ kind = "tangent", length = "200 m" }]\n')


def _scenario(tmp_path, track, speed="60 km/h", name="flex.toml"):
    path = tmp_path / name
    path.write_text(f'vehicle = "metro_b"\ntrack = "{track}"\nspeed = "{speed}"\n' + TANGENT +
                    '[contact]\nnormal = "hertz"\ntangential = "fastsim"\n'
                    '[run]\ndistance = "100 m"\npreset = "fast"\n[output]\nplots = false\n')
    return load_scenario(path)


def _winkler_deflection(track, loads, x):
    """Rail deflection (m, down positive) under each of the loads (N) at positions x (m): continuous Winkler
    foundation with the rail seat's pad and ballast springs in series, spread over the sleeper spacing."""
    st = track.structure
    k_seat = 1.0 / (1.0 / st.pad.stiffness + 1.0 / st.ballast.stiffness)
    k = k_seat / st.sleeper.spacing
    ei = track.rail.youngs_modulus * track.rail.second_moment_vertical
    beta = (k / (4.0 * ei)) ** 0.25
    d = np.abs(x[:, None] - x[None, :]) * beta
    influence = np.exp(-d) * (np.cos(d) + np.sin(d))
    return influence @ loads * beta / (2.0 * k), beta


@pytest.fixture(scope="module")
def ballast_run(tmp_path_factory):
    sc = _scenario(tmp_path_factory.mktemp("ballast"), "ballast_uic54")
    return sc, simulate(sc, duration=0.3)


def test_static_rail_deflection_matches_the_beam_on_elastic_foundation(ballast_run):
    sc, r = ballast_run
    assert r.metadata["status"] == "completed", r.metadata["failure"]
    topo = build_topology(sc.vehicle)
    names = [b.name for b in topo.bodies]
    x = np.array([topo.bodies[names.index(w.body)].position[0] for w in topo.wheels])
    side = np.array([w.side for w in topo.wheels])
    q_static = np.asarray(r.metadata["static_wheel_load"])
    w_rail = -np.asarray(r.channels["track.rail_vertical"])          # down positive
    for s in (1, -1):
        mine = side == s
        expected, beta = _winkler_deflection(sc.track, q_static[mine], x[mine])
        # at t = 0 (the static solution) and averaged over the run (the dynamic equilibrium on smooth track); the
        # discrete sleepers at 0.6 m (beta * 0.6 = 0.83) make the rail 1-2 % softer or stiffer depending on where
        # the wheel stands relative to a sleeper
        np.testing.assert_allclose(w_rail[0, mine], expected, rtol=0.03)
        np.testing.assert_allclose(w_rail[len(w_rail) // 2:, mine].mean(axis=0), expected, rtol=0.03)
    assert 0.3e-3 < expected.max() < 1.5e-3                              # about 0.5 mm


def test_wheel_loads_stay_at_their_static_values_on_smooth_flexible_track(ballast_run):
    _, r = ballast_run
    q = np.asarray(r.channels["wheel.Q"])
    q_static = np.asarray(r.metadata["static_wheel_load"])
    # the mean load of every wheel: its share of the car's weight (statics)
    np.testing.assert_allclose(q.mean(axis=0), q_static, rtol=0.01)
    # the window moved on several times during the run (1.2 m shifts at 16.7 m/s) without a jump in the loads
    # (after the first 20 ms: the rail starts from its static shape, at rest under a moving load)
    assert r.metadata["track_window"]["shifts"] >= 3
    t = np.asarray(r.time)
    steady = t[1:] > 0.02
    assert np.max(np.abs(np.diff(q, axis=0))[steady]) < 0.02 * q_static.max()


def test_rail_support_forces_carry_the_wheel_loads(ballast_run):
    sc, r = ballast_run
    # the pad under each wheel carries a share of its load: less than all of it (the rail spreads it over
    # several sleepers, beta * 0.6 m = 0.83) and more than a fifth
    f = np.asarray(r.channels["track.support_force_vertical"])
    q_static = np.asarray(r.metadata["static_wheel_load"])
    share = np.abs(f[0]) / q_static
    assert np.all(share > 0.2) and np.all(share < 0.8)


def test_window_length_does_not_change_the_contact_forces(tmp_path):
    # the slab track's supports and joints stand at the same track positions in both windows; its ends, 6 or 12 m
    # beyond the outer wheels, must not show in the wheel loads (measured over 1 s: within 0.01 N)
    sc = _scenario(tmp_path, "slab_floating")
    short = simulate(sc, duration=0.2, window=TrackWindow(margin_behind=6.0, margin_ahead=6.0))
    long = simulate(sc, duration=0.2, window=TrackWindow(margin_behind=12.0, margin_ahead=12.0))
    assert short.metadata["track_window"]["length"] < long.metadata["track_window"]["length"]
    q1, q2 = np.asarray(short.channels["wheel.Q"]), np.asarray(long.channels["wheel.Q"])
    q_static = np.asarray(short.metadata["static_wheel_load"])
    assert np.max(np.abs(q1 - q2)) < 0.005 * q_static.max()
    y1, y2 = np.asarray(short.channels["wheel.Y"]), np.asarray(long.channels["wheel.Y"])
    assert np.max(np.abs(y1 - y2)) < 0.005 * q_static.max()


def _turn_about(axis, angle):
    """Rotation matrix of ``angle`` about the unit vector ``axis`` (Rodrigues)."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * k @ k


@pytest.mark.parametrize("phi", [0.004, -0.01])
def test_contact_normals_and_forces_turn_with_a_rolled_rail(phi):
    """A rigid rotation about the track's x axis changes no contact: roll both rails of every wheelset by phi (the
    element's rail offsets, as a flexible track hands them over) and turn the wheelsets with them about their
    centres (their poses and velocities), so that each wheel's pose relative to its rail is what it was. The
    normal forces must then be the same and the contact normals, points and forces turn by phi with the rails.
    (Before the fix the element left the table's normals in the rolled rail's frame: the normal of every contact
    was phi off and the force of a 50 kN wheel about 0.5 kN off at 10 mrad.)"""
    from engine_support import metro_car_at_rest_state
    from vtsim.engine.fast_element import IRR_DY, IRR_DZ, IRR_ROLL, N_IRR, FastElement

    element, (pos, rot, vel, om), layout, _ = metro_car_at_rest_state()
    fe = FastElement(element)
    body, lateral = fe.w_body, fe.w_f[:, 1]
    _, _, last0 = fe.evaluate(pos, rot, vel, om)
    n0, f0, p0 = (np.array(last0[k]) for k in ("normal_global", "force_global", "position_global"))
    fn0 = np.array(last0["normal_force"])
    assert np.count_nonzero(fn0 > 0) >= 8
    frame = layout.frame(pos[:, 0])
    rot1, vel1, om1 = rot.copy(), vel.copy(), om.copy()
    turn = {}
    for b in np.unique(body):
        R = turn[b] = _turn_about(frame.rotation[b][:, 0], phi)
        rot1[b], vel1[b], om1[b] = R @ rot[b], R @ vel[b], R @ om[b]
    delta = np.zeros((N_IRR, fe.n_wheels))
    delta[IRR_ROLL] = phi
    delta[IRR_DY] = lateral * (math.cos(phi) - 1.0)       # the wheel's reference point turned about the centre
    delta[IRR_DZ] = lateral * math.sin(phi)
    _, _, last1 = fe.evaluate(pos, rot1, vel1, om1, offset_delta=delta)
    for key in ("dy", "dz", "roll", "yaw"):
        np.testing.assert_allclose(last1[key], last0[key], atol=1e-12)
    np.testing.assert_allclose(last1["normal_force"], fn0, rtol=1e-9, atol=1e-6)
    n1, f1, p1 = (np.array(last1[k]) for k in ("normal_global", "force_global", "position_global"))
    for w in range(fe.n_wheels):
        R, c, on = turn[body[w]], pos[body[w]], fn0[w] > 0
        np.testing.assert_allclose(n1[w][on], n0[w][on] @ R.T, atol=1e-12)
        np.testing.assert_allclose(p1[w][on] - c, (p0[w][on] - c) @ R.T, atol=1e-12)
        np.testing.assert_allclose(f1[w], f0[w] @ R.T, atol=1e-6 * np.abs(f0).max())


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="known failure: the mean wheel loads in the circle agree (within 0.2 kN), "
                   "the lateral forces do not: Y of the leading outer wheel 16.4 kN on slab track against 17.5 kN on "
                   "rigid track, other wheels up to 2.4 kN apart (ws2.right, against 2.15 kN allowed); the rails "
                   "roll by 5-9 mrad on the assumed fastener roll stiffness, and with it x3 and x10 the largest "
                   "difference falls to 1.10 and 0.56 kN (docs/engine.md, Known limits)")
def test_curving_forces_on_slab_track_agree_with_rigid_track():
    """The metro car through R = 400 m (Yang et al. 2022): the quasi-static curving forces in the circle hardly
    depend on the track's flexibility (its rails deflect by about a millimetre under a 50 kN wheel and a fraction
    of a millimetre laterally)."""
    slab = simulate(load_scenario("metro_curve_R400_slab"), duration=12.0)
    rigid = simulate(load_scenario("metro_curve_R400"), duration=12.0)
    for r in (slab, rigid):
        assert r.metadata["status"] == "completed", r.metadata["failure"]
    d_s, d_r = np.asarray(slab.channels["distance"]), np.asarray(rigid.channels["distance"])
    # the leading wheelset is 13 m ahead of the distance reference: its circle is at 95-245 m of track
    window = lambda d: (d > 110.0) & (d < 180.0)  # noqa: E731
    for key in ("wheel.Q", "wheel.Y"):
        a = np.asarray(slab.channels[key])[window(d_s)].mean(axis=0)
        b = np.asarray(rigid.channels[key])[window(d_r)].mean(axis=0)
        scale = np.max(np.abs(np.asarray(rigid.channels["wheel.Q"])))
        np.testing.assert_allclose(a, b, atol=0.03 * scale)


def test_flexible_track_takes_its_spectral_radius_unless_one_is_set(tmp_path):
    from vtsim.params.schemas_scenario import (DEFAULT_NEWTON_TOLERANCE, DEFAULT_SPECTRAL_RADIUS,
                                               FLEXIBLE_TRACK_SPECTRAL_RADIUS)
    from vtsim.simulation import _solver_settings

    for track in ("slab_floating", "ballast_uic54"):
        settings = _solver_settings(_scenario(tmp_path, track))
        assert settings.spectral_radius == FLEXIBLE_TRACK_SPECTRAL_RADIUS
        assert settings.newton_tolerance == DEFAULT_NEWTON_TOLERANCE
    assert _solver_settings(_scenario(tmp_path, "rigid_cn60")).spectral_radius == DEFAULT_SPECTRAL_RADIUS
    sc = _scenario(tmp_path, "slab_floating")
    sc = sc.with_settings(run=sc.settings.run.replace(spectral_radius=0.8))
    assert _solver_settings(sc).spectral_radius == 0.8


def test_flexible_track_runs_exudyn_at_its_spectral_radius(ballast_run):
    from vtsim.params.schemas_scenario import FLEXIBLE_TRACK_SPECTRAL_RADIUS

    _, r = ballast_run
    # what Exudyn's solver ran with (read from its settings during the run), and the track's own method
    assert r.metadata["solver_used"]["spectral_radius"] == pytest.approx(FLEXIBLE_TRACK_SPECTRAL_RADIUS)
    assert r.metadata["solver"]["spectral_radius"] == pytest.approx(FLEXIBLE_TRACK_SPECTRAL_RADIUS)


SHORT_CURVE = ('[layout]\ndirection = "left"\nsections = [{ kind = "tangent", length = "14 m" }, '
               '{ kind = "transition", length = "20 m" }, '
               '{ kind = "curve", length = "150 m", radius = "400 m", cant = "105 mm" }, '
               '{ kind = "transition", length = "45 m" }, { kind = "tangent", length = "100 m" }]\n')


@pytest.mark.slow
def test_quasi_static_curving_on_slab_track_is_converged_at_the_fast_preset(tmp_path):
    """The metro car into the R = 400 m circle on the slab track: the fast preset (1 ms, the Newton tolerance 1e-2,
    the flexible track's spectral radius) against the same model at a quarter of the step, the tolerance 1e-4 and
    Exudyn's default spectral radius 0.9 (a convergence check; that run's own means agree with one at 0.125 ms
    within 3 N and 0.02 um). The mean wheel forces and lateral positions over the circle must agree as well as
    rigid track's fast preset agrees with its converged run (8 N on Y, 3.4 um). Measured: 13 N on Q and Y,
    0.3 um; at the spectral radius 0.9 and the tolerance 1e-2 the slab track's lateral force was 140 N and a
    wheelset's lateral position 14 um off. The peaks are not compared: on the slab track they change by 3-9 % of
    their range between steps of 1, 0.25 and 0.125 ms (the rail's high-frequency response)."""
    from vtsim.params.schemas_scenario import DEFAULT_NEWTON_TOLERANCE, FLEXIBLE_TRACK_SPECTRAL_RADIUS

    body = ('vehicle = "metro_b"\ntrack = "slab_floating"\nspeed = "60 km/h"\n' + SHORT_CURVE +
            '[contact]\nnormal = "hertz"\ntangential = "fastsim"\n[output]\nplots = false\n')
    (tmp_path / "fast.toml").write_text(body + '[run]\nduration = "5 s"\npreset = "fast"\n')
    (tmp_path / "ref.toml").write_text(body + '[run]\nduration = "5 s"\nsolver = "GeneralizedAlpha"\n'
                                       'time_step = "0.25 ms"\nnewton_tolerance = 1e-4\nspectral_radius = 0.9\n')
    fast = simulate(load_scenario(tmp_path / "fast.toml"))
    ref = simulate(load_scenario(tmp_path / "ref.toml"))
    assert fast.metadata["solver"]["newton_tolerance"] == DEFAULT_NEWTON_TOLERANCE
    assert fast.metadata["solver_used"]["spectral_radius"] == pytest.approx(FLEXIBLE_TRACK_SPECTRAL_RADIUS)
    assert ref.metadata["solver_used"]["spectral_radius"] == pytest.approx(0.9)
    labels = ref.group_labels("body")
    carriers = [i for i, b in enumerate(labels) if b.startswith("ws")]
    s = ref["body.s"][:, carriers]
    # every wheelset in the circle (34-184 m of track), 5 m from its ends
    mask = (s.min(axis=1) > 39.0) & (s.max(axis=1) < 179.0)
    assert mask.sum() > 2000
    for name, tol in (("wheel.Q", 50.0), ("wheel.Y", 50.0), ("body.y", 4e-6)):
        a = ref[name][mask].mean(axis=0)
        b = np.stack([np.interp(ref.time[mask], fast.time, fast[name][:, k]) for k in range(a.size)], axis=1)
        np.testing.assert_allclose(b.mean(axis=0), a, atol=tol, rtol=0, err_msg=name)


def test_track_plot_is_written_on_flexible_track(ballast_run, tmp_path):
    from vtsim.plot.curving import plot_results

    _, r = ballast_run
    files = plot_results(r, tmp_path)
    assert tmp_path / "track_under_wheels.png" in files and (tmp_path / "track_under_wheels.png").stat().st_size > 0


@pytest.mark.parametrize("track", ["slab_floating", "ballast_uic54"])
def test_coupling_jacobian_matches_finite_differences_within_a_step(tmp_path, monkeypatch, track):
    """The Jacobian of the vehicle object on flexible track (the wheels' coupling to their track coordinates and the
    track's stiffness over the step), taken inside a running step, against central finite differences of the
    generalised forces at the same state. Reference: Exudyn's Jacobian ``-(f_q dQ/dq + f_v dQ/dq_t)`` with
    ``f_v = f_q gamma / (h beta)``; the track coordinates' rates follow from the coordinates by that rate, so their
    columns are ``-dQ/dX`` whole. What the coupling leaves out (the change of the contacts' arms about the rail axis)
    is small: the blocks in the track coordinates' rows and columns agree within 2 % (measured on tangent track at
    60 km/h: 0.03-0.23 % on the slab track, 0.27-0.45 % on the ballasted track)."""
    from vtsim.engine.model import VehicleModel

    captured = {}
    original = VehicleModel.force_jacobian

    def capture(self, t, q, q_t, f_q=1.0, f_v=1.0):
        jac = original(self, t, q, q_t, f_q, f_v)
        if "jac" not in captured and t > 0.0 and self.track.step_rate() is not None:
            q0, v0 = np.array(q, dtype=float), np.array(q_t, dtype=float)
            n = q0.size
            nv = 6 * self.n_bodies
            rate = self.track.step_rate()

            def gf(a, b):
                return np.array(self.generalized_forces(t, a, b))

            fd = np.zeros((n, n))
            kinds = self.rotation_kinds
            for j in range(n):
                h = 1e-7 if (j >= nv or j % 6 < 3) else 1e-6
                # a wheel body's rotation moved by composition: the Newton increment of its Lie-group node
                up, down = coordinate_step(q0, j, h, kinds), coordinate_step(q0, j, -h, kinds)
                fd[:, j] = -(gf(up, v0) - gf(down, v0)) / (2 * h)
                if j < nv:   # the track coordinates' own rates do not enter: the track's method gives them
                    e = np.zeros(n)
                    e[j] = 1e-5
                    fd[:, j] -= rate * (gf(q0, v0 + e) - gf(q0, v0 - e)) / 2e-5
            gf(q0, v0)   # the state of this evaluation back for the run
            captured.update(jac=original(self, t, q0, v0, 1.0, rate), fd=fd, nv=nv, rate=rate)
            self._evaluated = None
        return jac

    monkeypatch.setattr(VehicleModel, "force_jacobian", capture)
    res = simulate(_scenario(tmp_path, track), duration=0.04)
    assert res.status == "completed" and "jac" in captured
    jac, fd, nv = captured["jac"], captured["fd"], captured["nv"]
    blocks = {"track x track": (slice(nv, None), slice(nv, None)),
              "track x vehicle": (slice(nv, None), slice(None, nv)),
              "vehicle x track": (slice(None, nv), slice(nv, None))}
    for what, (rows, cols) in blocks.items():
        a, b = jac[rows, cols], fd[rows, cols]
        err = np.linalg.norm(a - b) / np.linalg.norm(b)
        assert err < 0.02, (what, err)


@pytest.mark.parametrize("track_name", ["slab_floating", "ballast_uic54"])
def test_one_call_force_function_on_flexible_track_is_the_python_path_to_the_bit(tmp_path, monkeypatch, track_name):
    """Every evaluation of a short run on flexible track by both paths of the force function, from the same
    arc-length guess and track state: the one compiled call (vtsim.engine.track_coupling
    .vehicle_forces_on_track_kernel) calls the Python path's kernels in its order, so the generalised forces and the
    track coordinates' equations must be equal to the last bit."""
    from vtsim.engine.track_coupling import TrackCoupling

    seen = compare_force_function_paths(monkeypatch, TrackCoupling, "vehicle_forces")
    res = simulate(_scenario(tmp_path, track_name), duration=0.02)
    assert res.status == "completed"
    assert seen["compared"] > 20 and seen["one_call"] == seen["compared"]
    assert seen["worst"] == 0.0
