"""Motor rotors and torsional couplings of the driven wheelsets that have a drivetrain.

One extra ODE2 coordinate per such wheelset: the motor rotor angle ``theta_m`` about the motor shaft, relative to
the body the drive is mounted on (the wheelset's bogie, which takes the reactions). The rotor's equation and the
coupling torque on the wheelset are those of :class:`vtsim.traction.drivetrain.Drivetrain` (its methods are
called here; this module only maps them onto the bodies)::

    J_m theta_m'' = T_eff - T_c / i,       T_c = k delta + c delta',      delta = theta_m / i - phi_w

with ``phi_w`` the wheelset's spin angle relative to its bogie (from the two rotation matrices: it needs no
unwrapped angle, the twist ``delta`` is small and is taken on the branch nearest ``theta_m / i``), ``T_eff`` the
motor torque after the gear loss. ``T_c`` acts on the wheelset about its axle; the bogie takes the reactions of the
stator and of the gear housing, ``-(T_eff + T_c (1 - 1/i))``, so the drive's internal torques sum to zero.

The rotor angle is measured from the bogie: the bogie's pitch acceleration does not act on the rotor inertia (the
rotor's ``J_m``, about 1.5 kg m^2, is some 0.1 % of a bogie's pitch inertia).

A drive with ``braking_by = "friction"`` puts its braking torques (negative) directly on the wheelset with the
reaction on the bogie (a disc or tread brake), not through the motor; its motoring goes through the drivetrain.
"""
from __future__ import annotations

import math

import numpy as np

from vtsim.engine.fast_element import ROT_XYZ

#: Index of the spin (body y) coordinate within a rigid body's six ODE2 coordinates and of its rotation part.
_SPIN, _ROT = 4, 3


class RotorCoupling:
    """The rotor DOFs of the driven wheelsets with a drivetrain (``DriveControl.drivetrains`` not None).

    Parameters
    ----------
    control : vtsim.traction.loop.DriveControl
        Bound to the model (``bodies``, ``reactions``, ``radius``).
    """

    def __init__(self, control):
        self.control = control
        trains = control.wheelset_drivetrains
        self.slots = np.array([j for j, d in enumerate(trains) if d is not None], dtype=int)
        self.n = len(self.slots)
        self.bodies = np.asarray(control.bodies, dtype=int)[self.slots]
        self.reactions = [control.reactions[j] for j in self.slots]
        self.trains = [trains[j] for j in self.slots]
        # wheelsets sharing one Drivetrain (one [[drive]] table) are evaluated in one vectorised call
        groups = {}
        for k, d in enumerate(self.trains):
            groups.setdefault(id(d), (d, []))[1].append(k)
        self.groups = [(d, np.array(ks, dtype=int)) for d, ks in groups.values()]
        self.gear = np.array([d.gear_ratio for d in self.trains])
        self.inertia = np.array([d.rotor_inertia for d in self.trains])
        self.stiffness = np.array([d.torsional_stiffness for d in self.trains])
        self.damping = np.array([d.torsional_damping for d in self.trains])
        self.offset = 0          # first rotor coordinate in the vehicle object (set by the model)
        zeros = np.zeros(self.n)
        self.last = {"motor_torque": zeros.copy(), "coupling_torque": zeros.copy(), "twist": zeros.copy(),
                     "rotor_speed": zeros.copy(), "effective_torque": zeros.copy()}

    # ---------------------------------------------------------------------------------------------- kinematics
    def _reaction_rotation(self, rotation):
        return np.stack([rotation[r] if r is not None else np.eye(3) for r in self.reactions])

    def spin(self, rotation, omega):
        """Spin angle (rad, in (-pi, pi]) and spin rate (rad/s) of each wheelset relative to its bogie, about the
        wheelset's axle."""
        rw = rotation[self.bodies]
        rb = self._reaction_rotation(rotation)
        rel = np.einsum("kji,kjl->kil", rb, rw)                    # R_b^T R_w
        phi = np.arctan2(rel[:, 0, 2], rel[:, 0, 0])
        axis = rw[:, :, 1]
        ob = np.stack([omega[r] if r is not None else np.zeros(3) for r in self.reactions])
        rate = np.einsum("ki,ki->k", omega[self.bodies] - ob, axis)
        return phi, rate

    def initial_state(self, wheelset_torque, spin_rate):
        """Rotor angles and speeds at the start: the coupling pre-twisted to carry ``wheelset_torque`` (N m) and the
        rotor turning with the wheelset (``spin_rate`` rad/s relative to the bogie)."""
        theta = self.gear * np.asarray(wheelset_torque, dtype=float) / self.stiffness
        return theta, self.gear * np.asarray(spin_rate, dtype=float)

    def _unwrapped(self, theta_m, phi):
        """The wheelset angle on the branch nearest ``theta_m / i`` (the twist is far below pi)."""
        ref = theta_m / self.gear
        return phi + 2.0 * math.pi * np.round((ref - phi) / (2.0 * math.pi))

    # ---------------------------------------------------------------------------------------------- loads
    def loads(self, theta_m, omega_m, rotation, omega, wheelset_torque, moment):
        """Add the coupling torques and their reactions to ``moment`` (B, 3, global, N m); return the generalised
        forces on the rotor coordinates (N m).

        ``wheelset_torque`` (N m) is the torque the drive demands at the wheelset; the motor torque is the one that
        gives it in steady running (:meth:`Drivetrain.motor_torque_for_torque`)."""
        phi, rate = self.spin(rotation, omega)
        theta_w = self._unwrapped(theta_m, phi)
        tm = np.empty(self.n)
        teff = np.empty(self.n)
        tc = np.empty(self.n)
        for d, ks in self.groups:
            tm[ks] = d.motor_torque_for_torque(wheelset_torque[ks])
            teff[ks] = d.effective_motor_torque(tm[ks], omega_m[ks])
            tc[ks] = d.coupling_torque(theta_m[ks], theta_w[ks], omega_m[ks], rate[ks])
        i = self.gear
        for k, (body, reaction) in enumerate(zip(self.bodies, self.reactions)):
            axis = rotation[body][:, 1]
            moment[body] += tc[k] * axis
            if reaction is not None:
                moment[reaction] -= (teff[k] + tc[k] * (1.0 - 1.0 / i[k])) * axis
        last = self.last
        last["motor_torque"] = tm
        last["effective_torque"] = teff
        last["coupling_torque"] = tc
        last["twist"] = theta_m / i - theta_w
        last["rotor_speed"] = np.asarray(omega_m, dtype=float).copy()
        return teff - tc / i

    def jacobian_triplets(self, q, f_q, f_v, increment_map, rot_kind):
        """Entries of the left-hand-side Jacobian ``-(f_q dQ/dq + f_v dQ/dq_t)`` of the couplings (rows, columns,
        values, in the vehicle object's coordinates).

        The coupling torque enters three rows (wheelset spin ``+T_c``, rotor ``-T_c/i``, bogie spin
        ``-(1 - 1/i) T_c``, both bodies in their own axes, the axle taken along the bogie's y axis) and depends on
        the rotor angle (1/i), the wheelset's and the bogie's rotation coordinates (their body-frame increments
        about y, through ``increment_map``: :func:`vtsim.engine.fast_element.increment_map`) and the corresponding
        rates: a rank-one block per wheelset. A bogie's Tait-Bryan angles (``rot_kind`` of its body
        ``ROT_XYZ``) take its row and its rate through the same map (their rates give the body-frame angular
        velocity, their generalised force the torque mapped onto them). The gear loss's dependence on the sign of
        the power flow is left out."""
        rows, cols, vals = [], [], []
        q = np.asarray(q, dtype=float).reshape(-1)
        jr = np.empty((3, 3))
        for k in range(self.n):
            i = self.gear[k]
            w, b = int(self.bodies[k]), self.reactions[k]
            r = self.offset + k
            recv = [(6 * w + _SPIN, 1.0), (r, -1.0 / i)]
            pos = [(r, 1.0 / i)]
            vel = [(r, 1.0 / i), (6 * w + _SPIN, -1.0)]
            increment_map(int(rot_kind[w]), *q[6 * w + _ROT:6 * w + 6], jr)
            pos += [(6 * w + _ROT + m, -jr[1, m]) for m in range(3)]
            if b is not None:
                increment_map(int(rot_kind[b]), *q[6 * b + _ROT:6 * b + 6], jr)
                pos += [(6 * b + _ROT + m, jr[1, m]) for m in range(3)]
                if rot_kind[b] == ROT_XYZ:
                    recv += [(6 * b + _ROT + m, -(1.0 - 1.0 / i) * jr[1, m]) for m in range(3)]
                    vel += [(6 * b + _ROT + m, jr[1, m]) for m in range(3)]
                else:
                    recv.append((6 * b + _SPIN, -(1.0 - 1.0 / i)))
                    vel.append((6 * b + _SPIN, 1.0))
            kq, cv = f_q * self.stiffness[k], f_v * self.damping[k]
            for row, g in recv:
                for col, a in pos:
                    rows.append(row), cols.append(col), vals.append(-kq * g * a)
                for col, a in vel:
                    rows.append(row), cols.append(col), vals.append(-cv * g * a)
        return np.array(rows, dtype=int), np.array(cols, dtype=int), np.array(vals, dtype=float)

    # ---------------------------------------------------------------------------------------------- energy
    def kinetic_energy(self, omega_m):
        """Rotor kinetic energy ``J_m theta_m'^2 / 2`` (J)."""
        return float(0.5 * np.sum(self.inertia * np.asarray(omega_m) ** 2))

    def elastic_energy(self):
        """Coupling strain energy ``k delta^2 / 2`` at the last evaluation (J)."""
        return float(0.5 * np.sum(self.stiffness * self.last["twist"] ** 2))

    def powers(self, rate_rel):
        """Motor air-gap power ``T_m theta_m'``, gear loss and coupling damping power at the last evaluation
        (W, each summed over the wheelsets); ``rate_rel`` the wheelsets' spin rates relative to their bogies."""
        last = self.last
        om = last["rotor_speed"]
        motor = float(np.sum(last["motor_torque"] * om))
        gear = float(np.sum((last["motor_torque"] - last["effective_torque"]) * om))
        twist_rate = om / self.gear - np.asarray(rate_rel)
        damping = float(np.sum(self.damping * twist_rate ** 2))
        return motor, gear, damping
