"""What the engine models: a scenario is refused at load time where it asks for something the engine would ignore.

The schemas accept what a data sheet or paper gives; the engine (:mod:`vtsim.simulation`, :mod:`vtsim.vehicle.build`,
:mod:`vtsim.engine`) runs a 3D multibody model on rigid or flexible track. All three vehicle kinds run: a bogie
car, a tram of modules, and the vertical half car (``kind = "half_car"``) as its symmetric twin, one solid
wheelset under one body of twice its masses and suspension, each rail carrying the half car's one wheel
(:mod:`vtsim.vehicle.build`). Rather than run a different model than the one asked for, :func:`check_supported`
refuses, with one `ParameterError` naming the file, the key, the value and what is supported:

* a flexible track structure (ballasted or slab) run with an explicit solver (the rail's beam modes would need
  steps of about 1e-5 s: flexible track runs with the implicit presets ``fast`` or ``accurate``) or with the
  trapezoidal rule (it does not damp the track's massless coordinates in the vehicle's solver);
* a yaw damper's ``series_stiffness`` (the damper is built without its mounts);
* a curve's ``gauge_widening`` (the contact geometry is tabulated for the nominal gauge);
* a drive torque on a wheelset that does not exist, or on independent wheels;
* a run that takes the leading wheel past the end of its layout;
* ``[output] patch_wheels`` naming a wheel the vehicle does not have (a ``patch_distance`` window beyond the end
  of a shortened run is accepted: that run stores no patches);
* a profile file that cannot be read, is truncated, or whose points are not monotonic or cross themselves.

Informational keys are kept and not refused: titles, descriptions, references, [source] tables, the rail section
name and its beam properties (density, mass per length, area, second moments: used by flexible track models only).
"""
from __future__ import annotations

import math
from pathlib import Path

from vtsim.params.schema import NO_VALUE, FieldError, ParameterError, looks_like_path
from vtsim.params.schemas_scenario import IMPLICIT_SOLVERS
from vtsim.units import UnitError, format_quantity, parse_quantity

__all__ = ["check_supported", "check_profiles", "check_run_length", "patch_wheel_indices", "with_duration"]


def check_supported(scenario) -> None:
    """Refuse what the engine would not model (see the module docstring); return None when all is supported."""
    _check_vehicle(scenario)
    _check_track(scenario)
    _check_drive(scenario)
    check_run_length(scenario)
    _check_output(scenario)
    check_profiles(scenario)


def _check_vehicle(scenario) -> None:
    v, path = scenario.vehicle, scenario.vehicle_path
    if v.kind == "half_car":
        return  # no yaw damper: the engine runs its symmetric twin (vtsim.vehicle.build)
    prefix, yaw = ("yaw_damper", v.yaw_damper) if v.kind == "bogie_car" else ("bogie.yaw_damper", v.bogie.yaw_damper)
    if yaw is not None and yaw.series_stiffness is not None:
        raise ParameterError(path, f"{prefix}.series_stiffness", yaw.series_stiffness,
                             "no value: the engine builds the yaw damper without the stiffness of its mounts in "
                             "series (leave the key out)")


#: Solvers that can run a flexible track (implicit: the rail's beam modes are far above 1 / step).
#: The solvers a flexible track runs with. The track's coordinates in the vehicle's solver are massless (the rail's
#: motion at the wheels, :mod:`vtsim.engine.track_coupling`): the generalised-alpha method damps their spurious
#: high-frequency history (spectral radius 0.9), the trapezoidal rule does not, and the metro car on slab track
#: diverged with it after 0.12 s.
FLEXIBLE_TRACK_SOLVERS = ("GeneralizedAlpha",)


def _check_track(scenario) -> None:
    structure = scenario.track.structure
    if structure.kind != "rigid":
        from vtsim.track.structure import build_structure

        try:
            build_structure(scenario.track, length=1.0)
        except ValueError as exc:
            # the structure's messages start with the key they concern ("structure.fastener.kx = ...")
            text = str(exc)
            key = text.split(" ", 1)[0]
            raise ParameterError(scenario.track_path, key, NO_VALUE, text + f" (scenario {scenario.path})") from None
        solver = scenario.run.solver_name
        if solver not in FLEXIBLE_TRACK_SOLVERS:
            why = ("an explicit method would need steps of about 1e-5 s for the rail's beam modes"
                   if solver not in IMPLICIT_SOLVERS else
                   "the trapezoidal rule does not damp the track's massless coordinates in the vehicle's solver")
            raise ParameterError(scenario.path, "run.solver" if scenario.run.solver else "run.preset",
                                 scenario.run.solver or scenario.run.preset,
                                 f"an implicit solver for the {structure.kind} track "
                                 f"{Path(scenario.track_path).stem!r} "
                                 f"(preset 'fast' or 'accurate', or solver 'GeneralizedAlpha'): {why}")
    for i, section in enumerate(scenario.layout.sections):
        if getattr(section, "gauge_widening", 0.0):
            raise ParameterError(scenario.path, "layout", scenario.layout_name,
                                 f"a layout without gauge widening: section {i} (curve) has gauge_widening = "
                                 f"{section.gauge_widening * 1e3:g} mm, which the engine does not "
                                 "model (its contact geometry is tabulated for the nominal gauge); use 0 mm")


def _check_drive(scenario) -> None:
    wheelsets = scenario.vehicle.wheelsets
    for i, drive in enumerate(scenario.drive):
        for w in drive.wheelsets or ():
            if w > len(wheelsets):
                raise ParameterError(scenario.path, f"drive[{i}].wheelsets", list(drive.wheelsets),
                                     f"wheelset numbers 1..{len(wheelsets)} (the vehicle has {len(wheelsets)})")
        driven = wheelsets if drive.wheelsets is None else [wheelsets[w - 1] for w in drive.wheelsets]
        if any(p.wheelset.independent_wheels for p in driven):
            raise ParameterError(scenario.path, f"drive[{i}].wheelsets",
                                 "all" if drive.wheelsets is None else list(drive.wheelsets),
                                 "solid wheelsets: a drive torque on independent wheels is not modelled")
    controlled = {}
    for i, drive in enumerate(scenario.drive):
        if getattr(drive, "control", None) is None:
            continue
        for w in (range(1, len(wheelsets) + 1) if drive.wheelsets is None else drive.wheelsets):
            if w in controlled:
                raise ParameterError(scenario.path, f"drive[{i}].control", drive.control.kind,
                                     f"one controlled drive per wheelset: wheelset {w} is under the control of "
                                     f"drive[{controlled[w]}] already")
            controlled[w] = i


def _check_output(scenario) -> None:
    from vtsim.params.schemas_scenario import PATCH_WHEEL_ALIASES
    from vtsim.vehicle.build import build_topology

    out = scenario.output
    labels = [w.name for w in build_topology(scenario.vehicle).wheels]
    for i, name in enumerate(out.patch_wheels):
        if name not in PATCH_WHEEL_ALIASES and name not in labels:
            raise ParameterError(scenario.path, f"output.patch_wheels[{i}]", name,
                                 f"a wheel of vehicle {Path(scenario.vehicle_path).stem!r} ("
                                 f"{', '.join(repr(v) for v in labels)}), 'leading' or 'all'")


def patch_wheel_indices(names, wheel_labels, wheelsets) -> tuple:
    """Indices of the wheels ``[output] patch_wheels`` names (``"leading"``: those of the first wheelset)."""
    if tuple(names) == ("all",):
        return tuple(range(len(wheel_labels)))
    if tuple(names) == ("leading",):
        first = min(wheelsets)
        return tuple(i for i, ws in enumerate(wheelsets) if ws == first)
    return tuple(sorted(wheel_labels.index(n) for n in names))


def _vehicle_span(vehicle) -> tuple[float, float]:
    """(track position of the vehicle origin at t = 0, x of the leading wheel), m, as the simulation places it."""
    from vtsim.vehicle.build import build_topology, leading_wheel_x, start_position

    topology = build_topology(vehicle)
    return start_position(topology), leading_wheel_x(topology)


def check_run_length(scenario, source: str | None = None) -> None:
    """Refuse a run whose leading wheel would leave the layout before the end (the track beyond is extrapolated).

    Parameters
    ----------
    scenario : Scenario
    source : str, optional
        Where the run length comes from when not from the file (e.g. ``"--duration"``), for the message.
    """
    run = scenario.run
    start, x_lead = _vehicle_span(scenario.vehicle)
    distance = float(scenario.run_distance)
    length = float(scenario.layout.length)
    reach = start + x_lead + distance
    if reach <= length:
        return
    room = length - start - x_lead
    speed = scenario.speed
    speed_text = (f"{speed:.4g} m/s ({speed * 3.6:.4g} km/h)" if isinstance(speed, float)
                  else "the speed profile")
    if run.duration is not None:
        key, value = "run.duration", run.duration
        asked = f"duration {format_quantity(run.duration, 'time')} at speed {speed_text} covers " \
                f"{format_quantity(distance, 'length')}"
        limit = (f"at most {format_quantity(room / speed, 'time')}" if isinstance(speed, float)
                 else f"a run of at most {format_quantity(room, 'length')}")
    else:
        key, value = "run.distance", run.distance
        asked = f"distance {format_quantity(distance, 'length')}"
        limit = f"at most {format_quantity(room, 'length')}"
    where = f" (from {source})" if source else ""
    raise ParameterError(scenario.path, key, value,
                         f"a run that keeps the leading wheel on the layout{where}: {asked}, so the leading wheel "
                         f"(starting at s = {format_quantity(start + x_lead, 'length')}) would reach s = "
                         f"{format_quantity(reach, 'length')}, but layout {scenario.layout_name!r} is "
                         f"{format_quantity(length, 'length')} long (layout length); use {limit} or a longer layout")


def with_duration(scenario, value, *, source: str = "--duration"):
    """The scenario with its run length replaced by a duration, checked like the file's ``[run] duration``.

    Parameters
    ----------
    scenario : Scenario
    value : float or str
        Seconds, or a quantity string (``"2 s"``, ``"500 ms"``).
    source : str
        Where the value comes from (``"--duration"``), for the message.
    """
    from vtsim.params.schemas_scenario import Run

    spec = dict((f.name, s) for f, s in _specs(Run))["duration"]
    where = f"{scenario.path} ({source})"
    try:
        seconds = parse_quantity(value, "time")
    except UnitError as err:
        raise ParameterError(where, "run.duration", value, f"{spec.expected_text()}; {err}") from None
    if not (math.isfinite(seconds) and spec.within_bounds(seconds)):
        raise ParameterError(where, "run.duration", value, spec.expected_text())
    try:
        run = scenario.run.replace(duration=seconds, distance=None)
    except FieldError as err:
        raise ParameterError(where, f"run.{err.key}", err.value, err.expected) from None
    import dataclasses

    changed = dataclasses.replace(scenario, settings=scenario.settings.replace(run=run))
    check_run_length(changed, source=source)
    return changed


def _specs(cls):
    from vtsim.params.schema import field_specs

    return field_specs(cls)


# --- profiles -------------------------------------------------------------------------------------------------------


def _profile_entries(scenario):
    v = scenario.vehicle
    if v.kind == "bogie_car":
        yield scenario.vehicle_path, "wheelset.profile", v.wheelset.profile, "wheel"
    elif v.kind == "tram_modules":
        yield scenario.vehicle_path, "bogie.wheelset.profile", v.bogie.wheelset.profile, "wheel"
    elif v.kind == "half_car":
        yield scenario.vehicle_path, "wheel.profile", v.wheel.profile, "wheel"
    yield scenario.track_path, "rail.profile", scenario.track.rail.profile, "rail"


def check_profiles(scenario) -> None:
    """Read every profile the vehicle and track name and refuse one that cannot be used.

    A file (resolved against the folder of the parameter file naming it, as the simulation does) is read by
    :func:`vtsim.profiles.read`, which refuses a missing, truncated, reversing or self-intersecting point list with
    the file and line; a name must be one of the standard generators of :mod:`vtsim.profiles`.
    """
    from vtsim import profiles

    for owner, key, name, kind in _profile_entries(scenario):
        path = Path(name)
        if not path.is_absolute():
            path = Path(owner).parent / path
        if path.suffix and path.is_file():
            try:
                profiles.read(path, kind=kind)
            except (ValueError, OSError) as err:
                raise ParameterError(owner, key, name, f"a readable {kind} profile file; {err}") from None
            continue
        if looks_like_path(name):
            raise ParameterError(owner, key, name, f"an existing {kind} profile file (not found: {path}) or a "
                                 "standard profile name")
        try:
            profiles.wheel_profile(name) if kind == "wheel" else profiles.rail_profile(name)
        except ValueError as err:
            raise ParameterError(owner, key, name, f"a {kind} profile file or a standard profile name ({err})") \
                from None
