"""Schema features beyond the shipped sets: nonlinear suspension tables, dampers, tram chain checks, variants."""
from pathlib import Path

import pytest

from vtsim.params.loader import ParameterError, load_vehicle
from vtsim.params.schema import BuildContext, FieldError, build
from vtsim.params.schemas_scenario import Drive, Friction, Run
from vtsim.params.schemas_track import IRREGULARITIES, PsdIrregularity, SlabStructure
from vtsim.params.schemas_vehicle import Suspension, TramModules, YawDamper

DATA = Path(__file__).parent / "data" / "params"
CTX = BuildContext("test.toml")

SUSPENSION = {"kx": "1 MN/m", "ky": "1 MN/m", "kz": "1 MN/m", "lateral_semi_spacing": "1 m", "height": "0.5 m"}


def test_suspension_nonlinear_parts():
    data = dict(SUSPENSION,
                bump_stops=[{"direction": "y", "clearance": "30 mm", "stiffness": "2 MN/m"}],
                characteristics=[{"direction": "z", "displacement": ["-20 mm", "0 mm", "20 mm"],
                                  "force": ["-30 kN", "0 kN", "20 kN"]}],
                blow_off=[{"direction": "x", "velocity": "0.1 m/s", "force": "5 kN"}],
                damper_characteristics=[{"direction": "y", "velocity": ["-0.2 m/s", "0.2 m/s"],
                                         "force": ["-4 kN", "4 kN"]}])
    s = build(Suspension, data, CTX, "secondary")
    assert s.bump_stops[0].clearance == pytest.approx(0.03) and s.bump_stops[0].stiffness == 2e6
    assert s.characteristics[0].displacement == pytest.approx((-0.02, 0.0, 0.02))
    assert s.characteristics[0].force == pytest.approx((-3e4, 0.0, 2e4))
    assert s.blow_off[0].damping == pytest.approx(5e3 / 0.1)  # linear part below blow-off: F/v
    assert s.stiffness == (1e6, 1e6, 1e6) and s.damping == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("table, key", [
    ({"direction": "z", "displacement": ["0 mm", "0 mm"], "force": ["0 N", "1 N"]}, "characteristics[0].displacement"),
    ({"direction": "z", "displacement": ["0 mm", "1 mm"], "force": ["0 N"]}, "characteristics[0].force"),
])
def test_characteristic_tables_checked(table, key):
    with pytest.raises(ParameterError) as err:
        build(Suspension, dict(SUSPENSION, characteristics=[table]), CTX, "primary")
    assert f"primary.{key}" in str(err.value)


def test_one_entry_per_direction():
    stops = [{"direction": "y", "clearance": "30 mm", "stiffness": "2 MN/m"}] * 2
    with pytest.raises(ParameterError, match="primary.bump_stops"):
        build(Suspension, dict(SUSPENSION, bump_stops=stops), CTX, "primary")


def test_yaw_damper_blow_off_needs_both_values():
    with pytest.raises(FieldError, match="blow_off_force"):
        YawDamper(damping=1e5, lateral_semi_spacing=1.2, blow_off_velocity=0.05)


def _tram_data():
    import tomllib

    return tomllib.loads((Path(__file__).parents[1] / "vehicles" / "tram_lowfloor.toml").read_text())


def test_tram_must_end_with_a_modules():
    data = _tram_data()
    data["modules"] = data["modules"][:-1]  # ends with B3
    with pytest.raises(ParameterError, match="A modules at both ends"):
        build(TramModules, data, CTX)


def test_tram_modules_must_meet_at_their_ends():
    data = _tram_data()
    data["modules"][2]["position"] = "4.0 m"  # A2 moved 0.475 m rearwards
    with pytest.raises(ParameterError) as err:
        build(TramModules, data, CTX)
    assert "modules[2].position" in str(err.value) and "4.475 m" in str(err.value)


def test_b_module_has_no_bogie():
    data = _tram_data()
    data["modules"][1]["bogie_position"] = "0 m"
    with pytest.raises(ParameterError, match=r"modules\[1\]\.bogie_position"):
        build(TramModules, data, CTX)


def test_irregularity_variants():
    fra = build(PsdIrregularity, {"kind": "psd", "spectrum": "fra", "fra_class": 5}, CTX)
    assert fra.fra_class == 5
    with pytest.raises(ParameterError, match="fra_class"):
        build(PsdIrregularity, {"kind": "psd", "spectrum": "fra"}, CTX, "irregularities[0]")
    corrugation = build(IRREGULARITIES["corrugation"], {"kind": "corrugation", "wavelength": "45 mm",
                                                        "amplitude": "20 um", "start": "10 m", "end": "20 m"}, CTX)
    assert corrugation.amplitude == pytest.approx(2e-5) and corrugation.wavelength == pytest.approx(0.045)
    with pytest.raises(ParameterError, match="end"):
        build(IRREGULARITIES["corrugation"], {"kind": "corrugation", "wavelength": "45 mm", "amplitude": "20 um",
                                              "start": "20 m", "end": "10 m"}, CTX)


def test_friction_zone_needs_mu_or_factor():
    with pytest.raises(ParameterError, match=r"friction.zones\[0\].mu"):
        build(Friction, {"zones": [{"start": "0 m", "end": "10 m"}]}, CTX, "friction")


def test_run_needs_a_length_and_a_solver():
    with pytest.raises(ParameterError, match="run.duration"):
        build(Run, {"preset": "fast"}, CTX, "run")
    with pytest.raises(ParameterError, match="run.preset"):
        build(Run, {"duration": "1 s", "solver": "RK44"}, CTX, "run")
    run = build(Run, {"duration": "1 s", "preset": "fast", "time_step": "2e-4 s"}, CTX, "run")
    assert (run.solver_name, run.step) == ("GeneralizedAlpha", 2e-4)  # an explicit step overrides the preset's


def test_drive_on_all_wheelsets():
    drive = build(Drive, {"wheelsets": "all", "torque": "4200 N m"}, CTX, "drive[0]")
    assert drive.wheelsets is None and drive.torque == 4200.0
    with pytest.raises(ParameterError, match=r"drive\[0\].torque"):
        build(Drive, {"torque": "4200 N"}, CTX, "drive[0]")  # a force is not a torque


def test_slab_length_whole_number_of_fastener_bays():
    data = {"kind": "slab",
            "fastener": {"kx": "10 MN/m", "ky": "20 MN/m", "kz": "40 MN/m", "spacing": "0.65 m"},
            "slab": {"length": "9 m", "width": "3.15 m", "thickness": "0.5 m", "youngs_modulus": "36.5 GPa",
                     "poisson_ratio": 0.2, "density": "2500 kg/m^3"},
            "mortar": {"stiffness_per_area": "1250 MN/m^3"}}
    with pytest.raises(ParameterError, match="slab.length"):
        build(SlabStructure, data, CTX, "structure")


def test_independent_wheel_mass_counts_in_total():
    tram = load_vehicle("tram_lowfloor")
    ws = tram.bogie.wheelset
    assert ws.total_mass == pytest.approx(400 + 2 * 220)


def _all_schema_classes():
    import inspect

    from vtsim.params import common, schemas_scenario, schemas_track, schemas_vehicle
    from vtsim.params.schema import Schema

    for mod in (common, schemas_vehicle, schemas_track, schemas_scenario):
        for _, cls in inspect.getmembers(mod, inspect.isclass):
            if issubclass(cls, Schema) and cls is not Schema and cls.__module__ == mod.__name__:
                yield cls


def test_every_number_has_bounds_and_a_description():
    from vtsim.params.schema import field_specs

    for cls in _all_schema_classes():
        for f, spec in field_specs(cls):
            if spec.kind in ("quantity", "quantities", "quantity_or_table"):
                assert spec.bounds_text(), f"{cls.__name__}.{f.name} has no bounds"
            if spec.kind in ("quantity", "quantities", "quantity_or_table", "integer", "integers"):
                assert spec.doc, f"{cls.__name__}.{f.name} has no description"


def test_schema_reference_lists_every_key():
    from vtsim.params.schema import schema_reference
    from vtsim.params.schemas_scenario import ScenarioSettings
    from vtsim.params.schemas_vehicle import BogieCar

    text = schema_reference(BogieCar)
    assert "primary.kz: stiffness (N/m), >= 0 N/m; required" in text
    assert "lateral_bump_stop.clearance: length (m)" in text
    scenario = schema_reference(ScenarioSettings)
    assert "friction.gauge_corner.from: length (m)" in scenario
    assert "layout.sections[](kind=curve).radius" in scenario


def test_layout_sections_required():
    from vtsim.params.schemas_track import Layout

    with pytest.raises(ParameterError, match="layout.sections"):
        build(Layout, {"direction": "left"}, CTX, "layout")


def test_python_construction_accepts_quantity_strings():
    from vtsim.params.schemas_vehicle import RigidBody

    body = RigidBody(mass="32 t", ixx=5e4, iyy=1e6, izz=1e6, cg_height="1500 mm")
    assert (body.mass, body.cg_height) == (32000.0, 1.5)  # hand conversion
    assert isinstance(body.ixx, float)
    with pytest.raises(FieldError, match="mass"):
        RigidBody(mass="32 kN", ixx=1.0, iyy=1.0, izz=1.0, cg_height=1.0)
