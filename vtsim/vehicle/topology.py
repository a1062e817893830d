"""A neutral mechanical description of a vehicle: rigid bodies, connections and wheels.

The parameter schemas (:mod:`vtsim.params`) describe a vehicle the way a data sheet does (primary suspension per
axlebox, bogie semi-wheelbase, ...). :func:`vtsim.vehicle.build.build_topology` turns that into this neutral form,
which the static solver (:mod:`vtsim.vehicle.statics`) and the Exudyn assembly (:mod:`vtsim.engine.model`) read.
The same form serves a bogie car with solid wheelsets and a tram of A/B modules with independent wheels.

Frame: the *vehicle frame* has x forward, y to the left, z up, origin on the track centreline at top-of-rail level
under the vehicle's reference point (the carbody centre of a bogie car). All positions below are in it, in m.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Body kinds that spin about their own y axis (solid wheelsets and independent wheels).
SPINNING_KINDS = ("wheelset", "wheel")


@dataclass(frozen=True)
class BodySpec:
    """A rigid body.

    Parameters
    ----------
    name : str
        Unique label (``"carbody"``, ``"bogie1"``, ``"ws1"``, ``"ws1.left"``).
    kind : str
        ``"carbody"``, ``"bogie"``, ``"wheelset"`` (solid axle with two wheels), ``"axle"`` (axle bridge carrying
        independent wheels) or ``"wheel"`` (an independent wheel).
    mass : float, kg
    inertia : tuple of 3 float, kg m^2
        Principal moments about the body's x (roll), y (pitch/spin) and z (yaw) axes at the centre of gravity.
    position : tuple of 3 float, m
        Centre of gravity in the vehicle frame at the nominal (design, loaded) state.
    """

    name: str
    kind: str
    mass: float
    inertia: tuple
    position: tuple


@dataclass(frozen=True)
class ConnectionSpec:
    """A linear 6-component spring-damper between two bodies at one point, with optional nonlinear parts.

    Stiffness and damping are diagonal in the axes of ``body0`` (x, y, z translations; rotations about x, y, z),
    and act on the relative motion of the attachment point (body1 relative to body0). ``body0`` may be ``None`` for
    ground. ``body0`` must not spin (a bogie frame, an axle bridge): a wheelset or a wheel is always ``body1``.

    Parameters
    ----------
    name : str
    body0, body1 : str or None
        Names of the two bodies (body0 usually the lower one).
    position : tuple of 3 float, m
        Attachment point in the vehicle frame.
    stiffness : tuple of 6 float
        N/m for the translations, N m/rad for the rotations.
    damping : tuple of 6 float
        N s/m and N m s/rad.
    kind : str
        What it models (``"primary"``, ``"secondary"``, ``"anti_roll_bar"``, ``"yaw_damper"``, ``"traction_rod"``,
        ``"articulation"``, ``"wheel_bearing"``), for labels and plots.
    bump_stops : tuple of tuples
        ``(component, clearance_m, stiffness_N_per_m)`` each: an extra stiffness on one translational component
        (0, 1, 2) acting beyond the clearance on either side.
    characteristics : tuple of tuples
        ``(component, displacements_m, forces_N)`` each: a piecewise-linear force of one translational component
        that replaces the linear stiffness of that component.
    blow_offs : tuple of tuples
        ``(component, velocity_m_per_s, force_N)`` each: the damper of that component saturates beyond the blow-off
        velocity, continuing with a much lower slope (5 % of the linear one).
    damper_characteristics : tuple of tuples
        ``(component, velocities_m_per_s, forces_N)`` each: a piecewise-linear damper force of one translational
        component that replaces the linear damping of that component.
    """

    name: str
    body0: str | None
    body1: str
    position: tuple
    stiffness: tuple
    damping: tuple
    kind: str = "spring"
    bump_stops: tuple = ()
    characteristics: tuple = ()
    blow_offs: tuple = ()
    damper_characteristics: tuple = ()

    @property
    def is_nonlinear(self) -> bool:
        """True where a bump stop, a characteristic, a blow-off or a damper characteristic is attached."""
        return bool(self.bump_stops or self.characteristics or self.blow_offs or self.damper_characteristics)


@dataclass(frozen=True)
class WheelSpec:
    """A wheel in contact with a rail.

    Parameters
    ----------
    name : str
        ``"ws1.left"``.
    body : str
        Body that carries the wheel profile: the wheelset for a solid axle, the wheel itself when independent.
    side : int
        +1 left, -1 right.
    lateral_position : float, m
        Lateral position of the wheel's profile reference (taping line) in the body frame, signed (y > 0 left).
    nominal_radius : float, m
        Rolling radius at the taping line.
    profile : str
        Wheel profile name or file.
    wheelset : int
        0-based index of the wheelset (or axle of independent wheels) the wheel belongs to.
    """

    name: str
    body: str
    side: int
    lateral_position: float
    nominal_radius: float
    profile: str
    wheelset: int


@dataclass
class VehicleTopology:
    """Bodies, connections and wheels of one vehicle, plus what the static solution adds."""

    name: str
    bodies: list
    connections: list
    wheels: list
    back_to_back: float
    source: dict = field(default_factory=dict)

    def body_index(self, name: str) -> int:
        """0-based index of the body called ``name``."""
        for i, body in enumerate(self.bodies):
            if body.name == name:
                return i
        raise KeyError(f"no body {name!r} in vehicle {self.name!r}")

    @property
    def total_mass(self) -> float:
        """Sum of the body masses, kg."""
        return float(sum(b.mass for b in self.bodies))

    @property
    def n_wheelsets(self) -> int:
        """Number of wheelsets (solid or with independent wheels)."""
        return 1 + max(w.wheelset for w in self.wheels)

    def wheelset_x(self) -> np.ndarray:
        """Longitudinal position of each wheelset in the vehicle frame, m (leading first)."""
        xs = np.zeros(self.n_wheelsets)
        for w in self.wheels:
            xs[w.wheelset] = self.bodies[self.body_index(w.body)].position[0]
        return xs

    def validate(self) -> None:
        """Check that names are unique and every connection and wheel refers to a body."""
        names = [b.name for b in self.bodies]
        if len(set(names)) != len(names):
            raise ValueError(f"vehicle {self.name!r}: duplicate body names in {names}")
        for c in self.connections:
            for b in (c.body0, c.body1):
                if b is not None and b not in names:
                    raise ValueError(f"vehicle {self.name!r}: connection {c.name!r} refers to unknown body {b!r}")
        for w in self.wheels:
            if w.body not in names:
                raise ValueError(f"vehicle {self.name!r}: wheel {w.name!r} refers to unknown body {w.body!r}")
