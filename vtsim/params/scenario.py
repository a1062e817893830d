"""The validated scenario: settings plus the loaded vehicle, track and layout, and a readable summary.

Built by :func:`vtsim.params.loader.load_scenario`; everything in it is SI.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from vtsim.params.common import STEEL
from vtsim.params.schema import ParameterError
from vtsim.params.schemas_scenario import Material, ScenarioSettings, SpeedProfile
from vtsim.params.schemas_track import Layout, Track
from vtsim.units import format_quantity

__all__ = ["Scenario", "with_payload"]


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: its settings and the loaded vehicle, track and layout (all SI).

    Attributes
    ----------
    name : str
    path : pathlib.Path
    settings : ScenarioSettings
        Everything the file says (friction, contact, run, output, irregularities, drive).
    vehicle : BogieCar, TramModules or HalfCar
    track : Track
    layout : Layout
    layout_name : str
        ``"file:name"``, ``"name"`` or ``"inline"``.
    vehicle_path, track_path : pathlib.Path
    """

    name: str
    path: Path
    settings: ScenarioSettings
    vehicle: object
    track: Track
    layout: Layout
    layout_name: str
    vehicle_path: Path
    track_path: Path

    @property
    def friction(self):
        """The [friction] settings (`Friction`)."""
        return self.settings.friction

    @property
    def contact(self):
        """The contact model choice (`Contact`)."""
        return self.settings.contact

    @property
    def run(self):
        """Run length and solver (`Run`)."""
        return self.settings.run

    @property
    def output(self):
        """What to write (`Output`)."""
        return self.settings.output

    @property
    def irregularities(self):
        """Rail irregularities (tuple of PSD, defect, corrugation or file entries)."""
        return self.settings.irregularities

    @property
    def drive(self):
        """Traction and braking torques (tuple of `Drive`)."""
        return self.settings.drive

    def with_settings(self, **changes) -> "Scenario":
        """A copy with some settings changed (e.g. ``speed=20.0``, ``friction=...``), checked again.

        The vehicle, track and layout stay as loaded; use it for parameter sweeps over run settings. The copy is
        checked against what the engine models (:func:`vtsim.params.supported.check_supported`) as a loaded
        scenario is.
        """
        import dataclasses

        from vtsim.params.supported import check_supported

        changed = dataclasses.replace(self, settings=self.settings.replace(**changes))
        check_supported(changed)
        return changed

    @property
    def speed(self):
        """Constant speed (m/s) or a `SpeedProfile`."""
        return self.settings.speed

    @property
    def material(self) -> Material:
        """Wheel and rail elastic constants: the scenario's [material], else steel wheels on the track's rail."""
        if self.settings.material is not None:
            return self.settings.material
        rail = self.track.rail
        return Material(wheel=STEEL, rail=STEEL.replace(youngs_modulus=rail.youngs_modulus,
                                                        poisson_ratio=rail.poisson_ratio))

    def speed_at(self, distance: float) -> float:
        """Speed (m/s) at a distance along the track (constant, or the profile interpolated linearly)."""
        if isinstance(self.speed, SpeedProfile):
            import numpy as np

            return float(np.interp(distance, self.speed.distance, self.speed.speed))
        return float(self.speed)

    def time_at_distance(self, distance):
        """Time (s) to reach a distance (m) from the start, exact for the piecewise-linear speed profile.

        On a segment where v grows linearly with s, dt = ds / v integrates to (s1 - s0) ln(v1 / v0) / (v1 - v0);
        beyond the last point the last speed holds. A constant speed gives distance / speed.
        """
        import numpy as np

        if not isinstance(self.speed, SpeedProfile):
            return np.asarray(distance, dtype=float) / self.speed
        s, v = self._profile_table()
        with np.errstate(divide="ignore", invalid="ignore"):
            dv = np.diff(v)
            ratio = np.where(np.abs(dv) > 1e-12 * v[1:], np.log(v[1:] / v[:-1]) / dv, 1.0 / v[1:])
        t = np.concatenate([[0.0], np.cumsum(np.diff(s) * ratio)])
        d = np.asarray(distance, dtype=float)
        # Interpolating t(s) linearly between the profile points is not exact: refine inside each segment.
        return np.where(d <= s[-1], self._segment_time(s, v, t, d), t[-1] + (d - s[-1]) / v[-1])

    @staticmethod
    def _segment_time(s, v, t, d):
        import numpy as np

        i = np.clip(np.searchsorted(s, d, side="right") - 1, 0, len(s) - 2)
        vd = v[i] + (v[i + 1] - v[i]) * (d - s[i]) / (s[i + 1] - s[i])
        dv = v[i + 1] - v[i]
        slope = dv / (s[i + 1] - s[i])
        with np.errstate(divide="ignore", invalid="ignore"):
            exact = np.where(np.abs(slope) > 1e-12, np.log(vd / v[i]) / slope, (d - s[i]) / v[i])
        return t[i] + exact

    def _profile_table(self):
        import numpy as np

        s = np.concatenate([[0.0], self.speed.distance]) if self.speed.distance[0] > 0 else np.array(
            self.speed.distance, dtype=float)
        v = np.array([self.speed_at(x) for x in s])
        if np.any(v <= 0.0):
            raise ParameterError(self.path, "speed", None, "a speed profile above 0 (a stop cannot be run by "
                                 "distance or duration)")
        return s, v

    @property
    def run_distance(self) -> float:
        """Distance the run covers (m): given, or reached in the given duration (profile inverted exactly)."""
        if self.run.distance is not None:
            return self.run.distance
        if not isinstance(self.speed, SpeedProfile):
            return self.run.duration * self.speed
        import numpy as np

        s, v = self._profile_table()
        t_points = self.time_at_distance(s)
        t = self.run.duration
        if t >= t_points[-1]:
            return float(s[-1] + v[-1] * (t - t_points[-1]))
        i = int(np.searchsorted(t_points, t, side="right") - 1)
        slope = (v[i + 1] - v[i]) / (s[i + 1] - s[i])
        if abs(slope) < 1e-12:
            return float(s[i] + v[i] * (t - t_points[i]))
        # Inside a segment v = v_i exp(slope (t - t_i)) and s = s_i + (v - v_i) / slope.
        return float(s[i] + v[i] * np.expm1(slope * (t - t_points[i])) / slope)

    @property
    def run_duration(self) -> float:
        """Simulated time (s): given, or the time to cover the given distance."""
        if self.run.duration is not None:
            return self.run.duration
        return float(self.time_at_distance(self.run.distance))

    def describe(self) -> str:
        """A readable summary of what would run, with units."""
        v, t, layout = self.vehicle, self.track, self.layout
        lines = [f"scenario  {self.name}  ({self.path})"]
        if self.settings.title:
            lines.append(f"  {self.settings.title}")
        if self.settings.reference:
            lines.append(f"  reference: {self.settings.reference}")
        lines.append(f"vehicle   {v.source.title}  [{v.kind}]  ({self.vehicle_path})")
        lines.append(f"          total mass {format_quantity(v.total_mass, 'mass')}, "
                     f"{len(v.wheelsets) or 1} wheelset(s); static wheel loads "
                     + ", ".join(format_quantity(q, "force") for q in sorted(set(round(x, 3) for x in
                                                                                 v.static_wheel_loads()))))
        if v.kind == "half_car":
            lines.append(f"          run as its symmetric twin: one wheelset under one body, "
                         f"{format_quantity(2 * v.total_mass, 'mass')} in all, each rail carrying the one wheel")
        structure = t.structure.kind
        lines.append(f"track     {t.source.title}  [{structure}]  rail {t.rail.section} ({t.rail.profile}), "
                     f"gauge {format_quantity(t.rail.gauge, 'length')}, "
                     f"inclination {format_quantity(t.rail.inclination, 'angle')}"
                     + (f" (1:{1 / math.tan(t.rail.inclination):.4g})" if t.rail.inclination > 0 else ""))
        lines.append(f"layout    {self.layout_name}: {format_quantity(layout.length, 'length')}, "
                     f"curves to the {layout.direction}")
        for s in layout.sections:
            extra = ""
            if s.kind == "curve":
                extra = (f", radius {format_quantity(s.radius, 'length')}, cant {format_quantity(s.cant, 'length')}"
                         + (f", gauge widening {format_quantity(s.gauge_widening, 'length')}"
                            if s.gauge_widening else ""))
            lines.append(f"          {s.kind:<10} {format_quantity(s.length, 'length')}{extra}")
        if isinstance(self.speed, SpeedProfile):
            pts = ", ".join(f"{d:g} m: {sp * 3.6:.4g} km/h" for d, sp in zip(self.speed.distance, self.speed.speed))
            lines.append(f"speed     profile {pts}")
        else:
            lines.append(f"speed     {format_quantity(self.speed, 'speed')} ({self.speed * 3.6:.4g} km/h)")
        f = self.friction
        lines.append(f"friction  mu = {f.mu:g} on top of rail")
        if f.gauge_corner is not None:
            g = f.gauge_corner
            lines.append(f"          gauge corner {g.rails} rail: mu = {g.mu:g} from {g.lateral_from * 1e3:g} mm to "
                         f"{g.lateral_to * 1e3:g} mm ({g.blend} blend over {g.transition_width * 1e3:g} mm)")
        if f.profile is not None:
            lines.append(f"          profile across the rail ({f.profile.rails}): " + ", ".join(
                f"{y * 1e3:g} mm: {m:g}" for y, m in zip(f.profile.lateral_position, f.profile.mu)))
        for z in f.zones:
            what = f"mu = {z.mu:g}" if z.mu is not None else f"factor {z.factor:g}"
            lines.append(f"          zone {z.start:g}-{z.end:g} m ({z.rails}): {what}")
        if f.slip_law is not None:
            lines.append(f"          slip law: mu0 [(1 - {f.slip_law.a_ratio:g}) exp(-{f.slip_law.b:g} s/m w) + "
                         f"{f.slip_law.a_ratio:g}]")
        c, m = self.contact, self.material
        lines.append(f"contact   normal {c.normal}, tangential {c.tangential}, grid {c.nx} x {c.ny}; "
                     f"E wheel {format_quantity(m.wheel.youngs_modulus, 'pressure')}, "
                     f"rail {format_quantity(m.rail.youngs_modulus, 'pressure')}")
        if self.irregularities:
            for irr in self.irregularities:
                detail = {"psd": lambda i: f"{i.spectrum}" + (f" class {i.fra_class}" if i.fra_class else "")
                          + f", seed {i.seed}, {i.wavelength_min:g}-{i.wavelength_max:g} m",
                          "defect": lambda i: f"{i.shape} at {i.position:g} m, depth {i.depth * 1e3:g} mm, "
                          f"length {i.length:g} m, {i.rail} rail(s)",
                          "corrugation": lambda i: f"wavelength {i.wavelength * 1e3:g} mm, amplitude "
                          f"{i.amplitude * 1e6:g} um, {i.start:g}-{i.end:g} m",
                          "file": lambda i: i.path}[irr.kind](irr)
                lines.append(f"irregular {irr.kind}: {detail}")
        else:
            lines.append("irregular none")
        if self.drive:
            for d in self.drive:
                which = "all wheelsets" if d.wheelsets is None else "wheelsets " + ", ".join(map(str, d.wheelsets))
                if d.torque is None:
                    char = _characteristic_text(d.characteristic)
                    lines.append(f"drive     {_demand_text(d.demand)} of {char}, on {which}"
                                 + (" (with a braking characteristic)" if d.braking is not None else ""))
                elif isinstance(d.torque, float):
                    lines.append(f"drive     {format_quantity(d.torque, 'torque')} on {which}")
                else:
                    x = "time" if d.torque.time is not None else "distance"
                    lines.append(f"drive     torque scheduled over {x} on {which}")
                c = getattr(d, "control", None)
                if c is not None:
                    lines.append(f"          under {c.kind} control, creep limit {c.creep_limit * 3.6:.4g} km/h "
                                 f"(slide {c.slide_limit * 3.6:.4g} km/h), creep against the {c.reference}")
                t = getattr(d, "drivetrain", None)
                if t is not None:
                    k = format_quantity(t.torsional_stiffness, "rotational_stiffness")
                    c_t = format_quantity(t.torsional_damping, "rotational_damping")
                    lines.append(f"          drivetrain: rotor {format_quantity(t.rotor_inertia, 'inertia')}, gear "
                                 f"{t.gear_ratio:g}, coupling {k}, {c_t}, efficiency {t.efficiency:g}")
                if getattr(d, "braking_by", "motor") == "friction":
                    lines.append("          braking by friction brakes on the wheelsets")
        else:
            lines.append("drive     none (coasting)")
        r = self.run
        lines.append(f"run       {format_quantity(self.run_duration, 'time')} / "
                     f"{format_quantity(self.run_distance, 'length')}, solver {r.solver_name}, "
                     f"step {format_quantity(r.step, 'time')}" + (f" (preset {r.preset})" if r.preset else "")
                     + (f", Newton tolerance {r.newton_tolerance:g}" if r.newton_tolerance is not None else "")
                     + (f", spectral radius {r.spectral_radius:g}" if r.spectral_radius is not None else "")
                     + ("" if r.hold_speed else "; free running from the initial speed (the distance at that speed)"))
        o = self.output
        if o.patch_every:
            where = "" if o.patch_distance is None else (
                f" from {format_quantity(o.patch_distance[0], 'length')} to "
                f"{format_quantity(o.patch_distance[1], 'length')}")
            patches = f"patches every {o.patch_every} steps{where} of wheels {', '.join(o.patch_wheels)}"
        else:
            patches = "no patches"
        lines.append(f"output    {o.results or '(default results file)'}, {patches}, "
                     f"plots {'on' if o.plots else 'off'}")
        return "\n".join(lines)


def with_payload(vehicle, payload: float):
    """The vehicle with ``payload`` kg added to its carbodies (negative: removed), a load state of the same car.

    The payload is shared among the carbodies in proportion to their masses and is taken as distributed like the
    body itself: each carbody's inertias scale with its mass and its centre-of-gravity height stays (an assumption:
    passengers standing on a low floor lower the centre of gravity somewhat). The shipped tram is fully loaded
    (285 passengers); ``payload = "-21.4 t"`` (285 x 75 kg) gives its tare state.

    Parameters
    ----------
    vehicle : BogieCar or TramModules
    payload : float, kg

    Raises
    ------
    ValueError
        For a vehicle kind without carbodies (the half car), or a payload that leaves a carbody without mass.
    """
    if not payload:
        return vehicle
    kind = getattr(vehicle, "kind", "")
    if hasattr(vehicle, "modules"):
        bodies = [m.carbody for m in vehicle.modules]
    elif hasattr(vehicle, "carbody"):
        bodies = [vehicle.carbody]
    else:
        raise ValueError(f"a vehicle with carbodies (a '{kind}' vehicle has none to load: change its masses)")
    total = sum(b.mass for b in bodies)
    factor = (total + payload) / total
    if factor <= 0.05:
        raise ValueError(f"a payload above {format_quantity(-0.95 * total, 'mass')} (the carbodies weigh "
                         f"{format_quantity(total, 'mass')} in all)")

    def scaled(body):
        return body.replace(mass=body.mass * factor, ixx=body.ixx * factor, iyy=body.iyy * factor,
                            izz=body.izz * factor)

    if hasattr(vehicle, "modules"):
        return vehicle.replace(modules=tuple(m.replace(carbody=scaled(m.carbody)) for m in vehicle.modules))
    return vehicle.replace(carbody=scaled(vehicle.carbody))


def _characteristic_text(c) -> str:
    """One line on a ``[[drive]] characteristic``."""
    if c.kind == "table":
        return (f"a table of {len(c.speed)} points ({format_quantity(max(c.effort), 'force')} at most, to "
                f"{c.speed[-1] * 3.6:.4g} km/h)")
    return (f"{format_quantity(c.max_effort, 'force')} to {c.base_speed * 3.6:.4g} km/h, constant power to "
            f"{c.weakening_speed * 3.6:.4g} km/h, then 1/V^2")


def _demand_text(d) -> str:
    """One line on a ``[[drive]] demand``."""
    kind = getattr(d, "kind", None)
    if kind is None:
        return f"demand {d:g}"
    if kind == "speed_profile":
        return (f"demand following a target speed over {'time' if d.time is not None else 'distance'} (gain "
                f"{d.gain:g} s/m)")
    if kind == "automatic":
        return (f"automatic operation (motoring to {d.upper * 3.6:.4g} km/h, coasting to {d.lower * 3.6:.4g} km/h, "
                f"braking above {d.brake_above * 3.6:.4g} km/h)")
    if kind == "duty_cycle":
        return f"duty cycle of {len(d.phase)} phases" + (" (repeated)" if d.repeat else "")
    return "demand scheduled over time"
