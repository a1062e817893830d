"""Scenario -> run -> Results: the main job of vtsim.

Five lines from Python::

    import vtsim
    scenario = vtsim.load_scenario("metro_curve_R400")
    results = vtsim.simulate(scenario)
    results.save("R400.h5")
    print(results["wheel.Y_over_Q"].max())

or from the shell: ``vtsim run metro_curve_R400``.
"""
from __future__ import annotations

import platform
import time
from dataclasses import asdict, is_dataclass
from pathlib import Path

import numpy as np

from vtsim.results import Results

#: Grid of the contact tables (m, rad): beyond the flangeway clearance (about +-9 mm) into flange climb, and beyond
#: the angle of attack of a bogie in a 50 m curve (about 20 mrad). Spacing 0.125 mm x 2 mrad (401 x 41 nodes, about
#: 3.5 s and 72 MB to build for S1002 / 60E1; its error against the direct trace line is in docs/geometry.md). The
#: table smooths a contact jump over one dy cell and fades the flange contact in over two: at 0.05 mm spacing the
#: Manchester vehicle's leading wheelset chattered at the flange root in R = 400 m (Q 0-240 kN at RK44 2.5e-4 s).
TABLE_DY = (-0.025, 0.025)
TABLE_N_DY = 401
TABLE_YAW = (-0.04, 0.04)
TABLE_N_YAW = 41
# On a flexible track the rails roll (5-10 mrad under the metro car's flanging wheelset on the slab track), and a
# wheel's roll relative to its rail is then too large for the first-order correction from roll 0: the table gets
# roll slices (vtsim.geometry.table, module docstring), in the pair frame, where a rail rolling outwards (the
# gauge widening) is a positive roll of either wheel relative to it. Beyond the slices: first order from the last.
TABLE_ROLL_FLEXIBLE = (-0.005, 0.015)
TABLE_N_ROLL_FLEXIBLE = 5

#: Suffixes of a results file (HDF5, and the NumPy archive of earlier versions).
RESULTS_SUFFIXES = (".h5", ".hdf5", ".npz")

#: Length over which synthesised random irregularities fade in ahead of the vehicle's starting position, m.
IRREGULARITY_FADE_IN = 10.0


def _profile(name: str, kind: str, base: Path | None, file: str, key: str, inclination: float = 0.0):
    """A profile from a file (relative to ``base``; a rail file with ``inclination`` built in, as a slope) or a
    generated standard profile (upright); errors name the parameter file and key."""
    from vtsim import profiles
    from vtsim.params.schema import ParameterError, looks_like_path

    path = Path(name)
    if base is not None and not path.is_absolute():
        candidate = base / path
        if candidate.suffix and candidate.is_file():
            path = candidate
    try:
        if path.suffix and path.is_file():
            return profiles.read(path, kind=kind, inclination=inclination if kind == "rail" else 0.0)
        if looks_like_path(name):
            raise ParameterError(file, key, name, f"an existing {kind} profile file (looked for {path})")
        if kind == "wheel":
            return profiles.wheel_profile(name)
        return profiles.rail_profile(name, inclination=0.0)
    except ParameterError:
        raise
    except ValueError as exc:
        raise ParameterError(file, key, name, f"a readable {kind} profile ({exc})") from None


def wheel_parameters(vehicle):
    """The table of a vehicle that gives its wheels (profile, flange_back, rolling_radius, back_to_back).

    Returns
    -------
    (Wheelset or SingleWheel, str)
        The table and its key in the vehicle file, for messages: ``wheelset`` of a bogie car,
        ``bogie.wheelset`` of a tram, ``wheel`` of a half car (whose twin wheelset has two of that wheel).
    """
    kind = getattr(vehicle, "kind", None)
    if kind == "half_car":
        return vehicle.wheel, "wheel"
    if kind == "tram_modules":
        return vehicle.bogie.wheelset, "bogie.wheelset"
    return vehicle.wheelset, "wheelset"


def build_pair(scenario):
    """Wheel–rail pair of the scenario's vehicle on its track.

    A generated rail profile is upright and canted by the track's ``rail.inclination``; a rail profile file is
    canted by the difference to ``rail.profile_inclination``, the inclination already in its points. The wheel's
    flange back face is put at ``wheelset.flange_back`` from the taping line when that key is given. The wheel
    comes from :func:`wheel_parameters` (a half car's ``[wheel]``).

    Returns
    -------
    vtsim.geometry.WheelRailPair
    """
    from vtsim.geometry import WheelRailPair
    from vtsim.params.schema import ParameterError
    from vtsim.profiles.readers import says_canted

    wheelset, prefix = wheel_parameters(scenario.vehicle)
    rail = scenario.track.rail
    vfile, tfile = str(scenario.vehicle_path), str(scenario.track_path)
    wheel = _profile(wheelset.profile, "wheel", Path(scenario.vehicle_path).parent, vfile, f"{prefix}.profile")
    if wheelset.flange_back is not None:
        try:
            wheel = wheel.with_flange_back(-wheelset.flange_back)
        except ValueError as exc:
            raise ParameterError(vfile, f"{prefix}.flange_back", wheelset.flange_back,
                                 f"a flange back face behind the flange of {wheel.name!r} ({exc})") from None
    built_in = 0.0 if rail.profile_inclination is None else float(np.tan(rail.profile_inclination))
    rail_prof = _profile(rail.profile, "rail", Path(scenario.track_path).parent, tfile, "rail.profile", built_in)
    if rail.profile_inclination is None and says_canted(rail_prof.comment):
        raise ParameterError(tfile, "rail.profile_inclination", None,
                             f"a value: the profile file says {rail_prof.comment!r}; give the inclination built "
                             "into its points (e.g. \"1:40\"), or 0 if it is upright", missing=True)
    return WheelRailPair(wheel, rail_prof, nominal_radius=wheelset.rolling_radius, gauge=rail.gauge,
                         back_to_back=wheelset.back_to_back, rail_inclination=float(np.tan(rail.inclination)))


def build_geometry(scenario):
    """Wheel–rail pair (:func:`build_pair`) and contact table of the scenario's vehicle on its track.

    The table comes from the user's cache when an earlier run built it for the same profiles, pair parameters, grid
    and geometry code (:mod:`vtsim.geometry.table_cache`; ``VTSIM_TABLE_CACHE=0`` builds it every time). On a
    flexible track it has roll slices (``TABLE_ROLL_FLEXIBLE``), for the rails' roll.

    Returns
    -------
    pair : vtsim.geometry.WheelRailPair
    table : vtsim.geometry.table.ContactTable
    """
    from vtsim.geometry.table_cache import cached_table

    pair = build_pair(scenario)
    if scenario.track.structure.kind != "rigid":
        return pair, cached_table(pair, TABLE_DY, TABLE_N_DY, TABLE_YAW, TABLE_N_YAW, roll_range=TABLE_ROLL_FLEXIBLE,
                                  n_roll=TABLE_N_ROLL_FLEXIBLE)
    return pair, cached_table(pair, TABLE_DY, TABLE_N_DY, TABLE_YAW, TABLE_N_YAW)


def build_contact_model(scenario, layout):
    """The scenario's contact model, with one friction model per rail (left, right).

    Friction profiles across the rail and zones along the track may apply to one rail only (a lubricated high
    rail, Yang et al. 2022); ``ContactInput.friction_index`` (0 left, 1 right) picks the rail's model per patch. The outer
    rail is that of the first curve of the layout (the right rail in a left-hand curve).
    """
    from vtsim.contact import ContactModel, FrictionModel, Material

    mat = scenario.material
    # One elastic pair for wheel and rail: the kernels assume quasi-identical bodies (Kalker 1990, ch. 1); take the
    # mean of the two moduli.
    e = 0.5 * (mat.wheel.youngs_modulus + mat.rail.youngs_modulus)
    nu = 0.5 * (mat.wheel.poisson_ratio + mat.rail.poisson_ratio)
    material = Material(E=e, nu=nu)
    direction = next((sec.direction for sec in layout.sections if sec.kind == "curve"), 1)
    outer = "right" if direction > 0 else "left"
    frictions = tuple(FrictionModel.from_settings(scenario.friction, rail=(side, "outer" if side == outer else "inner"))
                      for side in ("left", "right"))
    c = scenario.contact
    friction = frictions[0] if frictions[0] == frictions[1] else frictions
    return ContactModel(normal=c.normal, tangential=c.tangential, material=material, nx=c.nx, ny=c.ny,
                        friction=friction)


def build_layout(scenario):
    """The :class:`vtsim.track.Layout` of the scenario (extrapolated beyond its ends for the vehicle's overhang)."""
    from vtsim.track import Layout

    rail = scenario.track.rail
    return Layout(scenario.layout.to_sections(), gauge=rail.gauge, extrapolate=True,
                  lateral_base=rail.gauge + 0.065)


def _speed_reference(scenario, start_s):
    from vtsim.engine.model import SpeedTable
    from vtsim.params.schemas_scenario import SpeedProfile

    if isinstance(scenario.speed, SpeedProfile):
        table_s = np.asarray(scenario.speed.distance) + start_s
        table_v = np.asarray(scenario.speed.speed)
        return float(table_v[0]), SpeedTable(table_s, table_v)
    v = float(scenario.speed)
    if not scenario.run.hold_speed:
        return v, None       # free running from the initial speed
    return v, SpeedTable([0.0], [v])


def _torques(scenario, n_wheelsets, start_s, controlled=False):
    """``(wheelset index, T(t, s))`` of the ``[[drive]]`` torque tables without control (with ``controlled``: the
    demand of those with control)."""
    from vtsim.params.schemas_scenario import TorqueSchedule

    out = []
    for drive in scenario.drive:
        if _in_loop(drive) != controlled or drive.torque is None:
            continue
        wheelsets = range(n_wheelsets) if drive.wheelsets is None else [i - 1 for i in drive.wheelsets]
        tq = drive.torque
        if isinstance(tq, TorqueSchedule):
            if tq.time is not None:
                xs, ys = np.asarray(tq.time), np.asarray(tq.torque)
                fn = (lambda xs, ys: (lambda t, s: float(np.interp(t, xs, ys))))(xs, ys)
            else:
                xs, ys = np.asarray(tq.distance) + start_s, np.asarray(tq.torque)
                fn = (lambda xs, ys: (lambda t, s: float(np.interp(s, xs, ys))))(xs, ys)
        else:
            value = float(tq)
            fn = (lambda v: (lambda t, s: v))(value)
        for i in wheelsets:
            if not 0 <= i < n_wheelsets:
                raise ValueError(f"scenario {scenario.name}: [[drive]] wheelsets names wheelset {i + 1}; the "
                                 f"vehicle has {n_wheelsets}")
            out.append((i, fn))
    return out


def _in_loop(drive) -> bool:
    """Whether a ``[[drive]]`` table runs through the traction loop: with control, a characteristic, a drivetrain
    or friction brakes."""
    return any(getattr(drive, key, None) is not None for key in ("control", "characteristic", "drivetrain")) \
        or getattr(drive, "braking_by", "motor") != "motor"


def _drive_control(scenario, n_wheelsets, start_s, radius, speed):
    """The :class:`vtsim.traction.loop.DriveControl` of the ``[[drive]]`` tables with ``control`` or a
    ``characteristic`` (None without); ``radius`` the nominal rolling radius (m), ``speed`` the initial one."""
    from vtsim.traction.loop import ControlledDrive, DriveControl, controller_from_settings, demand_from_characteristic

    demands = iter(_torques(scenario, n_wheelsets, start_s, controlled=True))
    drives = []
    for drive in scenario.drive:
        if not _in_loop(drive):
            continue
        wheelsets = tuple(range(n_wheelsets)) if drive.wheelsets is None else tuple(i - 1 for i in drive.wheelsets)
        if drive.torque is not None:
            items = [next(demands) for _ in wheelsets]
            fn = items[0][1]
            demand = (lambda fn: (lambda t, s, v: fn(t, s)))(fn)
        else:
            demand = demand_from_characteristic(drive.characteristic, drive.demand, radius, drive.braking,
                                                start_s=start_s)
        control = drive.control
        drives.append(ControlledDrive(wheelsets=wheelsets, demand=demand,
                                      controller=controller_from_settings(control),
                                      reference=control.reference if control is not None else "vehicle",
                                      drivetrain=drive.drivetrain.build() if drive.drivetrain is not None else None,
                                      braking_by=drive.braking_by))
    if not drives:
        return None
    return DriveControl(drives, wheelset_names=[f"ws{i + 1}" for i in range(n_wheelsets)], initial_speed=speed)


#: Steps per passage of the shortest irregularity feature that a preset keeps (a feature passes in length / speed):
#: the metro car at 60 km/h over a dipped weld 0.5 m long and 1 mm deep (a 30 ms passage) has its peak wheel load
#: within 4.5 % of RK44 at 1e-4 s with 30 steps (1 ms) and within 0.7 % with 120 (2.5e-4 s).
STEPS_PER_FEATURE = 40


def shortest_feature_time(scenario) -> float | None:
    """Time (s) the vehicle takes to pass the shortest irregularity feature of the scenario at its highest speed:
    a defect's length, a corrugation's wavelength, a spectrum's shortest wavelength (None on smooth track)."""
    from vtsim.params.schemas_scenario import SpeedProfile

    lengths = []
    for it in scenario.irregularities:
        kind = getattr(it, "kind", None)
        if kind == "defect":
            lengths.append(it.length)
        elif kind == "corrugation":
            lengths.append(it.wavelength)
        elif kind == "psd":
            lengths.append(it.wavelength_min)
    if not lengths:
        return None
    speed = max(scenario.speed.speed) if isinstance(scenario.speed, SpeedProfile) else float(scenario.speed)
    return min(lengths) / max(speed, 0.1)


def _solver_settings(scenario):
    from vtsim.engine.model import SolverSettings
    from vtsim.params.schemas_scenario import (DEFAULT_NEWTON_TOLERANCE, DEFAULT_SPECTRAL_RADIUS,
                                               FLEXIBLE_TRACK_SPECTRAL_RADIUS)

    run = scenario.run
    names = {"RK44": "rk44", "DOPRI5": "dopri5", "ODE23": "ode23", "GeneralizedAlpha": "generalized_alpha",
             "TrapezoidalIndex2": "trapezoidal_index2"}
    method = names[run.solver_name]
    step = run.step
    if run.preset is not None and run.time_step is None:
        # A preset's step is chosen by accuracy: it also resolves the shortest feature of the track irregularity.
        passage = shortest_feature_time(scenario)
        if passage is not None:
            step = min(step, passage / STEPS_PER_FEATURE)
    output_step = max(step, 1e-3)
    tolerance = run.newton_tolerance if run.newton_tolerance is not None else DEFAULT_NEWTON_TOLERANCE
    if run.spectral_radius is not None:
        rho = run.spectral_radius
    elif scenario.track.structure.kind != "rigid":
        rho = FLEXIBLE_TRACK_SPECTRAL_RADIUS   # the track's massless coordinates need the damping (the constant's note)
    else:
        rho = DEFAULT_SPECTRAL_RADIUS
    return SolverSettings(method=method, step=step, output_step=output_step, newton_tolerance=tolerance,
                          spectral_radius=rho, patch_every=int(scenario.output.patch_every))


def _patch_output(scenario, topology):
    """Where the recorder stores patch distributions (the scenario's ``[output] patch_*`` keys)."""
    from vtsim.engine.recorder import PatchOutput
    from vtsim.params.supported import patch_wheel_indices

    out = scenario.output
    wheels = patch_wheel_indices(out.patch_wheels, [w.name for w in topology.wheels],
                                 [w.wheelset for w in topology.wheels])
    return PatchOutput(every=int(out.patch_every), distance=out.patch_distance, wheels=wheels)


def _plain(obj):
    """JSON-friendly form of a parameter object (dataclasses to dicts, paths to strings)."""
    if is_dataclass(obj):
        return {k: _plain(v) for k, v in asdict(obj).items()}
    if isinstance(obj, dict):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    return obj


def _track_window(coupling) -> dict | None:
    """What the flexible track window of a run was (None on rigid track)."""
    if coupling is None:
        return None
    st = coupling.structure
    return {"kind": st.kind, "length": st.length, "dof": st.n_dof, "coupled_dof": coupling.n_coupled,
            "shift_distance": coupling.shift_distance, "shifts": coupling.shifts, "description": st.describe()}


def simulate(scenario, *, duration: float | None = None, progress: bool = False, limits=None, window=None,
             evaluation_cost: bool = False):
    """Run a scenario and return its :class:`~vtsim.results.Results`.

    Parameters
    ----------
    scenario : vtsim.params.Scenario or str
        A loaded scenario, or a name or path for :func:`vtsim.load_scenario`.
    duration : float (s) or str, optional
        Override the scenario's run length; checked like the file's ``[run] duration`` (bounds, unit, and the
        leading wheel staying on the layout).
    progress : bool
        Show a progress bar on stderr.
    limits : vtsim.engine.model.FailureLimits, optional
    window : vtsim.engine.assemble.TrackWindow, optional
        Size of the modelled window of a flexible track (default: ``TrackWindow()``).
    evaluation_cost : bool
        After the run, time one evaluation of Exudyn's right-hand side at the last state, by part (vtsim's force
        function, each connector type, the callback, the bodies and loads), into ``metadata["evaluation_cost"]``
        (s; :func:`vtsim.engine.diagnostics.right_hand_side_cost`; rigid track only, a few seconds).

    Returns
    -------
    Results
        ``metadata["status"]`` is ``"completed"``, or ``"derailed"``, ``"lost_contact"``, ``"diverged"`` or
        ``"interrupted"`` (:data:`vtsim.engine.model.STATUSES`) with ``metadata["failure"]`` saying when (t, s),
        where (which wheel or body) and why; the channels hold everything computed until then.
    """
    from vtsim import __version__
    from vtsim.engine import build_and_run
    from vtsim.params import load_scenario
    from vtsim.progress import ProgressBar
    from vtsim.track import build_irregularity
    from vtsim.params.supported import with_duration
    from vtsim.vehicle.build import build_topology, start_position

    if isinstance(scenario, (str, Path)):
        scenario = load_scenario(scenario)
    if duration is not None:
        scenario = with_duration(scenario, duration, source="simulate(duration=...)")
    wall0 = time.perf_counter()
    pair, table = build_geometry(scenario)
    topology = build_topology(scenario.vehicle, name=Path(scenario.vehicle_path).stem,
                              half_spacing=pair.wheel_half_spacing)
    layout = build_layout(scenario)
    contact_model = build_contact_model(scenario, layout)
    xs = np.array([b.position[0] for b in topology.bodies])
    start_s = start_position(topology)
    v0, speed_ref = _speed_reference(scenario, start_s)
    duration = float(scenario.run_duration)
    irregularity = None
    if scenario.irregularities:
        # The vehicle starts in equilibrium on smooth rails: random irregularities begin just ahead of the leading
        # wheelset and fade in over IRREGULARITY_FADE_IN metres (defects stay where the scenario puts them).
        s_front = start_s + xs.max() + 1.0
        irregularity = build_irregularity(scenario.irregularities, layout.length + 100.0 - s_front, start=s_front,
                                          fade_in=IRREGULARITY_FADE_IN)
    solver = _solver_settings(scenario)
    torques = _torques(scenario, topology.n_wheelsets, start_s)
    traction = _drive_control(scenario, topology.n_wheelsets, start_s, pair.nominal_radius, v0)
    patches = _patch_output(scenario, topology)
    bar = ProgressBar(duration, label=scenario.name) if progress else None
    outcome = build_and_run(topology, layout, table, contact_model, v0, duration=duration, solver=solver,
                            irregularity=irregularity, start_s=start_s, nominal_half_spacing=pair.wheel_half_spacing,
                            speed_reference=speed_ref, torques=torques, limits=limits, progress=bar,
                            patches=patches, track=scenario.track, window=window, traction=traction,
                            energy=scenario.output.energy, evaluation_cost=evaluation_cost)
    from importlib.metadata import version

    metadata = {
        "title": scenario.settings.title,
        "scenario_name": scenario.name,
        "scenario_file": str(scenario.path),
        "reference": scenario.settings.reference,
        "status": outcome.status,
        "failure": outcome.message,
        "duration": duration,
        "simulated_time": float(outcome.time[-1]) if len(outcome.time) else 0.0,
        "wall_time": time.perf_counter() - wall0,
        "solve_wall_time": outcome.wall_time,
        "element_wall_time": outcome.element_time,
        "force_evaluations": outcome.evaluations,
        "jacobian_evaluations": int(getattr(outcome.assembly.model, "jacobians", 0)),
        "solver": _plain(solver),
        "patches": {"every": patches.every, "distance": patches.distance,
                    "wheels": [topology.wheels[i].name for i in patches.wheels]},
        "solver_used": dict(getattr(outcome.assembly.model, "solver_used", {})),
        "track_window": _track_window(outcome.assembly.model.track),
        "contact_model": {"normal": contact_model.normal_name, "tangential": contact_model.tangential_name,
                          "nx": contact_model.nx, "ny": contact_model.ny},
        "speed_initial": v0,
        "start_s": start_s,
        "static_wheel_load": outcome.static_wheel_load.tolist(),
        **({"evaluation_cost": outcome.evaluation_cost} if outcome.evaluation_cost is not None else {}),
        "parameters": {"vehicle": _plain(scenario.vehicle), "track": _plain(scenario.track),
                       "layout": _plain(scenario.layout), "settings": _plain(scenario.settings)},
        "versions": {"vtsim": __version__, "exudyn": version("exudyn"), "numpy": np.__version__,
                     "python": platform.python_version()},
    }
    return Results(time=outcome.time, channels=outcome.channels, units=outcome.units, labels=outcome.labels,
                   metadata=metadata, patches=outcome.patches)


def results_path(scenario, out=None) -> Path:
    """The results file a run will write, checked before the run starts.

    Parameters
    ----------
    scenario : Scenario
    out : path-like, optional
        A results file (``.h5``, or ``.npz`` for the NumPy format of earlier versions) or a folder
        (``vtsim run --out``); default: the scenario's ``[output] results``, else ``./results/<scenario>.h5``.

    Raises
    ------
    ParameterError
        When the file could not be written: a file stands where a folder is needed, the folder cannot be created or
        is not writable, or the file exists and is read-only.
    """
    from vtsim.params import ParameterError

    if out is None:
        target = scenario.output.results
        source, key, value = scenario.path, "output.results", target
        out = Path(target) if target else Path("results") / f"{scenario.name}.h5"
    else:
        source, key, value = f"{scenario.path} (--out)", "output.results", str(out)
    out = Path(out).expanduser()
    if out.suffix.lower() not in RESULTS_SUFFIXES:  # a folder
        out = out / f"{scenario.name}.h5"
    problem = _unwritable(out)
    if problem:
        raise ParameterError(source, key, value, f"a results file (.h5) or folder that can be written: {problem}")
    return out


def _unwritable(path: Path) -> str | None:
    """Why ``path`` could not be written (None when it can): checked without creating anything."""
    import os

    if path.is_dir():
        return f"{path} is a folder"
    if path.exists():
        return None if os.access(path, os.W_OK) else f"{path} exists and is read-only"
    folder = path.parent
    while not folder.exists():
        if folder.parent == folder:
            return f"no existing folder above {path}"
        folder = folder.parent
    if not folder.is_dir():
        return f"{folder} is a file, not a folder"
    if not os.access(folder, os.W_OK | os.X_OK):
        return f"folder {folder} is not writable"
    return None


def save_results(results, path) -> tuple[Path, str | None]:
    """Save ``results`` to ``path``; when that fails, to a fallback file, so that a finished run is never lost.

    The fallback is the file of the same name in the current folder, else in the temporary folder (a time stamp is added
    when the name exists).

    Returns
    -------
    (pathlib.Path, str or None)
        The file written and, when it is the fallback, a message naming both files and the reason.
    """
    import tempfile

    path = Path(path)
    results.metadata["results_file"] = str(path)
    try:
        return results.save(path), None
    except (OSError, ValueError) as err:
        reason = f"{type(err).__name__}: {err}"
    stamp = time.strftime("%Y%m%d-%H%M%S")
    for folder in (Path.cwd(), Path(tempfile.gettempdir())):
        candidate = folder / path.name
        if candidate.exists():
            candidate = folder / f"{path.stem}-{stamp}{path.suffix}"
        results.metadata["results_file"] = str(candidate)
        try:
            saved = results.save(candidate)
        except (OSError, ValueError):
            continue
        return saved, f"could not write the results to {path} ({reason}); saved them to {saved} instead"
    raise OSError(f"could not write the results to {path} ({reason}), nor to the current or the temporary folder")


def run_scenario(scenario, *, out=None, plots: bool = True, progress: bool = True, duration=None):
    """Run a scenario, save its results file and (optionally) its plots: what ``vtsim run`` does.

    Everything that can be checked before the run is: the scenario (at load), the run length and the results
    path. The results are always saved, whatever the status of the run (see :func:`save_results`).

    Parameters
    ----------
    scenario : Scenario or str
    out : path-like, optional
        Results file (``.h5``) or a folder; default: the scenario's ``[output] results`` or
        ``./results/<scenario>.h5``.
    plots : bool
    progress : bool
    duration : float (s) or str, optional
        Override the run length (``"2 s"``), checked like the file's ``[run] duration``.

    Returns
    -------
    (Results, pathlib.Path)
    """
    import sys

    from vtsim.params import load_scenario
    from vtsim.params.supported import with_duration

    if isinstance(scenario, (str, Path)):
        scenario = load_scenario(scenario)
    if duration is not None:
        scenario = with_duration(scenario, duration, source="--duration")
    path = results_path(scenario, out)
    results = simulate(scenario, progress=progress)
    path, note = save_results(results, path)
    if note:
        print(f"vtsim: {note}", file=sys.stderr)
    if plots and scenario.output.plots and results.n_steps > 1:
        from vtsim.plot.curving import plot_results

        try:
            plot_results(results, path.with_name(path.stem + "_plots"))
        except (OSError, ValueError) as err:  # the results are saved; a plot is not worth losing them
            print(f"vtsim: plots not written ({type(err).__name__}: {err}); results are in {path}", file=sys.stderr)
    return results, path
