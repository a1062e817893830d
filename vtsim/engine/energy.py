"""Energy and power channels of a run: the terms of the vehicle's energy balance at each output sample.

Asked for by ``[output] energy = true`` (they cost some Exudyn output calls per sample). With ``E`` the mechanical
energy of the vehicle (bodies' and motor rotors' kinetic energy, gravity, the elastic energy of the linear
suspension and of the drive couplings), the balance over a run is::

    W_drive + W_brake + W_speed_holding + W_contact + W_nonlinear = dE + W_suspension_damping + W_coupling_damping
                                                                    + W_gear_loss

with ``W_x`` the time integrals of the ``power.*`` channels. ``power.contact`` is the power of the wheel–rail loads
on the vehicle (on rigid track: minus the creep dissipation, the normal contact's damping and the rate of its
elastic energy); :func:`vtsim.post.balance.energy_balance` integrates the channels and splits the contact term into
the creep work (from the contact channels) and the rest.

Channels (J or W, one column):

* ``energy.kinetic``: ``sum m v^2/2 + omega_b^T J omega_b / 2`` over the bodies (body-frame angular velocity, the
  principal inertias of the bodies) plus the rotors' ``J_m theta_m'^2 / 2``;
* ``energy.gravity``: ``sum m g z``;
* ``energy.suspension_elastic``: ``(d - d0)^T K (d - d0) / 2`` over the linear connections (``d`` their local
  displacement and rotation, ``d0`` the offset that makes them carry their static force): the translational
  springs of the force function (:meth:`vtsim.engine.suspension.LinearConnections.energy`), the wheel bearings'
  ``k |e0 x e1|^2 / 2`` (:class:`vtsim.engine.suspension.WheelBearings`) and the rotational components of
  Exudyn's connectors;
* ``energy.coupling_elastic``: the drive couplings' ``k delta^2 / 2``;
* ``power.drive``: motor air-gap power ``T_m theta_m'`` (drives with a drivetrain) and ``T omega_rel`` of the
  torques put on wheelsets directly (spin rate relative to the bogie); ``power.brake``: the friction brakes' ``T
  omega_rel`` (negative while braking);
* ``power.speed_holding``: the speed-holding drive's force times the carbodies' velocity;
* ``power.contact``, ``power.nonlinear``: ``sum F . v + M . omega`` of the wheel–rail loads and of the nonlinear
  suspension parts on the bodies;
* ``power.suspension_damping``: ``v^T D v`` over the linear connections and the bearings (>= 0);
* ``power.coupling_damping``, ``power.gear_loss``: of the drivetrains (>= 0).
"""
from __future__ import annotations

import numpy as np

from vtsim.vehicle.statics import GRAVITY

#: Channel names and units, in recording order.
ENERGY_UNITS = {
    "energy.kinetic": "J", "energy.gravity": "J", "energy.suspension_elastic": "J", "energy.coupling_elastic": "J",
    "power.drive": "W", "power.brake": "W", "power.speed_holding": "W", "power.contact": "W", "power.nonlinear": "W",
    "power.suspension_damping": "W", "power.coupling_damping": "W", "power.gear_loss": "W",
}


class EnergyMeter:
    """Records the energy and power channels at each output sample (module docstring).

    Parameters
    ----------
    model : vtsim.engine.model.VehicleModel
    """

    def __init__(self, model):
        bodies = model.topology.bodies
        self.mass = np.array([b.mass for b in bodies], dtype=float)
        self.inertia = np.array([b.inertia for b in bodies], dtype=float)
        self._kept = {}
        self.samples = []

    def keep(self, name, force, moment):
        """Keep a copy of one part of the body loads of the current evaluation (global force and moment)."""
        self._kept[name] = (np.array(force, dtype=float), None if moment is None else np.array(moment, dtype=float))

    def _power(self, name, velocity, omega):
        force, moment = self._kept.get(name, (None, None))
        if force is None:
            return 0.0
        p = float(np.einsum("bi,bi->", force, velocity))
        if moment is not None:
            p += float(np.einsum("bi,bi->", moment, omega))
        return p

    def sample(self, model, t, q, q_t):
        """One sample at the end-of-step state at time ``t`` (the model has just evaluated its loads there)."""
        q = np.asarray(q, dtype=float).reshape(-1, 6)
        q_t = np.asarray(q_t, dtype=float).reshape(-1, 6)
        position, rotation, velocity, omega = model.state_from_coordinates(q.ravel(), q_t.ravel())
        body_omega = np.einsum("bji,bj->bi", rotation, omega)   # R^T omega: principal axes
        kinetic = 0.5 * float(np.sum(self.mass * np.sum(velocity ** 2, axis=1))
                              + np.sum(self.inertia * body_omega ** 2))
        gravity = float(GRAVITY * np.sum(self.mass * position[:, 2]))
        elastic, damping = model.linear.energy(position, rotation, velocity, omega)
        bearing_elastic, bearing_damping = model.bearings.energy(rotation, omega)
        elastic += bearing_elastic
        damping += bearing_damping
        for obj, k, d, offset in model._connectors:
            disp, vel = model.connector_motion(obj)
            disp = disp - offset
            elastic += 0.5 * float(np.sum(k * disp ** 2))
            damping += float(np.sum(d * vel ** 2))
        coupling_elastic = coupling_damping = gear = 0.0
        drive = brake = 0.0
        control = model.loads.traction
        if control is not None:
            state = control.drive_state
            rel = np.array([(omega[b] - (omega[r] if r is not None else 0.0)) @ rotation[b][:, 1]
                            for b, r in zip(control.bodies, control.reactions)])
            direct = np.array(state["coupling_torque"], dtype=float)
            rotors = model.rotors
            if rotors is not None:
                direct[rotors.slots] = 0.0
                kinetic += rotors.kinetic_energy(rotors.last["rotor_speed"])
                coupling_elastic = rotors.elastic_energy()
                motor, gear, coupling_damping = rotors.powers(rel[rotors.slots])
                drive += motor
            drive += float(np.sum(direct * rel))
            brake = float(np.sum(np.asarray(state["brake_torque"]) * rel))
        if model.loads.torques:
            s_ref, _ = model.track_reference()
            for body, reaction, torque in model.loads.torques:
                rate = (omega[body] - (omega[reaction] if reaction is not None else 0.0)) @ rotation[body][:, 1]
                drive += float(torque(t, s_ref)) * rate
        self.samples.append([kinetic, gravity, elastic, coupling_elastic, drive, brake,
                             self._power("speed_holding", velocity, omega), self._power("contact", velocity, omega),
                             self._power("nonlinear", velocity, omega), damping, coupling_damping, gear])

    def channels(self, n, channels, units):
        """Add the channels of the first ``n`` samples (a missing last sample repeats)."""
        if not self.samples or n == 0:
            return
        data = np.array(self.samples[:n])
        if len(data) < n:
            data = np.concatenate([data, np.repeat(data[-1:], n - len(data), axis=0)])
        for r, (name, unit) in enumerate(ENERGY_UNITS.items()):
            channels[name] = data[:, r].copy()
            units[name] = unit
