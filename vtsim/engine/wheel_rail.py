"""The wheel–rail element: from body states to contact forces, for all wheels of a vehicle in one evaluation.

This module holds the element's interface and knows nothing of Exudyn (it is tested on its own);
:mod:`vtsim.engine.model` calls :meth:`WheelRailElement.evaluate` from one ``ObjectGenericODE2`` force function.
The work of an evaluation is one compiled call (:mod:`vtsim.engine.fast_element`), for all ``W`` wheels and their
``K`` contact slots:

1. wheel reference point (taping line) of each wheel from its body's pose;
2. its track coordinate ``s`` by projection on the layout centreline (Newton, warm-started from the last call);
3. its pose relative to its (possibly irregular) rail, in the wheel–rail pair's own coordinates (the right wheel
   mirrored, so that both wheels use one contact table, and its contact solved as the mirror image of a left
   wheel's);
4. the contact points from the contact table of :mod:`vtsim.geometry` (trace-line method, Yang et al. 2022,
   eqs. 3-8);
5. kinematics: velocity of the wheel material point at each contact, rolling speed, creepages
   ``xi = v.t_x / V``, ``eta = v.t_y / V``, spin ``phi = omega.n / V`` (Kalker's definitions, wheel relative to a
   rail at rest);
6. normal force from the penetration by the chosen normal model plus a small viscous term on the approach rate,
   creep forces from the tangential model (the kernels of :mod:`vtsim.contact.patch_solver`, which
   :class:`vtsim.contact.ContactModel` runs too);
7. force and moment on each body (about its centre of gravity), and the equal and opposite forces on the rails
   (kept for flexible track).

Frames: global x-y-z (z up); the track-following frame of :meth:`vtsim.track.Layout.frame` (x along the track,
y to the left, z up); the contact frame per point (``n`` from rail into wheel, ``t_x`` along the track projected on
the tangent plane, ``t_y = n x t_x``, to the left).

``NUMBA_DISABLE_JIT=1`` runs the same code as Python, for debugging.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


#: Default viscous damping on the normal approach rate, N s/m: about 5 % of critical for one half-wheelset
#: (640 kg) on a Hertz stiffness of 1.5e9 N/m; it only calms the high-frequency contact mode.
DEFAULT_NORMAL_DAMPING = 1.0e5

#: Least Hertz curvature (1/m) passed to the contact model: near-conformal contacts (the S1002 flange root on a
#: rail's gauge corner) have ``B`` near zero or negative, where Hertz does not hold; the floor caps the equivalent
#: lateral radius at 2 m, about the size of a fully worn-in tread (use MKP-YAW for conformal contact).
MIN_CURVATURE = 0.25

#: Codes of ``kind`` for a contact point.
KIND_NAMES = ("tread", "flange", "flange_back")


@dataclass
class WheelLayout:
    """Which body carries each wheel and where (arrays of shape (W,)).

    Attributes
    ----------
    body : ndarray of int
        Index of the body carrying the wheel profile.
    side : ndarray of float
        +1 left, -1 right.
    lateral_position : ndarray, m
        Lateral position of the taping line in the body frame (signed).
    nominal_radius : ndarray, m
    wheelset : ndarray of int
    labels : list of str
    """

    body: np.ndarray
    side: np.ndarray
    lateral_position: np.ndarray
    nominal_radius: np.ndarray
    wheelset: np.ndarray
    labels: list


def rotation_from_rotation_vector(theta: np.ndarray) -> np.ndarray:
    """Rotation matrices from rotation vectors (Rodrigues), vectorised.

    Parameters
    ----------
    theta : ndarray, shape (n, 3), rad

    Returns
    -------
    ndarray, shape (n, 3, 3)
    """
    angle = np.sqrt(np.einsum("ij,ij->i", theta, theta))
    small = angle < 1e-8
    safe = np.where(small, 1.0, angle)
    # sin(a)/a and (1-cos a)/a^2 with their Taylor limits near zero.
    s = np.where(small, 1.0 - angle ** 2 / 6.0, np.sin(safe) / safe)
    c = np.where(small, 0.5 - angle ** 2 / 24.0, (1.0 - np.cos(safe)) / safe ** 2)
    x, y, z = theta[:, 0], theta[:, 1], theta[:, 2]
    k = np.zeros((theta.shape[0], 3, 3))
    k[:, 0, 1], k[:, 0, 2], k[:, 1, 2] = -z, y, -x
    k[:, 1, 0], k[:, 2, 0], k[:, 2, 1] = z, -y, x
    return np.eye(3) + s[:, None, None] * k + c[:, None, None] * (k @ k)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product over the last axis, written out (``np.cross`` costs several microseconds on small arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a1 * b2 - a2 * b1
    out[..., 1] = a2 * b0 - a0 * b2
    out[..., 2] = a0 * b1 - a1 * b0
    return out


class TrackFrameTable:
    """The layout's track-following frame tabulated for fast lookup in the hot path.

    :meth:`vtsim.track.Layout.frame` integrates the clothoids exactly but costs about 100 us a call; the element
    calls it for every wheel at every evaluation. Here heading and roll are interpolated linearly and the centreline
    position by cubic Hermite interpolation with the exact tangents at the nodes, on a grid of ``step`` metres.
    With 0.25 m the position error is below 1e-9 m on a 50 m radius (Hermite error ~ kappa^3 h^4 / 384) and heading
    is exact on circles and tangents (linear in s there).

    Parameters
    ----------
    layout : vtsim.track.Layout
    margin : float, m
        Length tabulated before the start and after the end (the layout must allow extrapolation).
    step : float, m
    """

    def __init__(self, layout, margin: float = 60.0, step: float = 0.25):
        lo = -margin if getattr(layout, "extrapolate", False) else 0.0
        hi = layout.length + (margin if getattr(layout, "extrapolate", False) else 0.0)
        n = int(np.ceil((hi - lo) / step)) + 1
        self.s0 = lo
        self.step = (hi - lo) / (n - 1)
        self.inv_step = 1.0 / self.step
        grid = lo + self.step * np.arange(n)
        frame = layout.frame(grid)
        self.n = n
        self.x = frame.origin[:, 0].copy()
        self.y = frame.origin[:, 1].copy()
        self.z = frame.origin[:, 2].copy()
        self.heading = np.asarray(frame.heading, dtype=float).copy()
        rot = frame.rotation
        self.roll = np.arctan2(rot[:, 2, 1], rot[:, 2, 2])
        self.layout = layout

    def frame(self, s: np.ndarray):
        """Origin (n, 3) and rotation (n, 3, 3) of the track frame at arc lengths ``s`` (m)."""
        u = (s - self.s0) * self.inv_step
        j = np.clip(u.astype(int), 0, self.n - 2)
        t = u - j
        h = self.step
        psi0, psi1 = self.heading[j], self.heading[j + 1]
        c0, s0, c1, s1 = np.cos(psi0), np.sin(psi0), np.cos(psi1), np.sin(psi1)
        t2, t3 = t * t, t * t * t
        h00, h10, h01, h11 = 2 * t3 - 3 * t2 + 1, t3 - 2 * t2 + t, -2 * t3 + 3 * t2, t3 - t2
        x = h00 * self.x[j] + h10 * h * c0 + h01 * self.x[j + 1] + h11 * h * c1
        y = h00 * self.y[j] + h10 * h * s0 + h01 * self.y[j + 1] + h11 * h * s1
        z = self.z[j] + t * (self.z[j + 1] - self.z[j])
        psi = psi0 + t * (psi1 - psi0)
        phi = self.roll[j] + t * (self.roll[j + 1] - self.roll[j])
        cp, sp, cf, sf = np.cos(psi), np.sin(psi), np.cos(phi), np.sin(phi)
        rot = np.empty(s.shape + (3, 3))
        rot[..., 0, 0], rot[..., 0, 1], rot[..., 0, 2] = cp, -sp * cf, sp * sf
        rot[..., 1, 0], rot[..., 1, 1], rot[..., 1, 2] = sp, cp * cf, -cp * sf
        rot[..., 2, 0], rot[..., 2, 1], rot[..., 2, 2] = 0.0, sf, cf
        origin = np.empty(s.shape + (3,))
        origin[..., 0], origin[..., 1], origin[..., 2] = x, y, z
        return origin, rot


class WheelRailElement:
    """All wheel–rail contacts of one vehicle.

    Parameters
    ----------
    wheels : WheelLayout
    table : vtsim.geometry.ContactTable
        Contact geometry of the wheel–rail pair (one table serves all wheels, the right ones mirrored).
    contact_model : vtsim.contact.ContactModel
        Normal and tangential model, material and friction.
    layout : vtsim.track.Layout
    nominal_half_spacing : float, m
        Lateral position of the taping line of a centred left wheel in the track frame (right: minus it).
    irregularity : object or None
        ``rail_offsets(s, side) -> (dy, dz, d(dy)/ds, d(dz)/ds)`` of the rail under each wheel, or None.
    normal_damping : float, N s/m

    Raises
    ------
    ValueError
        When ``table`` is not a :class:`~vtsim.geometry.ContactTable` or ``contact_model`` not a
        :class:`~vtsim.contact.ContactModel`.
    """

    def __init__(self, wheels: WheelLayout, table, contact_model, layout, nominal_half_spacing: float,
                 irregularity=None, normal_damping: float = DEFAULT_NORMAL_DAMPING):
        from vtsim.engine.fast_element import FastElement

        self.wheels = wheels
        self.table = table
        self.contact_model = contact_model
        self.layout = layout
        self.track = TrackFrameTable(layout)
        self.nominal_half_spacing = float(nominal_half_spacing)
        # Height of the wheel reference point above the rail origin when it just touches (the table's reference);
        # the rail profile origin lies on the track plane z = 0.
        self.nominal_height = np.asarray(getattr(table, "nominal_height", None) or wheels.nominal_radius, dtype=float)
        self.irregularity = irregularity
        #: Flexible track: an object with ``add_offsets(s, irr)`` that adds the elastic motion of the rail under each
        #: wheel to the rows of :data:`vtsim.engine.fast_element.N_IRR` (None: rigid rails).
        self.rail_motion = None
        self.normal_damping = float(normal_damping)
        self.n_wheels = len(wheels.body)
        # Friction model of each wheel's rail (0 left, 1 right) when the contact model has one per rail.
        n_frictions = len(getattr(contact_model, "frictions", (None,)))
        self._friction_index = np.where(wheels.side > 0, 0, 1).astype(int) if n_frictions > 1 else None
        self._s_guess = None
        self.last = None  # mapping of per-contact arrays of the last evaluation (for recording)
        self.fast = FastElement(self)

    # ------------------------------------------------------------------------------------------- evaluate
    def evaluate(self, position, rotation, velocity, omega, t: float = 0.0, distributions: bool = False):
        """Contact forces on the bodies for one state.

        Parameters
        ----------
        position : ndarray, shape (B, 3), m
            Centre of gravity of each body (global).
        rotation : ndarray, shape (B, 3, 3)
            Rotation matrix of each body (columns: body axes in global coordinates).
        velocity : ndarray, shape (B, 3), m/s
        omega : ndarray, shape (B, 3), rad/s
            Angular velocity, global components.
        t : float, s
        distributions : bool
            Also solve the patches of the contacts again with their distributions (pressure, traction, slip,
            stick, friction, power density on the cell grid), for recording: ``last["patches"]``.

        Returns
        -------
        force : ndarray, shape (B, 3), N
            Total contact force on each body (global).
        moment : ndarray, shape (B, 3), N m
            Total contact moment on each body about its centre of gravity (global).

        Raises
        ------
        ValueError
            When a wheel leaves the range of the contact table, or the state is not finite (with the wheel named).
        """
        force, moment, self.last = self.fast.evaluate(position, rotation, velocity, omega,
                                                      distributions=distributions)
        return force, moment

    def wheel_forces_track(self):
        """Lateral ``Y`` and vertical ``Q`` of each contact of the last evaluation, shape (W, K), N.

        ``Q`` is the force of the wheel on the rail, positive downwards; ``Y`` is the lateral force of the wheel on
        the rail, positive towards the rail's field side (outwards), so a flange contact has ``Y > 0``.
        """
        last = self.last
        f_t = np.einsum("wji,wkj->wki", last["frame_rotation"], last["force_global"])  # track axes, on the wheel
        q = f_t[:, :, 2]
        y = -self.wheels.side[:, None] * f_t[:, :, 1]
        return y, q

    def rail_forces(self):
        """Forces of the wheels on the rails at the contact points (global, (W, K, 3), N) of the last evaluation.

        Equal and opposite to the contact forces on the wheels: what a flexible track model takes as its load.
        """
        return -self.last["force_global"], self.last["position_global"]
