"""The shipped vehicles in Exudyn: static equilibrium, a short end-to-end run, the results file and the CLI.

Reference values are hand calculations from the parameter tables (Yang et al. 2022, Table 1 for the metro car).
"""
import json
import subprocess
import sys

import numpy as np
import pytest

import vtsim
from vtsim.params import load_scenario
from vtsim.results import Results
from vtsim.simulation import run_scenario, simulate

G = 9.80665


@pytest.fixture(scope="module")
def metro_short():
    """The README's main job, 0.05 s of it: the car on the first tangent."""
    return simulate(load_scenario("metro_curve_R400"), duration=0.05)


def test_metro_static_wheel_loads_match_the_hand_calculation(metro_short):
    # Yang et al. (2022), Table 1: carbody 32 000 kg, bogie 2 500 kg, wheelset 1 276 kg. A symmetric car: each wheel
    # carries (Mc/4 + Mt/2 + Mw) g / 2 = 51 612 N, and all eight together the weight of the car
    # (32 000 + 2*2500 + 4*1276) g.
    per_wheel = (32000 / 4 + 2500 / 2 + 1276) * G / 2
    weight = (32000 + 2 * 2500 + 4 * 1276) * G
    q_static = np.array(metro_short.metadata["static_wheel_load"])
    assert q_static == pytest.approx(np.full(8, per_wheel), rel=1e-6)
    # The contact forces at the first sample carry the car: the run starts in equilibrium. The initial heights balance
    # the normal forces; the spin creep forces of the rolling wheels, tilted with the contact plane, add about 0.2 %
    # to Q, which the hand calculation leaves out.
    q0 = metro_short["wheel.Q"][0]
    assert q0.sum() == pytest.approx(weight, rel=5e-3)
    assert q0 == pytest.approx(np.full(8, per_wheel), rel=5e-3)
    # and stays there on straight track (no transient from the initial state)
    q = metro_short["wheel.Q"]
    assert np.max(np.abs(q / per_wheel - 1.0)) < 0.01


def test_metro_on_tangent_track_rolls_straight(metro_short):
    assert metro_short.status == "completed"
    y = metro_short["body.y"]
    assert np.max(np.abs(y)) < 1e-6
    # symmetric: left and right wheels alike, tread contact only, no flange
    q = metro_short["wheel.Q"]
    assert np.allclose(q[:, 0::2], q[:, 1::2], rtol=1e-6)
    kind = metro_short["contact.kind"]
    active = metro_short["contact.active"] > 0
    assert np.all(kind[active] == 0)


def test_tram_static_loads_sum_to_its_weight():
    # Independent wheels on axle bridges, four A and three B modules: the statically indeterminate chain must still
    # carry exactly its weight, and the central bogies more than the end ones (Beretta et al. 2005, section 2.1).
    scenario = load_scenario("tram_curve_R50")
    results = simulate(scenario.with_settings(irregularities=()), duration=0.02)
    assert results.status == "completed", results.metadata["failure"]
    weight = scenario.vehicle.total_mass * G
    q_static = np.array(results.metadata["static_wheel_load"])
    assert q_static.sum() == pytest.approx(weight, rel=1e-5)  # 1e-9 grounding of the statics
    assert results["wheel.Q"][0].sum() == pytest.approx(weight, rel=3e-3)
    per_bogie = q_static.reshape(-1, 4).sum(axis=1)
    assert per_bogie[1] > per_bogie[0] and per_bogie[2] > per_bogie[3]


def test_tram_rolls_steadily_on_straight_smooth_track():
    # On straight track without irregularity a symmetric vehicle at constant speed is in a steady state: each wheel
    # keeps its static load (closed form: nothing excites it). The independent wheels spin through a half turn
    # every 0.26 s at 15 km/h; a bearing that resolved its static preload in a frame turning with the spin (as
    # Exudyn's intrinsic RigidBodySpringDamper does) kicked each wheel on its bearing once a revolution, and the
    # loads swung by 0.3 kN (standard deviation) after one second, growing to full unloading within seven.
    scenario = load_scenario("tram_curve_R50")
    run = scenario.settings.run.replace(preset="fast", solver=None, time_step=None)
    results = simulate(scenario.with_settings(irregularities=(), run=run), duration=1.2)
    assert results.status == "completed", results.metadata["failure"]
    lead = results["body.s"].max(axis=1)
    steady = (results.time > 0.2) & (lead < 39.0)           # the leading axle before the transition at 40 m
    assert steady.sum() > 500
    q = results["wheel.Q"][steady]
    q_static = np.array(results.metadata["static_wheel_load"])
    assert np.max(np.ptp(q, axis=0)) < 1e-3 * q_static.max()   # measured: well under 0.1 %
    assert np.allclose(q[:, 0::2], q[:, 1::2], rtol=1e-4)      # left and right alike


def test_tram_newton_iteration_converges_over_track_irregularity():
    # The implicit solver's Newton iteration on the tram as shipped (fast preset, Newton tolerance 1e-3, low-level
    # irregularity) in its first second on tangent track: with Lie-group rotation vectors on every body, Exudyn
    # rounded the small rotations of the nearly unrotated carbodies, bogies and axle bridges (below about 2e-8 rad
    # to zero), and the iteration stalled on them: 9.3 evaluations a step and 5 600 Jacobians in the second. With
    # Tait-Bryan angles on the non-spinning bodies: 3.5 and 50 (counts, not times: deterministic).
    scenario = load_scenario("tram_curve_R50")
    results = simulate(scenario, duration=1.0)
    assert results.status == "completed", results.metadata["failure"]
    steps = 1.0 / results.metadata["solver_used"]["step"]
    assert results.metadata["force_evaluations"] < 5.0 * steps
    assert results.metadata["jacobian_evaluations"] < 200


def test_results_file_is_self_describing_and_readable_without_vtsim(metro_short, tmp_path):
    import h5py

    path = metro_short.save(tmp_path / "run.h5")
    with h5py.File(path, "r") as f:
        meta = json.loads(f["metadata"][()])
        q = f["wheel/Q"][:]
        t = f["time"][:]
        assert f["wheel/Q"].attrs["units"] == "N" and list(f["wheel/Q"].attrs["labels"])[0] == "ws1.left"
    assert meta["units"]["wheel.Q"] == "N"
    assert meta["labels"]["wheel"][0] == "ws1.left"
    assert q.shape == (len(t), 8)
    assert meta["versions"]["vtsim"] == vtsim.__version__
    assert meta["parameters"]["vehicle"]["carbody"]["mass"] == 32000.0
    back = Results.load(path)
    np.testing.assert_allclose(back["contact.normal_force"], metro_short["contact.normal_force"], rtol=2.0 ** -24)
    # only the slots that were in contact are stored: on the tangent the treads of the eight wheels
    assert back.group_labels("contact") == [f"ws{i}.{side}.0" for i in range(1, 5) for side in ("left", "right")]


def test_main_job_from_the_command_line(tmp_path):
    # The README's main job, shortened: results file and plots are written.
    out = tmp_path / "R400.h5"
    cmd = [sys.executable, "-m", "vtsim", "run", "metro_curve_R400", "--duration", "0.03", "--out", str(out),
           "--quiet"]
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr
    assert out.is_file()
    plots = sorted((tmp_path / "R400_plots").glob("*.png"))
    assert len(plots) >= 3
    results = Results.load(out)
    assert results.n_steps >= 20
    # vtsim plot reads it again
    done = subprocess.run([sys.executable, "-m", "vtsim", "plot", str(out), "--out", str(tmp_path / "again")],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert len(list((tmp_path / "again").glob("*.png"))) >= 3


def test_patches_are_saved_where_asked(tmp_path):
    scenario = load_scenario("metro_curve_R400")
    # every 5th sample within 0.05-0.2 m travelled, of one wheel: at 60 km/h sample i (1 ms apart) is at
    # 16.7 i mm, so samples 3 to 12 lie in the window and 5 and 10 of them are stored
    output = scenario.output.replace(patch_every=5, patch_distance=(0.05, 0.2), patch_wheels=("ws2.right",))
    results, path = run_scenario(scenario.with_settings(output=output), out=tmp_path / "p.h5", plots=False,
                                 progress=False, duration=0.014)
    assert list(results.patches["patch.step"]) == [5, 10]
    assert results.patch_labels == ["ws2.right.0"]
    ps = results.patch_set(0)
    assert ps.pressure.shape[0] == 1
    back = Results.load(path)
    assert back.patch_labels == results.patch_labels and back.n_saved_patches == 2
    assert results.metadata["patches"]["wheels"] == ["ws2.right"]
    # the default of the main job: the leading wheelset in the circular curve only
    default = scenario.output
    assert default.patch_every == 10 and default.patch_distance == (100.0, 230.0)
    assert default.patch_wheels == ("leading",)
    # the patch of a loaded tread contact carries the wheel's normal force
    j = int(np.argmax(ps.normal_force))
    assert np.sum(ps.pressure[j] * ps.area[j]) == pytest.approx(ps.normal_force[j], rel=0.02)


def test_patches_solved_in_batches_are_the_elements_own(monkeypatch):
    # The recorder keeps the contact inputs of the asked samples and solves their distributions a batch at a time
    # (here batches of 5 patches, for 11 stored samples of both leading wheels on their treads: batches of three
    # samples and a remainder of two): each stored patch must be the one the element computed at its own sample,
    # which the contact channels record.
    from vtsim.engine.recorder import Recorder

    monkeypatch.setattr(Recorder, "PATCH_BATCH", 5)
    scenario = load_scenario("metro_curve_R400")
    output = scenario.output.replace(patch_every=2, patch_distance=(0.0, 1.0), patch_wheels=("leading",))
    results = simulate(scenario.with_settings(output=output), duration=0.02)
    steps = np.asarray(results.patches["patch.step"])
    assert list(steps) == list(range(0, 21, 2))
    slots = results.patch_slots
    for name in ("peak_pressure", "semi_axis_a", "semi_axis_b"):
        stored = np.asarray(results.patches[f"patch.{name}"])       # (saved, patch slots)
        recorded = np.asarray(results[f"contact.{name}"])[steps][:, slots]
        loaded = recorded > 0
        assert loaded.sum() >= 2 * len(steps)                       # both wheels on their treads at every one
        np.testing.assert_allclose(stored[loaded], recorded[loaded], rtol=1e-9)
        assert np.all(stored[~loaded] == 0)


def test_traction_torque_is_transmitted_by_the_creep_forces():
    # The traction case of Yang et al. (2022): 4200 N m on every wheelset. In steady rolling the wheelset's spin
    # balance gives the longitudinal creep force of its two wheels: F = T / r (hand calculation, r = 0.42 m: 10.0 kN
    # per wheelset), forward on the wheels (the speed-holding drive takes the surplus).
    from vtsim.params.schemas_scenario import Drive

    scenario = load_scenario("metro_curve_R400")
    scenario = scenario.with_settings(drive=(Drive(wheelsets=None, torque="4200 N m"),))
    results = simulate(scenario, duration=0.4)
    assert results.status == "completed", results.metadata["failure"]
    fx = results["contact.force_x"]
    labels = results.group_labels("contact")
    per_wheelset = np.stack([fx[:, [j for j, lab in enumerate(labels) if lab.startswith(f"ws{i}.")]].sum(axis=1)
                             for i in range(1, 5)], axis=1)
    late = results.time > 0.3
    assert np.mean(per_wheelset[late], axis=0) == pytest.approx(np.full(4, 4200 / 0.42), rel=0.02)
