"""Every kind of bad input gives one ParameterError naming the file, the key, the value and what was expected.

The fixtures in tests/data/params/ each differ from good_car.toml (or good_scenario.toml) in one place, said in
their first line.
"""
from pathlib import Path

import pytest

from vtsim.params.loader import ParameterError, load_scenario, load_vehicle
from vtsim.params.schema import FieldError
from vtsim.params.schemas_vehicle import RigidBody, Wheelset

DATA = Path(__file__).parent / "data" / "params"


def _error(loader, name) -> str:
    with pytest.raises(ParameterError) as err:
        loader(DATA / name)
    message = str(err.value)
    assert name in message, message  # every message names the file
    return message


def test_fixtures_differ_from_a_valid_base():
    car = load_vehicle(DATA / "good_car.toml")
    assert car.primary.kz == pytest.approx(1.2e6)  # 1.2 MN/m
    scenario = load_scenario(DATA / "good_scenario.toml")
    assert scenario.vehicle == car


def test_unknown_key_names_key_and_suggests_the_closest():
    message = _error(load_vehicle, "bad_unknown_key.toml")
    assert "bad_unknown_key.toml:37:" in message
    assert "primary.kzz" in message
    assert "unknown key" in message
    assert "did you mean 'kz'" in message


def test_missing_key():
    message = _error(load_vehicle, "bad_missing_key.toml")
    assert "bad_missing_key.toml:11:" in message  # the [carbody] header
    assert "carbody.mass" in message
    assert "missing" in message and "mass (kg)" in message


def test_wrong_dimension():
    message = _error(load_vehicle, "bad_dimension.toml")
    assert "bad_dimension.toml:37:" in message  # the line of `kz = "1200 kg"`
    assert "primary.kz" in message
    assert "'1200 kg'" in message
    assert "stiffness (N/m)" in message and "mass (kg)" in message


def test_out_of_bounds():
    message = _error(load_vehicle, "bad_bounds.toml")
    assert "bogie.mass" in message and "'-2500 kg'" in message and "> 0 kg" in message


def test_forgotten_unit_caught_by_plausibility_bound():
    # back_to_back = 1360 is read as 1360 m (numbers are SI): above the 2 m bound.
    message = _error(load_vehicle, "bad_bounds_unitless.toml")
    assert "wheelset.back_to_back" in message and "1360" in message and "< 2 m" in message


def test_toml_syntax_error_gives_line_and_column():
    message = _error(load_vehicle, "bad_syntax.toml")
    assert "line 46" in message and "column" in message
    assert "TOML syntax error" in message
    assert 'cz = "40 kN s/m' in message  # the offending line is shown


def test_unknown_unit():
    message = _error(load_vehicle, "bad_unit.toml")
    assert "primary.cz" in message and "unknown unit 'sec'" in message


def test_unknown_vehicle_kind_suggests():
    message = _error(load_vehicle, "bad_kind.toml")
    assert "kind" in message and "'bogie_cars'" in message and "did you mean 'bogie_car'" in message


def test_cross_field_check_names_key():
    message = _error(load_vehicle, "bad_cross_field.toml")
    assert "semi_wheelbase" in message and "bogie_semi_spacing" in message


def test_wrong_types():
    assert "wheelset.profile" in _error(load_vehicle, "bad_type.toml")
    message = _error(load_vehicle, "bad_table_type.toml")
    assert "primary.bump_stops" in message and "list of BumpStop tables" in message


def test_scenario_out_of_bounds_friction():
    message = _error(load_scenario, "bad_scenario_friction.toml")
    assert "friction.mu" in message and "1.5" in message and "<= 1" in message


def test_scenario_unknown_layout_name():
    message = _error(load_scenario, "bad_scenario_layout.toml")
    assert "layout" in message and "R450" in message and "R400" in message


def test_scenario_unknown_section_kind():
    message = _error(load_scenario, "bad_scenario_section.toml")
    assert "layout.sections[1].kind" in message and "did you mean 'curve'" in message


def test_unknown_vehicle_name_in_scenario(tmp_path):
    scenario = tmp_path / "s.toml"
    scenario.write_text('vehicle = "metro_bb"\ntrack = "rigid_cn60"\nlayout = "curves_yang2022:R400"\n'
                        '[run]\nduration = "1 s"\npreset = "fast"\n')
    with pytest.raises(ParameterError) as err:
        load_scenario(scenario)
    message = str(err.value)
    assert "s.toml" in message and "vehicle" in message and "metro_bb" in message and "metro_b" in message


def test_error_is_a_value_error():
    assert issubclass(ParameterError, ValueError)


def test_schema_objects_built_in_python_are_checked():
    with pytest.raises(FieldError, match="mass"):
        RigidBody(mass=-1.0, ixx=1.0, iyy=1.0, izz=1.0, cg_height=1.0)
    with pytest.raises(FieldError, match="wheel_mass"):
        Wheelset(mass=400.0, ixx=1.0, iyy=1.0, izz=1.0, rolling_radius=0.3, profile="S1002", back_to_back=1.37,
                 independent_wheels=True)


def test_key_lines_are_found_in_arrays_of_tables_and_inline_tables():
    from vtsim.params.loader import _locate

    text = "\n".join(["kind = 'x'", "[[modules]]", "position = 1", "[[modules]]", "position = 2",
                      "carbody = { mass = 1 }", "[layout]", "sections = [", "  { kind = 'tangent' },", "]"])
    assert _locate(text, "kind") == 1
    assert _locate(text, "modules[1].position") == 5
    assert _locate(text, "modules[1].carbody.mass") == 6
    assert _locate(text, "layout.sections[0].kind") == 8
    assert _locate(text, "layout.direction") == 7  # missing: its table header


def _scenario_with_output(tmp_path, output: str) -> Path:
    scenario = tmp_path / "s.toml"
    scenario.write_text('vehicle = "metro_b"\ntrack = "rigid_cn60"\nlayout = "curves_yang2022:R400"\n'
                        '[run]\ndistance = "300 m"\npreset = "fast"\n[output]\n' + output)
    return scenario


def test_patch_output_keys(tmp_path):
    s = load_scenario(_scenario_with_output(tmp_path, 'patch_distance = ["100 m", "0.23 km"]\n'
                                                      'patch_wheels = ["ws1.right", "ws2.right"]\n'))
    assert s.output.patch_distance == (100.0, 230.0) and s.output.patch_wheels == ("ws1.right", "ws2.right")
    s = load_scenario(_scenario_with_output(tmp_path, 'patch_wheels = "all"\n'))
    assert s.output.patch_wheels == ("all",) and s.output.patch_distance is None
    assert load_scenario(_scenario_with_output(tmp_path, "")).output.patch_wheels == ("leading",)
    # a window beyond the end of the run is accepted (a shortened run stores no patches)
    assert load_scenario(_scenario_with_output(tmp_path, 'patch_distance = ["400 m", "500 m"]\n'))


@pytest.mark.parametrize("output, key, expected", [
    ('patch_wheels = ["ws1.rigth"]\n', "output.patch_wheels[0]", "a wheel of vehicle 'metro_b'"),
    ('patch_wheels = ["ws5.left"]\n', "output.patch_wheels[0]", "'ws4.right'"),
    ('patch_wheels = ["ws1.left", "all"]\n', "output.patch_wheels", "wheel labels, or 'all' alone"),
    ('patch_wheels = [1, 2]\n', "output.patch_wheels[0]", "a non-empty string"),
    ('patch_distance = ["230 m", "100 m"]\n', "output.patch_distance", "strictly increasing"),
    ('patch_distance = ["100 m"]\n', "output.patch_distance", "at least 2"),
    ('patch_distance = ["100 m", "200 m", "250 m"]\n', "output.patch_distance", "two distances"),
    ('patch_distance = [100, "200 s"]\n', "output.patch_distance[1]", "length (m)"),
])
def test_bad_patch_output_keys_name_file_key_and_expectation(tmp_path, output, key, expected):
    with pytest.raises(ParameterError) as err:
        load_scenario(_scenario_with_output(tmp_path, output))
    message = str(err.value)
    assert "s.toml" in message and key in message and expected in message, message
