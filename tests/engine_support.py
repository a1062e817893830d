"""Closed-form stand-ins for the engine's reference tests: a conical wheel on a knife-edge rail.

The classical checks of a wheelset (Klingel's kinematic oscillation, the pure-rolling offset in a curve) are
stated for a coned wheelset whose contact point sits where the cone meets a knife-edge rail; their closed forms
(Klingel's formula, y = r0 b0 / (lambda R)) hold for exactly that geometry, so the tests give the engine exactly
that geometry, tabulated in a :class:`vtsim.geometry.ContactTable` like any wheel–rail pair (the cone's contact
functions are linear in the lateral displacement, so the table reproduces them to round-off).
"""
from __future__ import annotations

import numpy as np

from types import SimpleNamespace

from vtsim.geometry import ContactPoints, ContactTable
from vtsim.geometry.contact_points import INACTIVE_FILL, N_SLOTS


class ConicalWheelOnKnifeEdge:
    """Contact geometry of a cone of conicity ``lam`` on a knife-edge rail, one slot per wheel.

    Pair coordinates (a left wheel; the element mirrors the right one): the rail edge is fixed at the nominal
    taping line. With the wheel displaced laterally by ``dy`` (outwards), the contact sits ``-dy`` from the taping
    line on the wheel, where the radius is ``r0 + lam dy``. The gap is the height of that wheel point above the edge:
    ``dz + (r0 - r) + roll * (-dy)``; the normal is perpendicular to the cone generatrix.
    ``rail_radius`` only sets the Hertz curvature ``B`` (a knife edge rounded for a finite patch).
    """

    def __init__(self, r0: float, conicity: float, rail_radius: float = 0.3):
        self.r0 = r0
        self.lam = conicity
        self.rail_radius = rail_radius

    def contact_points(self, dy, dz, roll, yaw, rail_roll=0.0, strips=False):
        dy = np.asarray(dy, dtype=float)
        n = dy.shape[0]
        r = self.r0 + self.lam * dy
        gap = dz + (self.r0 - r) - roll * dy
        gamma = np.arctan(self.lam)
        position = np.zeros((n, 1, 3))
        position[:, 0, 1] = -dy
        position[:, 0, 2] = -r
        normal = np.zeros((n, 1, 3))
        normal[:, 0, 1] = -np.sin(gamma)
        normal[:, 0, 2] = np.cos(gamma)
        col = lambda v: np.asarray(v, dtype=float).reshape(n, 1)  # noqa: E731
        none = np.zeros((n, 1, 0))
        return ContactPoints(
            gap=col(gap), position=position, normal=normal, active=np.ones((n, 1), dtype=bool),
            y_wheel=col(-dy), y_rail=np.zeros((n, 1)), z_rail=np.zeros((n, 1)), rolling_radius=col(r),
            contact_angle=np.full((n, 1), gamma), x_shift=np.zeros((n, 1)),
            curvature_x=col(0.5 / r), curvature_y=np.full((n, 1), 0.5 / self.rail_radius),
            kind=np.zeros((n, 1), dtype=int), separation_curvature=np.zeros((n, 1)),
            rail_curvature=np.zeros((n, 1)), strip_y=none, strip_gap=none, strip_x0=none, strip_radius=none,
        )


class _ConePair:
    """The cone as a wheel–rail pair for :meth:`ContactTable.build`: slot 0 the cone, the other slots idle."""

    n_strips = 0
    wheel_offset = 0.0
    gauge = 1.435
    back_to_back = 1.36
    rail_inclination = 0.0

    def __init__(self, cone: ConicalWheelOnKnifeEdge, half_spacing: float):
        self.cone = cone
        self.nominal_radius = cone.r0
        self.nominal_height = cone.r0
        self.wheel_half_spacing = half_spacing
        self.wheel = SimpleNamespace(name="cone")
        self.rail = SimpleNamespace(name="knife edge")

    def contact_points(self, dy, dz, roll, yaw, rail_roll=0.0, strips=False):
        one = self.cone.contact_points(dy, dz, roll, yaw, rail_roll, strips)
        n = one.gap.shape[0]
        fields = {}
        for name in ("gap", "y_wheel", "y_rail", "z_rail", "rolling_radius", "contact_angle", "x_shift",
                     "curvature_x", "curvature_y", "separation_curvature", "rail_curvature"):
            v = getattr(one, name)
            fill = INACTIVE_FILL.get(name, self.nominal_radius if name == "rolling_radius" else 0.0)
            full = np.full((n, N_SLOTS), fill, dtype=float)
            full[:, 0] = v[:, 0]
            fields[name] = full
        pos = np.zeros((n, N_SLOTS, 3))
        nrm = np.zeros((n, N_SLOTS, 3))
        nrm[:, :, 2] = 1.0
        # ContactPoints holds the contact point on the rail: the knife edge, at the nominal taping line and the
        # height of the rail, -r0 - dz below the wheel reference point
        pos[:, 0, 1] = one.position[:, 0, 1]
        pos[:, 0, 2] = -self.cone.r0 - np.asarray(dz, dtype=float)
        nrm[:, 0] = one.normal[:, 0]
        active = np.zeros((n, N_SLOTS), dtype=bool)
        active[:, 0] = True
        none = np.zeros((n, N_SLOTS, 0))
        fields.update(position=pos, normal=nrm, active=active, kind=np.broadcast_to(np.arange(N_SLOTS), (n, N_SLOTS)),
                      strip_y=none, strip_gap=none, strip_x0=none, strip_radius=none)
        return ContactPoints(**fields)


def conical_wheel_table(r0: float, conicity: float, half_spacing: float, rail_radius: float = 0.3,
                        dy_range=(-0.02, 0.02), n_dy=81, roll_range=(-0.02, 0.02), n_roll=5) -> ContactTable:
    """The cone on a knife edge as a :class:`ContactTable` with a lateral and a roll axis.

    The roll axis holds the closed form's own roll dependence (the gap is bilinear in displacement and roll);
    with linear weights between its slices the table reproduces it exactly (the first-order roll correction of a
    wheel profile on a rail profile, which is not this idealised knife edge's, cancels between two slices).
    """
    pair = _ConePair(ConicalWheelOnKnifeEdge(r0, conicity, rail_radius), half_spacing)
    return ContactTable.build(pair, dy_range, n_dy, (0.0, 0.0), 1, roll_range=roll_range, n_roll=n_roll,
                              roll_weight="linear")


def metro_car_assembly(start_s: float = 10.0):
    """The metro car of ``metro_curve_R400`` assembled in static equilibrium at ``start_s`` on the tangent.

    Returns ``(assembly, layout, contact_model)`` (:func:`vtsim.engine.assemble.assemble`'s result).
    """
    from pathlib import Path

    from vtsim.engine.assemble import assemble
    from vtsim.params import load_scenario
    from vtsim.simulation import build_contact_model, build_geometry, build_layout
    from vtsim.vehicle.build import build_topology

    sc = load_scenario("metro_curve_R400")
    pair, table = build_geometry(sc)
    topo = build_topology(sc.vehicle, name=Path(sc.vehicle_path).stem, half_spacing=pair.wheel_half_spacing)
    layout = build_layout(sc)
    cm = build_contact_model(sc, layout)
    asm = assemble(topo, layout, table, cm, 16.67, start_s=start_s, nominal_half_spacing=pair.wheel_half_spacing)
    return asm, layout, cm


def metro_car_at_rest_state(start_s: float = 10.0):
    """The metro car of ``metro_curve_R400`` assembled in static equilibrium at ``start_s`` on the tangent.

    Returns ``(element, (position, rotation, velocity, omega), layout, contact_model)``.
    """
    asm, layout, cm = metro_car_assembly(start_s)
    q, qt = asm.model.current_state()
    state = tuple(np.array(v) for v in asm.model.state_from_coordinates(q, qt))
    return asm.element, state, layout, cm


def compare_force_function_paths(monkeypatch, owner, name):
    """Make every evaluation of the vehicle's force function run by its Python path and by its one-call path
    (``owner.name``, patched to count the calls it served), from the same arc-length guess; the run goes on with the
    Python path's forces. Returns a dict that the run fills: ``compared``, ``one_call`` (calls the one-call path
    served), ``worst`` (largest absolute difference, N or N m), ``irregularity`` and ``nonlinear`` (whether the
    model had them)."""
    from vtsim.engine.model import VehicleModel

    original, one_call = VehicleModel.generalized_forces, getattr(owner, name)
    seen = {"compared": 0, "one_call": 0, "worst": 0.0, "irregularity": False, "nonlinear": False}

    def counted(*args):
        done = one_call(*args)
        seen["one_call"] += bool(done)
        return done

    def both(self, t, q, q_t, distributions=False):
        seen["irregularity"] = self.element.irregularity is not None
        seen["nonlinear"] = self.nonlinear is not None and self.nonlinear.count > 0
        guess = None if self.element._s_guess is None else self.element._s_guess.copy()
        inputs, self._one_call = self._one_call, None
        python = original(self, t, q, q_t, distributions)
        self._one_call = inputs
        if guess is not None:
            self.element._s_guess = guess
            fused = original(self, t, q, q_t, distributions)
            seen["worst"] = max(seen["worst"], float(np.max(np.abs(fused - python))))
            seen["compared"] += 1
        return python

    monkeypatch.setattr(owner, name, counted)
    monkeypatch.setattr(VehicleModel, "generalized_forces", both)
    return seen


#: The driven wheelset of the traction tests: a quarter of the metro car of Yang et al. (2022), Table 1 (10 526 kg,
#: spin inertia 50 kg m^2, rolling radius 0.42 m), conical wheels (0.05) on knife-edge rails 1.5 m apart.
DRIVEN_WHEELSET = SimpleNamespace(radius=0.42, half_spacing=0.75, conicity=0.05, mass=10526.0, spin_inertia=50.0)


def run_driven_wheelset(contact, control, duration, *, length=200.0, hold=True, energy=False, step=1e-3):
    """Run the driven wheelset on tangent track under ``control`` (a DriveControl) with ``contact`` (a
    ContactModel) at 5 m/s, held by the speed-holding drive (gain 20 /s) or free; returns (time, channels, units,
    labels) with the traction and, with ``energy``, the energy channels."""
    from vtsim.engine import SolverSettings
    from vtsim.engine.assemble import assemble
    from vtsim.track import Layout
    from vtsim.vehicle.topology import BodySpec, VehicleTopology, WheelSpec

    w = DRIVEN_WHEELSET
    body = BodySpec("ws1", "wheelset", w.mass, (6000.0, w.spin_inertia, 6000.0), (0.0, 0.0, w.radius))
    wheels = [WheelSpec("ws1.left", "ws1", 1, w.half_spacing, w.radius, "cone", 0),
              WheelSpec("ws1.right", "ws1", -1, -w.half_spacing, w.radius, "cone", 0)]
    topology = VehicleTopology("driven", [body], [], wheels, 1.36)
    layout = Layout([{"kind": "tangent", "length": length}], extrapolate=True)
    solver = SolverSettings(method="generalized_alpha", step=step, output_step=step)
    asm = assemble(topology, layout, conical_wheel_table(w.radius, w.conicity, w.half_spacing), contact, 5.0,
                   solver=solver, duration=duration, nominal_half_spacing=w.half_spacing, traction=control,
                   energy=energy, speed_reference="hold" if hold else None)
    asm.model.loads.drive_gain = 20.0
    status, message = asm.model.run(duration, solver)
    assert status == "completed", message
    time, channels, units, labels, _ = asm.recorder.channels(asm.slot_labels)
    control.channels(len(time), channels, units, labels)
    if energy:
        asm.model.energy.channels(len(time), channels, units)
    return time, channels, units, labels


def coordinate_step(q, j, h, rotation_kinds):
    """``q`` moved by ``h`` in coordinate ``j`` as Exudyn's Newton iteration moves it: added, except for the rotation
    coordinates of a Lie-group (rotation-vector) node, whose rotation is composed with the body-frame increment,
    ``R(q') = R(q) exp([h e]x)`` (the increment a Jacobian's columns refer to)."""
    from scipy.spatial.transform import Rotation

    from vtsim.engine.fast_element import ROT_VECTOR

    out = np.array(q, dtype=float)
    b, k = divmod(j, 6)
    if k < 3 or b >= len(rotation_kinds) or rotation_kinds[b] != ROT_VECTOR:
        out[j] += h
        return out
    e = np.zeros(3)
    e[k - 3] = h
    out[6 * b + 3:6 * b + 6] = (Rotation.from_rotvec(out[6 * b + 3:6 * b + 6]) * Rotation.from_rotvec(e)).as_rotvec()
    return out
