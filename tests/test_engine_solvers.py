"""The "fast" preset (implicit generalised-alpha with the wheel–rail Jacobian) against the "reference" preset
(explicit RK44 at 1e-4 s).

Criterion: in the circular curve, away from the kinks where the transitions end (there the linear cant ramp gives
each wheel a kick at about 125 Hz whose resolution is first order in the step, see docs/engine.md), the wheel loads
Q, lateral forces Y and lateral positions agree within 2 % of each signal's range over the run; over a dipped weld
the peak wheel load agrees within 5 %.
"""
import numpy as np
import pytest

from vtsim.params import load_scenario
from vtsim.simulation import simulate


def _with(scenario, **run):
    settings = scenario.settings
    return scenario.with_settings(run=settings.run.replace(**run), output=settings.output.replace(patch_every=0))


def _fast(scenario):
    return _with(scenario, preset="fast", solver=None, time_step=None)


def _reference(scenario):
    return _with(scenario, preset="reference", solver=None, time_step=None, newton_tolerance=None)


def _in_circle(results, s_start, s_end, margin=5.0):
    """Samples where every wheelset (or wheel carrier) of the vehicle is in the circle, ``margin`` from its ends."""
    labels = results.group_labels("body")
    carriers = [i for i, b in enumerate(labels) if b.startswith(("ws", "wheel", "axle"))] or list(range(len(labels)))
    s = results["body.s"][:, carriers]
    return (s.min(axis=1) > s_start + margin) & (s.max(axis=1) < s_end - margin)


def _agree(fast, ref, mask, names=("wheel.Q", "wheel.Y", "body.y"), share=0.02):
    worst = {}
    for name in names:
        a = ref[name]
        b = np.stack([np.interp(ref.time, fast.time, fast[name][:, k]) for k in range(a.shape[1])], axis=1)
        span = np.ptp(a, axis=0)
        err = np.abs(a[mask] - b[mask]).max(axis=0)
        worst[name] = float(np.max(err / np.maximum(span, 1e-12)))
        assert np.all(err <= share * span), (name, err, span)
    return worst


def _circle(scenario):
    from vtsim.simulation import build_layout

    s = 0.0
    for sec in build_layout(scenario).sections:
        if sec.kind == "curve":
            return s, s + sec.length
        s += sec.length
    raise AssertionError("no circular curve in the layout")


WELD_SCENARIO = """
title = "Metro car over a dipped weld"
vehicle = "metro_b"
track = "rigid_cn60"
layout = "curves_yang2022:R400"
speed = "60 km/h"

[contact]
normal = "hertz"
tangential = "fastsim"

# a dipped weld 0.5 m long and 1 mm deep on both rails of the tangent, 7 m ahead of the leading wheelset (the
# leading bogie passes it within 0.8 s)
[[irregularities]]
kind = "defect"
shape = "dipped_weld"
position = "20 m"
depth = "1 mm"
length = "0.5 m"

[run]
duration = "0.8 s"
preset = "fast"
"""


def test_fast_preset_peak_wheel_load_over_a_dipped_weld(tmp_path):
    path = tmp_path / "weld.toml"
    path.write_text(WELD_SCENARIO)
    scenario = load_scenario(path)
    fast = simulate(_fast(scenario))
    ref = simulate(_reference(scenario))
    assert fast.status == ref.status == "completed"
    # the preset keeps STEPS_PER_FEATURE steps per passage of the weld (30 ms at 60 km/h): 0.75 ms
    assert fast.metadata["solver"]["step"] == pytest.approx(0.5 / (60 / 3.6) / 40)
    q_fast, q_ref = fast["wheel.Q"].max(axis=0), ref["wheel.Q"].max(axis=0)
    static = ref["wheel.Q"][0]
    hit = q_ref > static + 5e3            # the wheels that passed the weld (leading bogie: about +17 kN)
    assert hit.sum() == 4
    np.testing.assert_allclose(q_fast[hit], q_ref[hit], rtol=0.05)
    # and the implicit run needs far fewer force evaluations than the explicit one (RK44: 4 per step)
    assert fast.metadata["force_evaluations"] < ref.metadata["force_evaluations"] / 5


def _fast_against_reference_in_the_circle(scenario, into_circle):
    """Both presets until the leading wheelset is ``into_circle`` m into the circle (the car starts with it about
    20 m along the layout, at 60 km/h), compared while the whole car is in it."""
    s0, s1 = _circle(scenario)
    duration = (s0 + into_circle - 20.0) / (60 / 3.6)
    fast = simulate(_fast(scenario), duration=duration)
    ref = simulate(_reference(scenario), duration=duration)
    assert fast.status == ref.status == "completed"
    mask = _in_circle(ref, s0, s1)
    assert mask.sum() > 300
    _agree(fast, ref, mask)


@pytest.mark.slow
def test_fast_preset_agrees_with_reference_in_the_R400_curve():
    # the metro car of Yang et al. (2022) (flange contact of the leading outer wheel), whole car in the circle
    _fast_against_reference_in_the_circle(load_scenario("metro_curve_R400"), 40.0)


@pytest.mark.slow
def test_fast_preset_agrees_with_reference_for_the_tread_contact_vehicle():
    # the Manchester benchmark vehicle (S1002 / 60E1) in the same curve, on its treads
    from vtsim.params import load_vehicle

    base = load_scenario("metro_curve_R400")
    _fast_against_reference_in_the_circle(base.__class__(**{**base.__dict__, "vehicle": load_vehicle("manchester_1")}),
                                          45.0)


@pytest.mark.slow
def test_fast_preset_agrees_with_reference_for_the_tram():
    # the tram of Beretta et al. (2005) (independent wheels, flange contact of the leading wheels, low-level
    # irregularity) through the R50 curve at 15 km/h, with the example's Newton tolerance of 1e-3; compared while all
    # eight axles are in the circle (its first and last axles are 31 m apart, so the run ends with the first axle
    # near the circle's far end). Measured: Q 0.86 %, Y 1.50 %, lateral positions 0.03 % of the range (with the
    # default tolerance 1e-2, measured with the former bearing connectors: 4.4 %, 5.2 % and 0.06 %, the axle bridges'
    # 12 Hz yaw swinging out of phase)
    scenario = load_scenario("tram_curve_R50")
    assert scenario.settings.run.newton_tolerance == 1e-3
    s0, s1 = _circle(scenario)
    fast = simulate(_fast(scenario), duration=18.5)
    ref = simulate(_reference(scenario), duration=18.5)
    assert fast.status == ref.status == "completed"
    mask = _in_circle(ref, s0, s1)
    assert mask.sum() > 3000
    _agree(fast, ref, mask)


@pytest.mark.parametrize("preset, duration", [(_fast, 0.1), (_reference, 0.02)])
def test_the_force_functions_vectors_raise_no_allocation_warning(monkeypatch, capfd, preset, duration):
    # Exudyn warns at the end of a run that allocated more vectors than Newton steps (explicit: stages) and more
    # than exudyn.solver.solverCheckMemoryAllocationsThreshold ("solver may be slow"); the two vectors of each
    # evaluation's Python call are allowed for. With the threshold at 100, as if the run were a thousand times
    # longer, a short piece of the main job (fast: about 250 evaluations, 500 vectors; reference, RK44 at 1e-4 s:
    # 800 evaluations) stays silent, and the threshold is restored after it.
    import exudyn.solver

    monkeypatch.setattr(exudyn.solver, "solverCheckMemoryAllocationsThreshold", 100)
    res = simulate(preset(load_scenario("metro_curve_R400")), duration=duration)
    assert res.metadata["force_evaluations"] > 100
    assert "memory allocations" not in capfd.readouterr().out
    assert exudyn.solver.solverCheckMemoryAllocationsThreshold == 100
