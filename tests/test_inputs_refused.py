"""Inputs the engine would ignore or mishandle are refused before the run, with one message naming the file, the key,
the value and what is supported; and what is accepted is what runs.

No test here runs a simulation longer than building a scenario (the CLI tests replace the run by a stand-in).
"""
from pathlib import Path

import numpy as np
import pytest

from manchester import MANCHESTER_DIR, need_manchester
from vtsim import cli
from vtsim.params import ParameterError, load_scenario
from vtsim.params.supported import with_duration

ROOT = Path(__file__).resolve().parents[1]
MANCHESTER = MANCHESTER_DIR
R400 = 'layout = "curves_yang2022:R400"\nspeed = "60 km/h"\n'


def _scenario(tmp_path, body, *, run='[run]\ndistance = "100 m"\npreset = "fast"\n', name="s.toml"):
    path = tmp_path / name
    path.write_text(body + run)
    return path


def _refused(path) -> str:
    with pytest.raises(ParameterError) as err:
        load_scenario(path)
    return str(err.value)


def _vehicle(tmp_path, replace=(), append="", name="car.toml"):
    text = (ROOT / "vehicles" / "metro_b.toml").read_text()
    for old, new in replace:
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / name
    path.write_text(text + append)
    return path


# --- track ----------------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("track, kind", [("slab_floating", "slab"), ("ballast_uic54", "ballasted")])
def test_flexible_track_needs_an_implicit_solver(tmp_path, track, kind):
    # the rail's beam modes (bending waves of 0.3 m elements, tens of kHz) would need explicit steps of ~1e-5 s
    path = _scenario(tmp_path, f'vehicle = "metro_b"\ntrack = "{track}"\n' + R400,
                     run='[run]\ndistance = "100 m"\npreset = "reference"\n')
    message = _refused(path)
    assert "s.toml" in message and "run.preset" in message and "'reference'" in message
    assert f"{kind} track '{track}'" in message and "implicit solver" in message


def test_flexible_track_refuses_the_trapezoidal_rule(tmp_path):
    # the track's coordinates in the vehicle's solver are massless: the trapezoidal rule does not damp them (the
    # metro car on slab track diverged after 0.12 s with it), the generalised-alpha method does
    path = _scenario(tmp_path, 'vehicle = "metro_b"\ntrack = "slab_floating"\n' + R400,
                     run='[run]\ndistance = "100 m"\nsolver = "TrapezoidalIndex2"\ntime_step = "1 ms"\n')
    message = _refused(path)
    assert "s.toml" in message and "run.solver" in message and "'TrapezoidalIndex2'" in message
    assert "slab track 'slab_floating'" in message and "trapezoidal rule" in message


@pytest.mark.parametrize("track", ["slab_floating", "ballast_uic54"])
def test_flexible_track_is_accepted_with_the_fast_preset(tmp_path, track):
    path = _scenario(tmp_path, f'vehicle = "metro_b"\ntrack = "{track}"\n' + R400)
    assert load_scenario(path).track.structure.kind in ("slab", "ballasted")


def test_unmodelled_fastener_stiffness_is_refused(tmp_path):
    # the rails have no longitudinal DOF: a longitudinal fastener stiffness would be ignored
    text = (ROOT / "tracks" / "slab_floating.toml").read_text()
    assert "[structure.fastener]" in text
    text = text.replace("[structure.fastener]", '[structure.fastener]\nkx = "10 MN/m"')
    (tmp_path / "slab_kx.toml").write_text(text)
    path = _scenario(tmp_path, 'vehicle = "metro_b"\ntrack = "slab_kx.toml"\n' + R400)
    message = _refused(path)
    assert "slab_kx.toml" in message and "structure.fastener.kx" in message and "longitudinal" in message


def test_gauge_widening_is_refused(tmp_path):
    layout = ('[layout]\nsections = [{ kind = "tangent", length = "60 m" },\n'
              '  { kind = "curve", length = "100 m", radius = "300 m", gauge_widening = "10 mm" }]\n')
    path = _scenario(tmp_path, 'vehicle = "metro_b"\ntrack = "rigid_cn60"\nspeed = "40 km/h"\n' + layout,
                     run='[run]\ndistance = "50 m"\npreset = "fast"\n')
    message = _refused(path)
    assert "s.toml" in message and "layout" in message and "gauge_widening = 10 mm" in message
    assert "use 0 mm" in message


# --- vehicle --------------------------------------------------------------------------------------------------------


def test_half_car_runs_as_its_twin_and_is_checked_like_the_others(tmp_path):
    # accepted: the engine runs the vertical half car as its symmetric twin (one wheelset, two wheels)
    path = _scenario(tmp_path, 'vehicle = "half_car_dynamic_stress"\ntrack = "rigid_cn60"\n' + R400)
    scenario = load_scenario(path)
    assert "symmetric twin" in scenario.describe() and len(scenario.vehicle.wheelsets) == 1
    # ... and the other checks still apply to it: it has one wheelset to drive
    path = _scenario(tmp_path, 'vehicle = "half_car_dynamic_stress"\ntrack = "rigid_cn60"\n' + R400
                     + '[[drive]]\nwheelsets = [2]\ntorque = "1 kN m"\n', name="drive.toml")
    message = _refused(path)
    assert "drive[0].wheelsets" in message and "1..1" in message
    # its wheel profile is checked under the key of its [wheel] table
    text = (ROOT / "vehicles" / "half_car_dynamic_stress.toml").read_text()
    (tmp_path / "hc.toml").write_text(text.replace('profile = "S1002"', 'profile = "missing.prw"'))
    message = _refused(_scenario(tmp_path, 'vehicle = "hc.toml"\ntrack = "rigid_cn60"\n' + R400, name="p.toml"))
    assert "hc.toml" in message and "wheel.profile" in message and "missing.prw" in message


def test_yaw_damper_series_stiffness_is_refused(tmp_path):
    car = _vehicle(tmp_path, append='\n[yaw_damper]\ndamping = "250 kN s/m"\nlateral_semi_spacing = "1.3 m"\n'
                                    'series_stiffness = "10 MN/m"\n')
    path = _scenario(tmp_path, f'vehicle = "{car.name}"\ntrack = "rigid_cn60"\n' + R400)
    message = _refused(path)
    assert "car.toml" in message and "yaw_damper.series_stiffness" in message and "10000000.0" in message
    assert "without the stiffness of its mounts" in message


def test_linear_damping_replaced_by_a_damper_characteristic_is_refused(tmp_path):
    car = _vehicle(tmp_path, append='\n[[primary.damper_characteristics]]\ndirection = "y"\n'
                                    'velocity = ["-0.1 m/s", "0.1 m/s"]\nforce = ["-1 kN", "1 kN"]\n')
    path = _scenario(tmp_path, f'vehicle = "{car.name}"\ntrack = "rigid_cn60"\n' + R400)
    message = _refused(path)
    # metro_b has cy = 5 kN s/m in [primary]; the characteristic would replace it silently
    assert "car.toml" in message and "primary.cy" in message and "5000.0" in message
    assert "replaces the linear damping" in message


def test_blow_off_inconsistent_with_the_linear_damping_is_refused(tmp_path):
    car = _vehicle(tmp_path, append='\n[[primary.blow_off]]\ndirection = "x"\nvelocity = "0.1 m/s"\n'
                                    'force = "2 kN"\n')
    message = _refused(_scenario(tmp_path, f'vehicle = "{car.name}"\ntrack = "rigid_cn60"\n' + R400))
    # hand calculation: F/v = 2 kN / 0.1 m/s = 20 kN s/m, but cx = 5 kN s/m
    assert "primary.cx" in message and "20000 N s/m" in message


def test_drive_on_a_missing_wheelset_is_refused(tmp_path):
    path = _scenario(tmp_path, 'vehicle = "metro_b"\ntrack = "rigid_cn60"\n' + R400
                     + '[[drive]]\nwheelsets = [2, 5]\ntorque = "1 kN m"\n')
    message = _refused(path)
    assert "s.toml" in message and "drive[0].wheelsets" in message and "[2, 5]" in message and "1..4" in message


def test_drive_on_independent_wheels_is_refused(tmp_path):
    path = _scenario(tmp_path, 'vehicle = "tram_lowfloor"\ntrack = "tram_curve_R50"\nlayout = "R50"\n'
                     'speed = "15 km/h"\n[[drive]]\nwheelsets = "all"\ntorque = "1 kN m"\n')
    message = _refused(path)
    assert "drive[0].wheelsets" in message and "'all'" in message and "independent wheels" in message


# --- run length and solver ------------------------------------------------------------------------------------------


def test_run_longer_than_its_layout_is_refused(tmp_path):
    path = _scenario(tmp_path, 'vehicle = "metro_b"\ntrack = "rigid_cn60"\n' + R400,
                     run='[run]\nduration = "30 s"\npreset = "fast"\n')
    message = _refused(path)
    # hand calculation: 30 s at 60 km/h = 500 m, but the R400 layout is 50 + 45 + 150 + 45 + 50 = 340 m long
    assert "s.toml" in message and "run.duration" in message and "30.0" in message
    assert "duration 30 s" in message and "16.67 m/s (60 km/h)" in message and "500 m" in message
    assert "340 m long (layout length)" in message


def test_run_that_fits_its_layout_is_accepted(tmp_path):
    scenario = load_scenario(_scenario(tmp_path, 'vehicle = "metro_b"\ntrack = "rigid_cn60"\n' + R400,
                                       run='[run]\nduration = "15 s"\npreset = "fast"\n'))
    assert scenario.run_distance == pytest.approx(250.0)  # 15 s * 60 km/h


@pytest.mark.parametrize("value, expected", [
    ("2 m", "time (s)"),               # wrong dimension
    ("-1 s", "> 0 s"),                 # out of bounds
    ("abc", "time (s)"),
    ("100 s", "340 m long (layout length)"),   # 1667 m at 60 km/h on a 340 m layout
])
def test_duration_override_is_checked_like_the_file_value(value, expected):
    scenario = load_scenario("metro_curve_R400")
    with pytest.raises(ParameterError) as err:
        with_duration(scenario, value)
    message = str(err.value)
    assert "metro_curve_R400.toml" in message and "--duration" in message and "run.duration" in message
    assert repr(value) in message or "100.0" in message
    assert expected in message


def test_duration_override_accepts_units():
    scenario = with_duration(load_scenario("metro_curve_R400"), "500 ms")
    assert scenario.run_duration == pytest.approx(0.5) and scenario.run.distance is None


def test_bad_duration_on_the_command_line_is_an_error_before_the_run(capsys):
    code = cli.main(["run", "metro_curve_R400", "--duration", "2 m", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "--duration" in err and "'2 m'" in err and "Traceback" not in err


def test_trapezoidal_index2_is_asked_of_exudyn():
    from vtsim.engine.model import exudyn_solver_type
    from vtsim.params.schemas_scenario import Run
    from vtsim.simulation import _solver_settings

    import exudyn as exu

    scenario = load_scenario("metro_curve_R400")
    scenario = scenario.with_settings(run=Run(distance=10.0, solver="TrapezoidalIndex2", time_step=1e-3))
    method = _solver_settings(scenario).method
    assert exudyn_solver_type(method) == exu.DynamicSolverType.TrapezoidalIndex2


# --- profiles -------------------------------------------------------------------------------------------------------


def _with_wheel_profile(tmp_path, profile):
    car = _vehicle(tmp_path, replace=[('profile = "LM"', f'profile = "{profile}"')])
    return _scenario(tmp_path, f'vehicle = "{car.name}"\ntrack = "rigid_cn60"\n' + R400)


def _csv(tmp_path, name, points):
    path = tmp_path / name
    path.write_text("y_mm, z_mm\n" + "\n".join(f"{y}, {z}" for y, z in points) + "\n")
    return path


def test_missing_profile_file(tmp_path):
    message = _refused(_with_wheel_profile(tmp_path, "wheels/missing.prw"))
    assert "car.toml" in message and "wheelset.profile" in message and "'wheels/missing.prw'" in message
    assert "an existing wheel profile file (not found" in message


def test_unknown_profile_name(tmp_path):
    message = _refused(_with_wheel_profile(tmp_path, "S1003"))
    assert "wheelset.profile" in message and "'S1003'" in message and "S1002" in message


@need_manchester
def test_truncated_simpack_profile(tmp_path):
    text = (MANCHESTER / "MBench_S1002_v3.prw").read_text(encoding="latin-1")
    cut = text[:text.index("point.end")]
    cut = cut[:cut.rindex("\n", 0, len(cut) - 2000)]  # the file ends in the middle of its points
    (tmp_path / "cut.prw").write_text(cut, encoding="latin-1")
    message = _refused(_with_wheel_profile(tmp_path, "cut.prw"))
    assert "car.toml" in message and "wheelset.profile" in message and "'cut.prw'" in message
    assert "truncated" in message


@need_manchester
def test_good_profile_file_is_accepted(tmp_path):
    import shutil

    shutil.copy(MANCHESTER / "MBench_S1002_v3.prw", tmp_path / "s1002.prw")
    scenario = load_scenario(_with_wheel_profile(tmp_path, "s1002.prw"))
    assert scenario.vehicle.wheelset.profile.endswith("s1002.prw")


def test_non_monotonic_profile(tmp_path):
    y = np.linspace(-60.0, 60.0, 40)
    points = [(yi, 0.001 * yi ** 2) for yi in y]
    points.insert(20, (-20.0, 0.4))  # the lateral coordinate goes back
    _csv(tmp_path, "back.csv", points)
    message = _refused(_with_wheel_profile(tmp_path, "back.csv"))
    assert "wheelset.profile" in message and "'back.csv'" in message and "lateral coordinate reverses" in message
    assert "back.csv:22:" in message  # header line + 20 points before it


def test_self_intersecting_profile(tmp_path):
    y = list(np.linspace(-60.0, 0.0, 20)) + [-10.0, -5.0] + list(np.linspace(1.0, 60.0, 20))
    z = [0.0] * 20 + [-2.0, 3.0] + [0.0] * 20  # the loop from y = 0 back to -10 and on crosses the first part
    _csv(tmp_path, "loop.csv", list(zip(y, z)))
    message = _refused(_with_wheel_profile(tmp_path, "loop.csv"))
    assert "'loop.csv'" in message and "crosses itself" in message


def test_check_command_reports_a_bad_profile(tmp_path, capsys):
    _csv(tmp_path, "back.csv", [(0, 0), (10, 1), (5, 2), (20, 3), (30, 4)])
    code = cli.main(["check", str(_with_wheel_profile(tmp_path, "back.csv"))])
    captured = capsys.readouterr()
    assert code == 2 and "scenario is valid" not in captured.out
    assert "wheelset.profile" in captured.err and "lateral coordinate reverses" in captured.err


# --- output path and saving -----------------------------------------------------------------------------------------


def test_bad_out_path_is_refused_before_the_run(tmp_path, monkeypatch, capsys):
    import vtsim.simulation as simulation

    def no_run(*args, **kw):
        raise AssertionError("the run must not start")

    monkeypatch.setattr(simulation, "simulate", no_run)
    blocker = tmp_path / "file.txt"
    blocker.write_text("not a folder")
    code = cli.main(["run", "metro_curve_R400", "--out", str(blocker / "sub" / "r.h5"), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and "--out" in err and "output.results" in err and str(blocker) in err
    assert "is a file, not a folder" in err


def _results(status="completed"):
    from vtsim.results import Results

    return Results(time=np.array([0.0, 0.001]), channels={"distance": np.array([0.0, 0.02])},
                   units={"time": "s", "distance": "m"}, metadata={"status": status, "failure": ""})


def test_results_are_saved_to_a_fallback_when_the_target_fails(tmp_path, monkeypatch):
    from vtsim.results import Results
    from vtsim.simulation import save_results

    monkeypatch.chdir(tmp_path)
    blocker = tmp_path / "file.txt"
    blocker.write_text("")
    path, note = save_results(_results(), blocker / "r.h5")
    assert path == tmp_path / "r.h5" and path.is_file()
    assert str(blocker / "r.h5") in note and str(path) in note
    assert Results.load(path).metadata["results_file"] == str(path)


def test_interrupted_run_is_saved_and_exits_130(tmp_path, monkeypatch, capsys):
    import vtsim.simulation as simulation

    def interrupted(*args, **kw):
        r = _results("interrupted")
        r.metadata["failure"] = "interrupted (Ctrl-C) after t = 0.0010 s, s = 16.80 m"
        return r

    monkeypatch.setattr(simulation, "simulate", interrupted)
    out = tmp_path / "run.h5"
    code = cli.main(["run", "metro_curve_R400", "--out", str(out), "--quiet", "--no-plots"])
    err = capsys.readouterr().err
    assert code == 130 and out.is_file()
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and "interrupted (Ctrl-C)" in lines[0] and str(out) in lines[0]
    assert "Traceback" not in err


CONTROLLED = 'vehicle = "metro_b"\ntrack = "rigid_cn60"\n' + R400 + '[[drive]]\nwheelsets = [1, 2]\ntorque = "4 kN m"\n'


def test_drive_control_is_read_and_described(tmp_path):
    path = _scenario(tmp_path, CONTROLLED + 'control = { kind = "quasi_creep", creep_limit = "3 km/h", '
                     'integral_time = "0.1 s" }\n')
    scenario = load_scenario(path)
    control = scenario.drive[0].control
    assert control.kind == "quasi_creep" and control.creep_limit == pytest.approx(3 / 3.6)
    assert control.integral_time == pytest.approx(0.1) and control.reference == "vehicle"
    assert "under quasi_creep control, creep limit 3 km/h" in scenario.describe()


@pytest.mark.parametrize("control, key, expected", [
    ('{ kind = "quasi_creep", cut_to = 0.2 }', "drive[0].control.cut_to", "unknown key"),   # a key of 'reset'
    ('{ kind = "pid" }', "drive[0].control.kind", "'quasi_creep', 'reset'"),
    ('{ creep_limit = "3 km/h" }', "drive[0].control.kind", "missing"),
    ('{ kind = "reset", creep_limit = "3 kN" }', "drive[0].control.creep_limit", "speed"),
    ('{ kind = "reset", reference = "ground" }', "drive[0].control.reference", "'vehicle'"),
])
def test_bad_drive_control_is_refused(tmp_path, control, key, expected):
    message = _refused(_scenario(tmp_path, CONTROLLED + f"control = {control}\n"))
    assert "s.toml" in message and key in message and expected in message


def test_unknown_drive_key_is_refused(tmp_path):
    message = _refused(_scenario(tmp_path, CONTROLLED + 'controller = { kind = "reset" }\n'))
    assert "drive[0].controller" in message and "did you mean 'control'" in message


def test_two_controllers_on_one_wheelset_are_refused(tmp_path):
    body = (CONTROLLED + 'control = { kind = "reset" }\n[[drive]]\nwheelsets = [2]\ntorque = "1 kN m"\n'
            'control = { kind = "quasi_creep" }\n')
    message = _refused(_scenario(tmp_path, body))
    assert "drive[1].control" in message and "wheelset 2" in message and "drive[0]" in message


def test_drive_characteristic_and_demand_are_read(tmp_path):
    body = ('vehicle = "metro_b"\ntrack = "rigid_cn60"\n' + R400 + '[[drive]]\nwheelsets = "all"\n'
            'characteristic = { max_effort = "12 kN", base_speed = "12 km/h", weakening_speed = "25 km/h" }\n'
            'demand = { time = ["0 s", "2 s"], fraction = [0.0, 1.0] }\n')
    scenario = load_scenario(_scenario(tmp_path, body))
    drive = scenario.drive[0]
    assert drive.torque is None and drive.characteristic.max_effort == 12e3 and drive.demand.fraction == (0.0, 1.0)
    assert "demand scheduled over time of 12000 N to 12 km/h" in scenario.describe()


@pytest.mark.parametrize("drive, key, expected", [
    ('torque = "1 kN m"\ncharacteristic = { max_effort = "12 kN" }\ndemand = 1.0\n', "drive[0].torque",
     "exactly one of torque and characteristic"),
    ('characteristic = { max_effort = "12 kN" }\n', "drive[0].demand", "with characteristic"),
    ('torque = "1 kN m"\ndemand = 0.5\n', "drive[0].demand", "goes with characteristic"),
    ('characteristic = { max_effort = "12 kN" }\ndemand = -0.5\n', "drive[0].braking", "braking characteristic"),
    ('characteristic = { max_effort = "12 kN", base_speed = "30 km/h" }\ndemand = 1.0\n',
     "drive[0].characteristic.weakening_speed", ">= base_speed"),
    ('characteristic = { max_effort = "12 kN" }\ndemand = 1.5\n', "drive[0].demand", "<= 1"),
    ('characteristic = { max_effort = "12 kN", power = "1 MW" }\ndemand = 1.0\n', "drive[0].characteristic.power",
     "unknown key"),
])
def test_bad_drive_characteristic_is_refused(tmp_path, drive, key, expected):
    body = 'vehicle = "metro_b"\ntrack = "rigid_cn60"\n' + R400 + '[[drive]]\nwheelsets = [1]\n' + drive
    message = _refused(_scenario(tmp_path, body))
    assert "s.toml" in message and key in message and expected in message


def test_newton_tolerance_is_refused_with_an_explicit_solver_and_used_with_an_implicit_one(tmp_path):
    body = 'vehicle = "metro_b"\ntrack = "rigid_cn60"\n' + R400
    path = _scenario(tmp_path, body, run='[run]\ndistance = "100 m"\npreset = "reference"\nnewton_tolerance = 1e-3\n')
    message = _refused(path)
    assert "s.toml" in message and "newton_tolerance" in message and "explicit solver RK44" in message
    # with an implicit solver it reaches the engine's settings
    from vtsim.simulation import _solver_settings

    path = _scenario(tmp_path, body, run='[run]\ndistance = "100 m"\npreset = "fast"\nnewton_tolerance = 1e-3\n',
                     name="t.toml")
    assert _solver_settings(load_scenario(path)).newton_tolerance == 1e-3
    path = _scenario(tmp_path, body, name="u.toml")
    assert _solver_settings(load_scenario(path)).newton_tolerance == 1e-2


def test_spectral_radius_is_refused_outside_generalised_alpha_and_used_with_it(tmp_path):
    body = 'vehicle = "metro_b"\ntrack = "rigid_cn60"\n' + R400
    for i, run in enumerate(('preset = "reference"\nspectral_radius = 0.5\n',
                             'solver = "TrapezoidalIndex2"\ntime_step = "1 ms"\nspectral_radius = 0.5\n')):
        message = _refused(_scenario(tmp_path, body, run='[run]\ndistance = "100 m"\n' + run, name=f"s{i}.toml"))
        assert f"s{i}.toml" in message and "spectral_radius" in message and "only with GeneralizedAlpha" in message
    message = _refused(_scenario(tmp_path, body, run='[run]\ndistance = "100 m"\npreset = "fast"\n'
                                                     'spectral_radius = 1.5\n', name="s2.toml"))
    assert "s2.toml" in message and "spectral_radius" in message and "<= 1" in message
    from vtsim.simulation import _solver_settings

    path = _scenario(tmp_path, body, run='[run]\ndistance = "100 m"\npreset = "fast"\nspectral_radius = 0.6\n',
                     name="t.toml")
    assert _solver_settings(load_scenario(path)).spectral_radius == 0.6
