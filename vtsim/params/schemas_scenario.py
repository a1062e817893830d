"""Scenario schemas: friction, contact model, speed, run length and solver, outputs, drive torques.

Friction positions across the rail use the rail profile coordinate of :mod:`vtsim.profiles`: metres from the rail
head centre line, positive towards the field side, so the gauge corner and gauge face are at negative values.
"""
from __future__ import annotations

from vtsim.params.common import Elastic
from vtsim.params.schema import (FieldError, Schema, choice, flag, integer, integers, path, quantities, quantity,
                                 quantity_or_table, schema, table, tables, text, text_or_table, texts, variant,
                                 variants)
from vtsim.params.schemas_track import IRREGULARITIES, Layout
from vtsim.traction.characteristic import AutomaticOperation, DutyCycle
from vtsim.traction.characteristic import SpeedProfile as _TargetSpeed
from vtsim.traction.control import QuasiCreepController, ResetOnSlipController
from vtsim.traction.drivetrain import Drivetrain as _Drivetrain

FRICTION_RAILS = ("both", "outer", "inner", "left", "right")

NORMAL_MODELS = ("hertz", "kik_piotrowski", "mkp_yaw")
TANGENTIAL_MODELS = ("fastsim", "fastrip", "fastrip_yaw", "polach", "polach2005", "kalker_linear",
                     "shen_hedrick_elkins")

#: Solver presets: name -> (Exudyn solver, time step in s).
#:
#: * "fast": implicit generalised-alpha at 1 ms with the Jacobian of the wheel-rail forces (modified Newton, one
#:   iteration per step): the stiff creep damping of the wheelsets' spin and rolling, which bounds an explicit step
#:   to about 5e-4 s, is integrated implicitly, so the step is chosen by accuracy. It agrees with "reference" within
#:   2 % of each signal's range on the curving quantities (tests/test_engine_solvers.py).
#: * "accurate": the same at 2.5e-4 s, for short high-frequency events (dimples, corrugation, impacts).
#: * "reference": explicit RK44 at 1e-4 s, the explicit baseline against which the others are checked.
SOLVER_PRESETS = {"fast": ("GeneralizedAlpha", 1e-3), "accurate": ("GeneralizedAlpha", 2.5e-4),
                  "reference": ("RK44", 1e-4)}
SOLVERS = ("RK44", "DOPRI5", "ODE23", "GeneralizedAlpha", "TrapezoidalIndex2")
#: The solvers that iterate with Newton (and take ``newton_tolerance``).
IMPLICIT_SOLVERS = ("GeneralizedAlpha", "TrapezoidalIndex2")
#: Newton tolerance of the implicit solvers unless a scenario sets one: a step's residual reduced a hundredfold.
#: Enough for the metro cars (tests/test_engine_solvers.py); the tram with independent wheels needs 1e-3, see
#: examples/tram_curve_R50.toml.
DEFAULT_NEWTON_TOLERANCE = 1e-2
#: Spectral radius at infinite frequency of the generalised-alpha method unless a scenario sets one (Exudyn's
#: default; it damps the modes far above 1 / step slightly).
DEFAULT_SPECTRAL_RADIUS = 0.9
#: The same on a flexible track (slab, ballast). There the rail's motion at the wheels is a set of massless
#: coordinates of the vehicle's solver, and the method's velocities and accelerations of a coordinate without mass
#: carry an error mode that flips sign and decays only by rho per step (the double eigenvalue -rho of the method's
#: recursion with the displacement given, docs/engine.md, "Flexible track"). The rail's roll is interpolated
#: linearly along its elements, so every rail node a wheel passes kinks that motion and excites the mode; at
#: rho = 0.9 it spoils Exudyn's predictor (its track coordinates 5-7 um off at 60 km/h on the slab track, 50 um at
#: 140 km/h on the ballasted track), the Newton iteration takes more steps and Jacobians and, at the tolerance
#: 1e-2, leaves a bias (140 N in the lateral force). At 0.5: the predictor within 0.4-0.6 um, and the metro car
#: through the R = 400 m circle on the slab track needs half the force evaluations and a tenth of the Jacobians,
#: its mean forces over the circle within 13 N of a converged run.
FLEXIBLE_TRACK_SPECTRAL_RADIUS = 0.5


def _increasing(key, values):
    if any(b <= a for a, b in zip(values, values[1:])):
        raise FieldError(key, values, "strictly increasing values")


def _same_length(xkey, x, ykey, y):
    if len(x) != len(y):
        raise FieldError(ykey, y, f"as many values as {xkey} ({len(x)})")


# --- friction -------------------------------------------------------------------------------------------------------


@schema
class FrictionProfile(Schema):
    """Friction coefficient across the rail head: points (lateral position m, mu), linear or smooth in between."""

    lateral_position: tuple = quantities("length", gt=-0.1, lt=0.1, doc="positions on the rail profile")
    mu: tuple = quantities("dimensionless", ge=0.0, le=1.0, doc="friction coefficients")
    transition: str = choice(("linear", "smooth"), default="linear", doc="interpolation between the points")
    rails: str = choice(FRICTION_RAILS, default="both", doc="rails it applies to")

    def _validate(self):
        _same_length("lateral_position", self.lateral_position, "mu", self.mu)
        if len(self.mu) < 2:
            raise FieldError("mu", self.mu, "at least 2 points")
        _increasing("lateral_position", self.lateral_position)


@schema
class GaugeCornerZone(Schema):
    """A zone across the rail head (the lubricated gauge corner) with its own friction coefficient.

    Parameters
    ----------
    lateral_from, lateral_to : float, m
        Zone limits on the rail profile (TOML keys ``from`` and ``to``).
    mu : float
        Friction coefficient inside the zone.
    transition_width : float, m
        Width over which mu blends from the top-of-rail value to the zone value at each limit.
    blend : {"linear", "smooth"}
        Blend shape (TOML key ``kind``): a linear ramp or a smooth (cosine) step.
    rails : {"outer", "inner", "both", "left", "right"}
        The high (outer) rail by default, where gauge corner lubricators act.
    """

    lateral_from: float = quantity("length", gt=-0.1, lt=0.1, key="from", doc="zone start on the rail profile")
    lateral_to: float = quantity("length", gt=-0.1, lt=0.1, key="to", doc="zone end on the rail profile")
    mu: float = quantity("dimensionless", ge=0.0, le=1.0, doc="friction coefficient in the zone")
    transition_width: float = quantity("length", ge=0.0, lt=0.05, default=0.002, doc="blend width")
    blend: str = choice(("linear", "smooth"), default="smooth", key="kind", doc="blend shape")
    rails: str = choice(FRICTION_RAILS, default="outer", doc="rails it applies to")

    def _validate(self):
        if self.lateral_to <= self.lateral_from:
            raise FieldError("to", self.lateral_to, f"greater than from ({self.lateral_from} m)")


@schema
class FrictionZone(Schema):
    """A stretch of track with its own friction: ``start``, ``end`` (m), either ``mu`` or a ``factor``, and a ``ramp``
    (m) over which it blends in at each end."""

    start: float = quantity("length", ge=0.0, doc="start along the track")
    end: float = quantity("length", gt=0.0, doc="end along the track")
    mu: float | None = quantity("dimensionless", ge=0.0, le=1.0, default=None, doc="friction coefficient")
    factor: float | None = quantity("dimensionless", ge=0.0, le=10.0, default=None, doc="multiplies the friction")
    ramp: float = quantity("length", ge=0.0, default=0.0, doc="linear transition length at each end")
    rails: str = choice(FRICTION_RAILS, default="both", doc="rails it applies to")

    def _validate(self):
        if self.end <= self.start:
            raise FieldError("end", self.end, f"greater than start ({self.start} m)")
        if (self.mu is None) == (self.factor is None):
            raise FieldError("mu", self.mu, "exactly one of mu and factor")


@schema
class SlipVelocityLaw(Schema):
    """Friction falling with slip velocity w: mu = mu0 [(1 - A) exp(-B w) + A] (Polach 2005, eq. 16).

    Parameters: ``a_ratio`` A (mu at infinite slip over mu0), ``b`` B in s/m.
    """

    kind: str = choice(("exponential",), default="exponential", doc="law")
    a_ratio: float = quantity("dimensionless", gt=0.0, le=1.0, doc="A = mu_inf / mu0")
    b: float = quantity("slip_time", ge=0.0, doc="B, exponential decrease rate")


@schema
class Friction(Schema):
    """Wheel-rail friction: top-of-rail mu, optional profile across the rail, zones along the track, slip law."""

    mu: float = quantity("dimensionless", ge=0.0, le=1.0, default=0.3, doc="top of rail friction coefficient")
    profile: FrictionProfile | None = table(FrictionProfile, default=None, doc="mu across the rail head")
    gauge_corner: GaugeCornerZone | None = table(GaugeCornerZone, default=None, doc="gauge corner zone")
    zones: tuple = tables(FrictionZone, doc="zones along the track")
    slip_law: SlipVelocityLaw | None = table(SlipVelocityLaw, default=None, doc="slip-velocity dependence")

    def _validate(self):
        if self.profile is not None and self.gauge_corner is not None:
            raise FieldError("gauge_corner", "...", "either a friction profile or a gauge corner zone, not both")


# --- contact --------------------------------------------------------------------------------------------------------


@schema
class Contact(Schema):
    """Contact model choice: ``normal`` and ``tangential`` models and the patch grid ``nx`` x ``ny``."""

    normal: str = choice(NORMAL_MODELS, default="hertz", doc="normal contact model")
    tangential: str = choice(TANGENTIAL_MODELS, default="fastsim", doc="tangential contact model")
    nx: int = integer(ge=2, le=400, default=20, doc="grid cells along the patch")
    ny: int = integer(ge=2, le=400, default=20, doc="grid cells across the patch")


@schema
class Material(Schema):
    """Elastic constants of wheel and rail for the contact (Pa, -)."""

    wheel: Elastic = table(Elastic)
    rail: Elastic = table(Elastic)


# --- speed, run, outputs, drive -------------------------------------------------------------------------------------


@schema
class SpeedProfile(Schema):
    """Speed as a function of distance: ``distance`` (m, increasing) and ``speed`` (m/s), linear in between."""

    distance: tuple = quantities("length", ge=0.0, doc="distances along the track")
    speed: tuple = quantities("speed", ge=0.0, lt=150.0, doc="speeds")

    def _validate(self):
        _same_length("distance", self.distance, "speed", self.speed)
        if len(self.speed) < 2:
            raise FieldError("speed", self.speed, "at least 2 points (or a constant speed)")
        _increasing("distance", self.distance)


@schema
class Run(Schema):
    """How long and how to integrate: ``duration`` (s) or ``distance`` (m); a solver ``preset`` or ``solver`` and
    ``time_step`` (an explicit value overrides the preset's)."""

    duration: float | None = quantity("time", gt=0.0, default=None, doc="simulated time")
    distance: float | None = quantity("length", gt=0.0, default=None, doc="distance to run")
    preset: str | None = choice(tuple(SOLVER_PRESETS), default=None, doc="solver preset")
    hold_speed: bool = flag(default=True, doc="hold the scenario's speed with a drive on the carbodies (true), or run "
                            "free from it under the [[drive]] efforts (false)")
    solver: str | None = choice(SOLVERS, default=None, doc="Exudyn solver")
    time_step: float | None = quantity("time", gt=0.0, le=0.01, default=None, doc="time step")
    newton_tolerance: float | None = quantity(
        "dimensionless", gt=0.0, lt=1.0, default=None,
        doc="implicit solvers: factor by which Newton's iteration must reduce the residual of a step (default "
            f"{DEFAULT_NEWTON_TOLERANCE:g})")
    spectral_radius: float | None = quantity(
        "dimensionless", ge=0.0, le=1.0, default=None,
        doc="generalised-alpha: spectral radius at infinite frequency, from 0 (the most numerical damping) to 1 "
            f"(none; default {DEFAULT_SPECTRAL_RADIUS:g}, on flexible track {FLEXIBLE_TRACK_SPECTRAL_RADIUS:g})")

    def _validate(self):
        if (self.duration is None) == (self.distance is None):
            raise FieldError("duration", self.duration, "exactly one of duration and distance")
        if self.preset is None and (self.solver is None or self.time_step is None):
            raise FieldError("preset", None, "a preset ('fast', 'accurate' or 'reference') or both solver and "
                             "time_step")
        if self.newton_tolerance is not None and self.solver_name not in IMPLICIT_SOLVERS:
            raise FieldError("newton_tolerance", self.newton_tolerance,
                             f"no value with the explicit solver {self.solver_name} (only with "
                             f"{' or '.join(IMPLICIT_SOLVERS)}, e.g. the 'fast' and 'accurate' presets)")
        if self.spectral_radius is not None and self.solver_name != "GeneralizedAlpha":
            raise FieldError("spectral_radius", self.spectral_radius,
                             f"no value with the solver {self.solver_name} (only with GeneralizedAlpha, e.g. the "
                             "'fast' and 'accurate' presets; TrapezoidalIndex2 is its spectral radius 1)")

    @property
    def solver_name(self) -> str:
        """The Exudyn solver to use."""
        return self.solver or SOLVER_PRESETS[self.preset][0]

    @property
    def step(self) -> float:
        """The time step (s)."""
        return self.time_step if self.time_step is not None else SOLVER_PRESETS[self.preset][1]


#: Names of ``[output] patch_wheels`` besides wheel labels: the two wheels of the leading wheelset, every wheel.
PATCH_WHEEL_ALIASES = ("leading", "all")


@schema
class Output(Schema):
    """What to write: the ``results`` file (``.h5``), the ``plots``, and where contact patch distributions are
    stored: every ``patch_every``-th output step (0: none) within ``patch_distance`` (two distances along the
    ``distance`` channel; default the whole run) for the wheels ``patch_wheels`` (wheel labels such as
    ``"ws1.right"``, ``"leading"`` for the leading wheelset, where curving puts the flange contact, or ``"all"``).
    The patches of every wheel at every output step would make the file some hundred times larger than its
    channels."""

    results: str | None = path(default=None, doc="results file (.h5; relative to the scenario)")
    patch_every: int = integer(ge=0, default=10, doc="store contact patches every N output steps")
    patch_distance: tuple | None = quantities("length", ge=0.0, default=None, min_items=2,
                                              doc="from, to: distance travelled where patches are stored")
    patch_wheels: tuple = texts(default=("leading",),
                                doc="wheels whose patches are stored: labels ('ws1.right'), 'leading' or 'all'")
    plots: bool = flag(default=True, doc="write the standard plots")
    energy: bool = flag(default=False, doc="record the energy and power channels (energy.*, power.*)")

    def _validate(self):
        if self.patch_distance is not None:
            if len(self.patch_distance) != 2:
                raise FieldError("patch_distance", self.patch_distance, "two distances: from, to")
            _increasing("patch_distance", self.patch_distance)
        aliases = [w for w in self.patch_wheels if w in PATCH_WHEEL_ALIASES]
        if aliases and len(self.patch_wheels) > 1:
            raise FieldError("patch_wheels", list(self.patch_wheels),
                             f"wheel labels, or {aliases[0]!r} alone")


@schema
class TorqueSchedule(Schema):
    """A torque schedule: ``torque`` (N m) over ``time`` (s) or over ``distance`` (m), linear in between."""

    time: tuple | None = quantities("time", ge=0.0, default=None, doc="times")
    distance: tuple | None = quantities("length", ge=0.0, default=None, doc="distances")
    torque: tuple = quantities("torque", gt=-1e6, lt=1e6, doc="torques")

    def _validate(self):
        if (self.time is None) == (self.distance is None):
            raise FieldError("time", self.time, "exactly one of time and distance")
        x_key = "time" if self.time is not None else "distance"
        x = getattr(self, x_key)
        _same_length(x_key, x, "torque", self.torque)
        if len(x) < 2:
            raise FieldError(x_key, x, "at least 2 points")
        _increasing(x_key, x)


#: Where a controller reads the reference speed of the creep speed ``w = omega r - V``: each wheelset's own speed
#: along the track (``"vehicle"``, a ground speed) or the slowest (motoring) / fastest (braking) driven wheelset's
#: circumferential speed ``omega r`` of the drive (``"wheelsets"``, what a drive without a ground-speed sensor
#: measures).
CREEP_REFERENCES = ("vehicle", "wheelsets")


# the controllers' own defaults (assumed values, docs/traction.md): one copy
_QC, _RC = QuasiCreepController, ResetOnSlipController


@schema
class QuasiCreepControl(Schema):
    """Creep-limiting wheel-spin/slide control (``vtsim.traction.QuasiCreepController``; Scott, Fletcher &
    Cardwell 2014, Sect. 3.1: the effort is reduced to hold the creep speed at a limit, 3 km/h, beyond the adhesion
    peak). Structure (filter, PI on the creep excess, ramp back) and defaults are assumed (docs/traction.md)."""

    kind: str = choice(("quasi_creep",), doc="controller")
    creep_limit: float = quantity("speed", gt=0.0, lt=50.0, default=_QC.creep_limit, doc="creep speed held in motoring")
    slide_limit: float = quantity("speed", gt=0.0, lt=50.0, default=_QC.slide_limit, doc="creep speed held in braking")
    filter_time: float = quantity("time", ge=0.0, lt=10.0, default=_QC.filter_time, doc="creep measurement filter time")
    gain: float = quantity("slip_time", gt=0.0, lt=1e3, default=_QC.gain, doc="reduction per m/s of creep excess")
    integral_time: float = quantity("time", gt=0.0, lt=1e3, default=_QC.integral_time,
                                    doc="integral time of the PI law")
    recovery_rate: float = quantity("frequency", gt=0.0, lt=1e3, default=_QC.recovery_rate,
                                    doc="largest rate of the ramp back to the demand (fraction per s)")
    reference: str = choice(CREEP_REFERENCES, default="vehicle", doc="reference speed of the creep speed")


@schema
class ResetControl(Schema):
    """Reset-on-slip control (``vtsim.traction.ResetOnSlipController``): on a spin or slide the effort is reset to
    ``cut_to`` of the demand, held while slipping, then ramped back (defaults assumed, docs/traction.md)."""

    kind: str = choice(("reset",), doc="controller")
    creep_limit: float = quantity("speed", gt=0.0, lt=50.0, default=_RC.creep_limit, doc="spin detection threshold")
    slide_limit: float = quantity("speed", gt=0.0, lt=50.0, default=_RC.slide_limit, doc="slide detection threshold")
    cut_to: float = quantity("dimensionless", ge=0.0, le=1.0, default=_RC.cut_to, doc="level the effort is reset to")
    ramp_rate: float = quantity("frequency", gt=0.0, lt=1e3, default=_RC.ramp_rate, doc="ramp back (fraction per s)")
    filter_time: float = quantity("time", ge=0.0, lt=10.0, default=_RC.filter_time, doc="creep measurement filter time")
    reference: str = choice(CREEP_REFERENCES, default="vehicle", doc="reference speed of the creep speed")


_DT = _Drivetrain()


@schema
class DrivetrainSettings(Schema):
    """Motor rotor, gear and torsional coupling of each wheelset of a ``[[drive]]`` table
    (``vtsim.traction.drivetrain.Drivetrain``; the defaults are its assumed values, docs/traction.md). The drive's
    torque is then the torque at the wheelset in steady running: the motor gives ``T / (i eta)``, and the wheelset
    receives the coupling's torque."""

    rotor_inertia: float = quantity("inertia", gt=0.0, lt=1e3, default=_DT.rotor_inertia,
                                    doc="motor rotor (and pinion) inertia")
    gear_ratio: float = quantity("dimensionless", gt=0.0, lt=50.0, default=_DT.gear_ratio,
                                 doc="motor turns per wheelset turn")
    torsional_stiffness: float = quantity("rotational_stiffness", gt=0.0, lt=1e9, default=_DT.torsional_stiffness,
                                          doc="coupling stiffness on the wheelset side")
    torsional_damping: float = quantity("rotational_damping", ge=0.0, lt=1e7, default=_DT.torsional_damping,
                                        doc="coupling damping on the wheelset side")
    efficiency: float = quantity("dimensionless", gt=0.0, le=1.0, default=_DT.efficiency, doc="gear efficiency")

    def build(self):
        """The :class:`vtsim.traction.drivetrain.Drivetrain`."""
        return _Drivetrain(rotor_inertia=self.rotor_inertia, gear_ratio=self.gear_ratio,
                           torsional_stiffness=self.torsional_stiffness, torsional_damping=self.torsional_damping,
                           efficiency=self.efficiency)


#: Wheel-slip/slide controllers of a ``[[drive]]`` table.
CONTROLLERS = {"quasi_creep": QuasiCreepControl, "reset": ResetControl}


@schema
class EffortCurve(Schema):
    """Effort at the rail per wheelset against speed (``vtsim.traction.torque_power_characteristic``): constant to
    ``base_speed``, constant power to ``weakening_speed``, then falling as 1/V^2 (the shape of Scott, Fletcher &
    Cardwell 2014, Fig. 1, break points 12 and 25 km/h; the levels are the user's). The default shape of a
    characteristic (``kind = "torque_power"`` may be left out)."""

    kind: str = choice(("torque_power",), default="torque_power", doc="characteristic shape")
    max_effort: float = quantity("force", gt=0.0, lt=1e6, doc="effort from standstill to base_speed")
    base_speed: float = quantity("speed", gt=0.0, lt=150.0, default=12.0 / 3.6, doc="end of the constant effort")
    weakening_speed: float = quantity("speed", gt=0.0, lt=150.0, default=25.0 / 3.6, doc="start of field weakening")
    max_speed: float = quantity("speed", gt=0.0, le=150.0, default=100.0 / 3.6, doc="last point of the table")

    def _validate(self):
        if not self.base_speed <= self.weakening_speed:
            raise FieldError("weakening_speed", self.weakening_speed, "a speed >= base_speed")
        if not self.weakening_speed < self.max_speed:
            raise FieldError("max_speed", self.max_speed, "a speed above weakening_speed")


@schema
class EffortTable(Schema):
    """Effort at the rail per wheelset against speed as points (``vtsim.traction.EffortCharacteristic``): ``speed``
    (m/s, increasing from >= 0) and ``effort`` (N, >= 0), linear in between, held beyond the last point (and below
    the first)."""

    kind: str = choice(("table",), default="table", doc="characteristic shape")
    speed: tuple = quantities("speed", ge=0.0, le=150.0, doc="speeds, increasing")
    effort: tuple = quantities("force", ge=0.0, lt=1e6, doc="maximum effort at each speed")

    def _validate(self):
        _same_length("speed", self.speed, "effort", self.effort)
        if len(self.speed) < 2:
            raise FieldError("speed", self.speed, "at least 2 points")
        _increasing("speed", self.speed)


#: Effort characteristics of a ``[[drive]]`` table (``characteristic``, ``braking``): a table without ``kind`` is
#: the parametric ``"torque_power"`` shape.
CHARACTERISTICS = {"torque_power": EffortCurve, "table": EffortTable}


@schema
class DemandSchedule(Schema):
    """A demand schedule: ``fraction`` of the characteristic (-1 full braking .. 1 full motoring) over ``time``
    (s), linear in between. The default shape of a demand table (``kind = "schedule"`` may be left out)."""

    kind: str = choice(("schedule",), default="schedule", doc="demand")
    time: tuple = quantities("time", ge=0.0, doc="times")
    fraction: tuple = quantities("dimensionless", ge=-1.0, le=1.0, doc="fractions of the characteristic")

    def _validate(self):
        _same_length("time", self.time, "fraction", self.fraction)
        if len(self.time) < 2:
            raise FieldError("time", self.time, "at least 2 points")
        _increasing("time", self.time)


# the demand classes' own defaults: one copy
_AO, _DC = AutomaticOperation, DutyCycle


@schema
class SpeedProfileDemand(Schema):
    """Follow a target speed (``vtsim.traction.SpeedProfile``): demand ``clip(gain (v_target - V), -1, 1)`` with
    ``V`` the drive's speed; the target ``speed`` (m/s) over ``time`` (s) or over ``distance`` (m from the start,
    as the scenario's speed profile), linear in between, held beyond. Above the target it brakes."""

    kind: str = choice(("speed_profile",), default="speed_profile", doc="demand")
    time: tuple | None = quantities("time", ge=0.0, default=None, doc="times of the profile points")
    distance: tuple | None = quantities("length", ge=0.0, default=None, doc="distances of the profile points")
    speed: tuple = quantities("speed", ge=0.0, lt=150.0, doc="target speeds")
    gain: float = quantity("slip_time", gt=0.0, lt=1e3, default=_TargetSpeed.gain,
                           doc="demand fraction per m/s of speed error")

    def _validate(self):
        if (self.time is None) == (self.distance is None):
            raise FieldError("time", self.time, "exactly one of time and distance")
        x_key = "time" if self.time is not None else "distance"
        x = getattr(self, x_key)
        _same_length(x_key, x, "speed", self.speed)
        if len(x) < 2:
            raise FieldError(x_key, x, "at least 2 points")
        _increasing(x_key, x)


@schema
class AutomaticDemand(Schema):
    """Automatic train operation about a speed band (``vtsim.traction.AutomaticOperation``; the cyclic motor-brake
    regulation of Scott, Fletcher & Cardwell 2014, Fig. 2): motor (fraction ``motoring``) up to ``upper``, coast
    down to ``lower``, motor again; brake (fraction ``braking``) while above ``brake_above``, until back at
    ``upper``. The phase is explicit state, stepped once per accepted integration step with the drive's speed; the
    thresholds are the user's (the paper gives none)."""

    kind: str = choice(("automatic",), default="automatic", doc="demand")
    lower: float = quantity("speed", ge=0.0, lt=150.0, doc="speed at which coasting turns to motoring")
    upper: float = quantity("speed", gt=0.0, lt=150.0, doc="speed at which motoring (or braking) turns to coasting")
    brake_above: float = quantity("speed", gt=0.0, lt=150.0, doc="speed above which it brakes")
    motoring: float = quantity("dimensionless", gt=0.0, le=1.0, default=_AO.motoring,
                               doc="demand fraction while motoring")
    braking: float = quantity("dimensionless", ge=-1.0, lt=0.0, default=_AO.braking,
                              doc="demand fraction while braking")
    phase: str = choice(("motoring", "coasting", "braking"), default=_AO.phase, doc="phase at the start")

    def _validate(self):
        if not self.lower < self.upper:
            raise FieldError("upper", self.upper, f"a speed above lower ({self.lower:.6g} m/s)")
        if not self.upper <= self.brake_above:
            raise FieldError("brake_above", self.brake_above, f"a speed >= upper ({self.upper:.6g} m/s)")


#: Phases of a duty cycle and the sign their fraction must have.
DUTY_PHASES = {"motoring": "a fraction >= 0", "coasting": "0", "braking": "a fraction <= 0"}


@schema
class DutyCycleDemand(Schema):
    """A sequence of phases against time (``vtsim.traction.DutyCycle``): phase ``k`` (``"motoring"``,
    ``"coasting"``, ``"braking"``) lasts ``duration[k]`` (s) at the demand ``fraction[k]`` (>= 0 motoring, 0
    coasting, <= 0 braking), held over the phase; with ``repeat`` the sequence starts again after the last phase,
    else the last holds."""

    kind: str = choice(("duty_cycle",), default="duty_cycle", doc="demand")
    phase: tuple = texts(default=tuple(p[0] for p in _DC.phases), doc="phase names, in order")
    duration: tuple = quantities("time", gt=0.0, default=tuple(float(p[1]) for p in _DC.phases),
                                 doc="length of each phase")
    fraction: tuple = quantities("dimensionless", ge=-1.0, le=1.0, default=tuple(float(p[2]) for p in _DC.phases),
                                 doc="demand fraction of each phase")
    repeat: bool = flag(default=_DC.repeat, doc="start again after the last phase")

    def _validate(self):
        for i, name in enumerate(self.phase):
            if name not in DUTY_PHASES:
                raise FieldError("phase", list(self.phase), "phase names out of " +
                                 ", ".join(repr(p) for p in DUTY_PHASES) + f" (phase[{i}] = {name!r})")
        _same_length("phase", self.phase, "duration", self.duration)
        _same_length("phase", self.phase, "fraction", self.fraction)
        for i, (name, fr) in enumerate(zip(self.phase, self.fraction)):
            if (name == "motoring" and fr < 0) or (name == "coasting" and fr != 0) or (name == "braking" and fr > 0):
                raise FieldError("fraction", list(self.fraction),
                                 f"{DUTY_PHASES[name]} for phase[{i}] ({name!r})")


#: Demand tables of a ``[[drive]]`` table (besides a constant fraction): a table without ``kind`` is a schedule.
DEMANDS = {"schedule": DemandSchedule, "speed_profile": SpeedProfileDemand, "automatic": AutomaticDemand,
           "duty_cycle": DutyCycleDemand}


def demand_brakes(demand) -> bool:
    """Whether a ``[[drive]] demand`` can ask for braking (a negative fraction): a negative constant or schedule
    point, a speed profile (above its target), automatic operation, a duty cycle with a negative fraction."""
    if demand is None:
        return False
    if isinstance(demand, (SpeedProfileDemand, AutomaticDemand)):
        return True
    if isinstance(demand, (DemandSchedule, DutyCycleDemand)):
        return min(demand.fraction) < 0
    return float(demand) < 0


@schema
class Drive(Schema):
    """Traction (positive) or braking (negative) torque on chosen wheelsets (1 = leading; ``"all"``).

    Without ``control`` the torque is applied as given. With ``control`` the torque is the demand: a wheel-slip/
    slide controller, stepped once per accepted integration step from the creep speed of each wheelset, scales it
    and the torque it passes is held over the next step (docs/traction.md, "Wiring into the engine")."""

    wheelsets: tuple | None = integers(ge=1, default=None, all_alias=True, doc="wheelset indices or 'all'")
    torque: object = quantity_or_table("torque", TorqueSchedule, gt=-1e6, lt=1e6, default=None,
                                       doc="torque per wheelset (the demand under control), or a schedule")
    characteristic: object = variant(CHARACTERISTICS, default=None, default_kind="torque_power",
                                     doc="tractive effort against speed (instead of torque)")
    braking: object = variant(CHARACTERISTICS, default=None, default_kind="torque_power",
                              doc="braking effort against speed")
    demand: object = quantity_or_table("dimensionless", DEMANDS, ge=-1.0, le=1.0, default=None,
                                       default_kind="schedule",
                                       doc="fraction of the characteristic (negative: braking), a schedule, a speed "
                                           "profile, automatic operation or a duty cycle")
    control: object = variant(CONTROLLERS, default=None, doc="wheel-slip/slide control of the torque")
    drivetrain: DrivetrainSettings | None = table(DrivetrainSettings, default=None,
                                                  doc="motor rotor, gear and torsional coupling (default: none, "
                                                  "the torque acts on the wheelset)")
    braking_by: str = choice(("motor", "friction"), default="motor",
                             doc="braking torques through the motor (electric) or by friction brakes on the wheelset")

    def _validate(self):
        if (self.torque is None) == (self.characteristic is None):
            raise FieldError("torque", self.torque, "exactly one of torque and characteristic (with demand)")
        if self.characteristic is None:
            for key in ("braking", "demand"):
                if getattr(self, key) is not None:
                    raise FieldError(key, getattr(self, key), "no value: it goes with characteristic, not torque")
            return
        if self.demand is None:
            raise FieldError("demand", None, "a fraction of the characteristic in [-1, 1], or a demand table, "
                             "with characteristic")
        if self.braking is None and demand_brakes(self.demand):
            why = {"speed_profile": "a speed profile brakes above its target",
                   "automatic": "automatic operation brakes above brake_above"}.get(
                getattr(self.demand, "kind", None), "the demand brakes (negative fraction)")
            raise FieldError("braking", None, f"a braking characteristic: {why}")


@schema
class ScenarioSettings(Schema):
    """A scenario file as written: references to vehicle, track and layout, and all run settings."""

    title: str = text(default="", doc="title")
    description: str = text(default="", doc="description")
    reference: str = text(default="", doc="the study it reproduces")
    vehicle: str = text(doc="vehicle name or file")
    track: str = text(doc="track name or file")
    layout: object = text_or_table(Layout, doc="layout name, 'file:name', or inline table")
    speed: object = quantity_or_table("speed", SpeedProfile, gt=0.0, lt=150.0, default=None,
                                      doc="constant speed or profile; default: the layout's speed")
    payload: float = quantity("mass", gt=-1e6, lt=1e6, default=0.0,
                              doc="mass added to the carbodies (negative: removed), shared by their masses")
    friction: Friction = table(Friction, default=Friction(), doc="friction")
    contact: Contact = table(Contact, default=Contact(), doc="contact model")
    material: Material | None = table(Material, default=None, doc="contact elastic constants")
    run: Run = table(Run, doc="run length and solver")
    output: Output = table(Output, default=Output(), doc="outputs")
    irregularities: tuple = variants(IRREGULARITIES, doc="rail irregularities")
    drive: tuple = tables(Drive, doc="traction and braking torques")

    def _validate(self):
        if not self.run.hold_speed and isinstance(self.speed, SpeedProfile):
            raise FieldError("run.hold_speed", False, "true with a speed profile (a free-running vehicle starts at a "
                             "constant speed; the [[drive]] efforts then decide)")
