"""Assembly of a vehicle on track in Exudyn, time integration and recording.

The only module of vtsim that imports exudyn. It builds a fresh Exudyn system for every run:

* one rigid body per :class:`vtsim.vehicle.topology.BodySpec` (a Lie-group rotation-vector node for the bodies
  that spin, wheelsets and wheels, Tait-Bryan angles x-y-z for the others; reference rotation the identity);
* one ``ObjectConnectorRigidBodySpringDamper`` for the rotational components of a connection that has them, with
  diagonal stiffness and damping in the axes of ``body0`` and an offset that makes it carry its static moment at
  the initial state (equilibrium, not a transient); the translational springs and dampers of every connection are
  in the force function (:mod:`vtsim.engine.suspension`);
* one ``ObjectGenericODE2`` over all body nodes, zero mass matrix, whose Python force function returns, in one
  vectorised evaluation, the wheel–rail forces (:class:`vtsim.engine.wheel_rail.WheelRailElement`), the
  suspension's translational springs and dampers and its nonlinear parts (bump stops, piecewise-linear
  characteristics, damper blow-off), traction/braking torques
  and the speed-holding drive. Of the ways to feed Python forces to Exudyn this was the fastest measured (one
  call per evaluation for all wheels instead of one user-function object per wheel).

A post-step function records the output channels into preallocated arrays, updates the progress bar and watches
for derailment, loss of contact and divergence; it stops the solver with a message that says when, where, which
wheel and why, and the channels computed so far are kept.
"""
from __future__ import annotations

import math
import sys
import time as _time
from dataclasses import dataclass, field

import exudyn as exu
import exudyn.solver as exu_solver
import numpy as np
from exudyn.utilities import RigidBodyInertia

import exudyn.itemInterface as eii

from vtsim.engine.recorder import all_finite
from vtsim.engine import fast_element, force_function
from vtsim.engine.suspension import LinearConnections, WheelBearings, merged
from vtsim.engine.wheel_rail import WheelRailElement
from vtsim.params.schemas_scenario import DEFAULT_NEWTON_TOLERANCE, DEFAULT_SPECTRAL_RADIUS
from vtsim.vehicle.statics import GRAVITY
from vtsim.vehicle.topology import SPINNING_KINDS



def _check_wheel_bearing(connection, k, dmp, static_force):
    """A wheel bearing (:class:`vtsim.engine.suspension.WheelBearings` for roll and yaw, global-axes springs for the
    translations) needs an axle bridge, isotropic translations and equal roll and yaw (stiffness ``k``, damping
    ``dmp``, 6 components each), no spin stiffness and no static roll or yaw moment (``static_force``): its law
    has no preload across the axle (a wheel's contact lies under its centre)."""
    if connection.body0 is None:
        raise ValueError(f"wheel bearing {connection.name}: it needs an axle bridge (body0), not the ground")
    if not (np.ptp(k[:3]) == 0.0 and np.ptp(dmp[:3]) == 0.0 and k[3] == k[5] and dmp[3] == dmp[5]):
        raise ValueError(f"wheel bearing {connection.name}: it needs isotropic translational stiffness and damping "
                         f"and equal roll and yaw ones (got stiffness {k}, damping {dmp})")
    if k[4] != 0.0 or dmp[4] != 0.0:
        raise ValueError(f"wheel bearing {connection.name}: the spin must be free (got spin stiffness {k[4]}, "
                         f"damping {dmp[4]})")
    preload = np.divide(np.asarray(static_force, dtype=float)[3:], k[3:], out=np.zeros(3), where=k[3:] > 0)
    if np.max(np.abs(preload)) > 1e-9:
        raise ValueError(f"wheel bearing {connection.name}: a static roll or yaw preload (offset {preload} rad) "
                         "cannot be built: the bearing's law has none across the axle")


@dataclass
class SolverSettings:
    """Time integration settings.

    Attributes
    ----------
    method : str
        ``"rk44"`` (explicit Runge–Kutta 4, fixed step; the reference preset), ``"dopri5"`` or ``"ode23"``
        (explicit, adaptive), ``"generalized_alpha"`` (implicit, fixed step, with the Jacobian of
        :meth:`VehicleModel.force_jacobian`; the fast and accurate presets) or ``"trapezoidal_index2"``
        (Exudyn's implicit trapezoidal rule: Newmark beta = 1/4, gamma = 1/2 with index-2 constraints, fixed step).
    step : float, s
        Fixed step, or the largest step of an adaptive method.
    output_step : float, s
        Interval between recorded samples.
    patch_every : int
        Store full patch distributions every this many output samples (0: never).
    rtol, atol : float
        Relative and absolute error tolerances of the adaptive explicit methods.
    newton_tolerance : float
        Implicit methods: factor by which Newton's iteration must reduce the residual of a step (Exudyn's
        ``newton.relativeTolerance``), with the Jacobian of the wheel–rail forces from
        :meth:`VehicleModel.force_jacobian`.
    spectral_radius : float
        Generalised-alpha: spectral radius at infinite frequency (1: no numerical damping; Exudyn's default 0.9
        damps the modes far above 1 / step slightly, Arnold and Brüls, Convergence of the generalized-alpha scheme
        for constrained mechanical systems, 2007). A flexible track's massless coordinates need less
        (:data:`vtsim.params.schemas_scenario.FLEXIBLE_TRACK_SPECTRAL_RADIUS`).
    """

    method: str = "rk44"
    step: float = 1.0e-4
    output_step: float = 1.0e-3
    patch_every: int = 0
    rtol: float = 1e-6
    atol: float = 1e-7
    newton_tolerance: float = DEFAULT_NEWTON_TOLERANCE
    spectral_radius: float = DEFAULT_SPECTRAL_RADIUS


@dataclass
class FailureLimits:
    """Limits that stop a run.

    Attributes
    ----------
    y_over_q : float
        Derailment quotient limit (Nadal's limit for a 70 deg flange and mu = 0.3 is about 0.8-1.2; EN 14363
        uses 0.8 over 2 m for curves of R >= 250 m).
    y_over_q_distance : float, m
        Distance over which Y/Q must stay above the limit to count as flange climb.
    wheel_lift : float, m
        Wheel lift above its nominal height that counts as derailment (about the flange height, 25-28 mm, minus
        a margin).
    lost_contact_distance : float, m
        Distance a wheel may run with no contact at all before the run stops.
    """

    y_over_q: float = 1.2
    y_over_q_distance: float = 2.0
    wheel_lift: float = 0.020
    lost_contact_distance: float = 1.0


#: Exudyn solver of each :attr:`SolverSettings.method`.
SOLVER_TYPES = {
    "rk44": exu.DynamicSolverType.RK44,
    "rk67": exu.DynamicSolverType.RK67,
    "dopri5": exu.DynamicSolverType.DOPRI5,
    "ode23": exu.DynamicSolverType.ODE23,
    "generalized_alpha": exu.DynamicSolverType.GeneralizedAlpha,
    "trapezoidal_index2": exu.DynamicSolverType.TrapezoidalIndex2,
}
IMPLICIT_METHODS = ("generalized_alpha", "trapezoidal_index2")

#: Evaluations of the force function a step that Exudyn's check of memory allocations allows for (see
#: :meth:`VehicleModel.run`): more than RK44's four stages and than the two to five evaluations a step of the
#: implicit solvers on the vehicles measured (the tram: 4.9).
EVALUATIONS_PER_STEP_ALLOWED = 12

#: Above this many body coordinates the implicit solvers use Exudyn's sparse linear solver (and always with a
#: flexible track). Measured with the same evaluations and Jacobians: the tram (35 bodies, 210 coordinates), first
#: 2.5 s, 7.3 s of wall time sparse against 12.1 s dense; the metro car (7 bodies, 42), first 4 s, 5.4 s sparse
#: against 3.9 s dense.
SPARSE_SOLVER_COORDINATES = 120


def exudyn_solver_type(method: str):
    """The ``exudyn.DynamicSolverType`` run for a :attr:`SolverSettings.method`."""
    if method not in SOLVER_TYPES:
        raise ValueError(f"solver method {method!r} is unknown; expected one of {sorted(SOLVER_TYPES)}")
    return SOLVER_TYPES[method]


#: How a run ends (``VehicleModel.run``).
STATUSES = ("completed", "derailed", "lost_contact", "diverged", "interrupted")


class RunStopped(RuntimeError):
    """Raised inside the run when a failure limit is exceeded (caught by :meth:`VehicleModel.run`)."""


class SpeedTable:
    """A reference speed ``v(s)`` (m/s) that depends on the track position only: linear in the table ``s`` (m),
    ``v`` (m/s), constant beyond its ends (one entry: a constant speed). Called as ``v_ref(t, s)``. The
    compiled force function takes it as it is; any other callable ``v_ref(t, s)`` runs in Python."""

    def __init__(self, s, v):
        self.s = np.ascontiguousarray(np.atleast_1d(s), dtype=float)
        self.v = np.ascontiguousarray(np.atleast_1d(v), dtype=float)
        if self.s.shape != self.v.shape or self.s.size == 0 or np.any(np.diff(self.s) <= 0):
            raise ValueError(f"speed table: {self.s.size} positions and {self.v.size} speeds; expected as many, "
                             "at least one, positions increasing")
        self._constant = float(self.v[0]) if self.v.size == 1 else None

    def __call__(self, t, s):
        if self._constant is not None:
            return self._constant       # numpy's interp costs some 15 us a call
        return float(np.interp(s, self.s, self.v))


@dataclass
class ExternalLoads:
    """Drive and torques, evaluated in the force function.

    Attributes
    ----------
    speed_reference : SpeedTable, callable or None
        ``v_ref(t, s) -> m/s``; None: coasting (no drive force).
    drive_gain : float, 1/s
        Proportional gain of the speed holding: force ``-gain * m_total * (v - v_ref)`` on the carbodies.
    torques : list of (body index, callable)
        Torque about the axle of a wheelset (N m, positive driving forward) as ``T(t, s)``; its reaction acts on
        ``reaction_body``.
    traction : vtsim.traction.loop.DriveControl or None
        Torques under wheel-slip/slide control: applied as held over each step (``traction.torque``), the controller
        stepped once per accepted step in the post-step function of :meth:`VehicleModel.run`.
    """

    speed_reference: object = None
    drive_gain: float = 2.0
    drive_bodies: list = field(default_factory=list)
    total_mass: float = 0.0
    torques: list = field(default_factory=list)
    traction: object = None


class VehicleModel:
    """A vehicle on track in Exudyn.

    Parameters
    ----------
    topology : vtsim.vehicle.topology.VehicleTopology
    statics : vtsim.vehicle.statics.StaticSolution
    element : WheelRailElement
    initial_positions : ndarray, shape (B, 3), m
        Global initial positions of the body centres.
    initial_velocity : ndarray, shape (B, 3), m/s
    initial_omega : ndarray, shape (B, 3), rad/s
    loads : ExternalLoads
    nonlinear : NonlinearConnections or None
    recorder : Recorder or None
    origin : array of 3 float, m
        Global position of the vehicle-frame origin at the start (connection points are given in the vehicle frame).
    """

    def __init__(self, topology, statics, element: WheelRailElement, initial_positions, initial_velocity,
                 initial_omega, loads: ExternalLoads, nonlinear=None, recorder=None, origin=(0.0, 0.0, 0.0),
                 track=None):
        self.topology = topology
        self.track = track
        self.origin = np.asarray(origin, dtype=float)
        self.element = element
        self.loads = loads
        self._drive_index = np.asarray(loads.drive_bodies, dtype=int)
        self.nonlinear = nonlinear
        self.recorder = recorder
        self.n_bodies = len(topology.bodies)
        self.reference_positions = np.asarray(initial_positions, dtype=float)
        self.sc = exu.SystemContainer()
        self.mbs = self.sc.AddSystem()
        mbs = self.mbs
        self.nodes = []
        self.objects = []
        # The bodies that spin about their axle need a rotation parameterisation without a singularity at any
        # angle: Exudyn's Lie-group rotation vector. The others turn by far less than a quarter turn about their
        # lateral axis and take Tait-Bryan angles x-y-z, whose rates and increments Exudyn's implicit solvers add
        # up plainly. The Lie-group update composes rotation vectors by a formula that takes the angle from the
        # cosine of its half (Exudyn 1.13), which rounds a rotation below about 2e-8 rad to zero and resolves one
        # of 1e-6 rad only to about 2e-10 rad: a carbody, bogie or axle bridge, nearly unrotated on straight
        # track, then moved in steps, and Newton's iteration stalled on them (the tram's axle bridges stayed at
        # exactly zero roll while rolling at 4e-5 rad/s; the iteration contracted by 0.73 whatever the Jacobian).
        self.rotation_kinds = fast_element.rotation_kinds(topology.bodies)
        wheel_bodies = np.unique(np.asarray(element.wheels.body, dtype=int))
        if np.any(self.rotation_kinds[wheel_bodies] != fast_element.ROT_VECTOR):
            # the wheel-rail Jacobian maps rotation-vector coordinates (fast_element.jacobian_kernel)
            raise ValueError("wheels must sit on spinning bodies (kinds " + ", ".join(SPINNING_KINDS) + "); got "
                             + ", ".join(topology.bodies[i].name for i in wheel_bodies
                                         if self.rotation_kinds[i] != fast_element.ROT_VECTOR))
        for i, b in enumerate(topology.bodies):
            inertia = RigidBodyInertia(mass=b.mass, inertiaTensor=np.diag(b.inertia))
            node_type = (exu.NodeType.RotationRotationVector if self.rotation_kinds[i] == fast_element.ROT_VECTOR
                         else exu.NodeType.RotationRxyz)
            d = mbs.CreateRigidBody(inertia=inertia, referencePosition=list(self.reference_positions[i]),
                                    initialVelocity=list(initial_velocity[i]),
                                    initialAngularVelocity=list(initial_omega[i]),
                                    gravity=[0.0, 0.0, -GRAVITY], nodeType=node_type,
                                    returnDict=True, show=False)
            self.nodes.append(d["nodeNumber"])
            self.objects.append(d["bodyNumber"])
        ground = None
        #: (object, stiffness, damping, offset) of each Exudyn connector, for the energy: a RigidBodySpringDamper of
        #: the rotational components of a connection (its translational ones zero)
        self._connectors = []
        index = {b.name: i for i, b in enumerate(topology.bodies)}
        # the translational springs and dampers of all connections, in the force function (vtsim.engine.suspension)
        lin_items, lin_k, lin_d, lin_f, lin_global = [], [], [], [], []
        bearings = ([], [], [], [])    # bridge, wheel, roll/yaw stiffness and damping
        for n, c in enumerate(topology.connections):
            i1 = index[c.body1]
            k = np.asarray(c.stiffness, dtype=float)
            dmp = np.asarray(c.damping, dtype=float)
            if nonlinear is not None:
                k, dmp = nonlinear.linear_part(n, k, dmp)
            if np.any(k[:3] > 0.0) or np.any(dmp[:3] > 0.0):
                lin_items.append(n)
                lin_k.append(k[:3])
                lin_d.append(dmp[:3])
                lin_f.append(np.asarray(statics.connection_force[n][:3], dtype=float))
                lin_global.append(c.kind == "wheel_bearing")
            if c.kind == "wheel_bearing":
                # roll and yaw in the force function as well (vtsim.engine.suspension.WheelBearings)
                _check_wheel_bearing(c, k, dmp, statics.connection_force[n])
                for lst, v in zip(bearings, (index[c.body0], i1, k[3], dmp[3])):
                    lst.append(v)
                continue
            if not (np.any(k[3:] > 0.0) or np.any(dmp[3:] > 0.0)):
                continue  # no rotational part: nothing for Exudyn
            p = np.asarray(c.position, dtype=float) + self.origin
            local1 = p - self.reference_positions[i1]
            if topology.bodies[i1].kind in SPINNING_KINDS:
                # On a spinning body the attachment must sit on the spin axis (an axlebox is on the axle): any
                # other point would orbit the axle and shake the suspension at the spin frequency.
                local1 = np.array([0.0, local1[1], 0.0])
            if c.body0 is None:
                if ground is None:
                    ground = mbs.CreateGround()
                body0, local0 = ground, p
            else:
                i0 = index[c.body0]
                body0, local0 = self.objects[i0], p - self.reference_positions[i0]
            # Moment on body1 is -K (theta - offset), theta the Tait-Bryan angles of body1 relative to body0 (body0
            # axes = vehicle axes at t = 0, where theta = 0): offset = M_static / K, component by component, makes
            # the connection carry its static moment at the initial state.
            k_rot = np.concatenate([np.zeros(3), k[3:]])
            d_rot = np.concatenate([np.zeros(3), dmp[3:]])
            offset = np.concatenate([np.zeros(3), np.divide(statics.connection_force[n][3:], k[3:],
                                                            out=np.zeros(3), where=k[3:] > 0)])
            con = mbs.CreateRigidBodySpringDamper(itemNumbers=[body0, self.objects[i1]], localPosition0=list(local0),
                                                  localPosition1=list(local1), stiffness=np.diag(k_rot),
                                                  damping=np.diag(d_rot), offset=list(offset),
                                                  useIntrinsicFormulation=False, show=False)
            self._connectors.append((con, k_rot, d_rot, offset))
        #: the translational springs and dampers (vtsim.engine.suspension.LinearConnections)
        self.linear = LinearConnections(topology, lin_items, np.reshape(lin_k, (-1, 3)), np.reshape(lin_d, (-1, 3)),
                                        np.reshape(lin_f, (-1, 3)), np.array(lin_global, dtype=bool),
                                        self.reference_positions, self.origin)
        #: the roll and yaw of the independent wheels' bearings (vtsim.engine.suspension.WheelBearings)
        self.bearings = WheelBearings(*bearings)
        coupled_nodes = []
        if track is not None:
            coupled_nodes = self._add_track(track)
        self._n_track = track.n_coordinates if track is not None else 0
        self.rotors = None
        if loads.traction is not None and any(d is not None for d in loads.traction.wheelset_drivetrains):
            coupled_nodes = coupled_nodes + [self._add_rotors(loads.traction, initial_omega)]
        self._n_rotor = self.rotors.n if self.rotors is not None else 0
        #: coordinates of the vehicle object: the bodies' 6 each, the track's coordinates at the wheels, the motor
        #: rotors
        self._n_object = 6 * self.n_bodies + self._n_track + self._n_rotor
        self._ode2 = mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=self.nodes + coupled_nodes,
                                                          massMatrix=exu.MatrixContainer(),
                                                          forceUserFunction=self._force_function,
                                                          jacobianUserFunction=self._jacobian_function,
                                                          visualization=eii.VObjectGenericODE2(show=False)))
        mbs.Assemble()
        self._coordinate_index = np.concatenate([
            np.arange(mbs.GetNodeODE2Index(n), mbs.GetNodeODE2Index(n) + 6) for n in self.nodes])
        self.track_samples = []
        self._track_index = np.zeros(0, dtype=int)
        if track is not None:
            c0 = mbs.GetNodeODE2Index(self._track_node)
            self._track_index = np.arange(c0, c0 + track.n_coordinates)
        self._rotor_index = np.zeros(0, dtype=int)
        if self.rotors is not None:
            r0 = mbs.GetNodeODE2Index(self._rotor_node)
            self._rotor_index = np.arange(r0, r0 + self._n_rotor)
        #: Exudyn's ODE2 indices of the vehicle object's coordinates, in its order
        self._object_index = np.concatenate([self._coordinate_index, self._track_index, self._rotor_index])
        self.energy = None
        #: the inputs of the force function in one compiled call (vtsim.engine.force_function), or None where a load
        #: of the run needs the Python path; taken afresh when a load is changed (_one_call_key)
        self._one_call = force_function.one_call_inputs(self)
        self._one_call_key = self._loads_key()
        self._gf = np.zeros(6 * self.n_bodies + self._n_track)
        self.evaluations = 0
        self.jacobians = 0
        self._evaluated = None
        self.element_time = 0.0
        self.interrupted = False
        self.solver_used = {}

    # ------------------------------------------------------------------------------------------------ drives
    def _add_rotors(self, control, initial_omega):
        """The motor rotors of the driven wheelsets with a drivetrain: one generic node (a coordinate each) and an
        object with their inertia; the coupling torques come from the vehicle's force function
        (:mod:`vtsim.engine.drivetrain_coupling`). Returns the node for the vehicle object."""
        from vtsim.engine.drivetrain_coupling import RotorCoupling

        mbs = self.mbs
        rotors = RotorCoupling(control)
        rotors.offset = 6 * self.n_bodies + self._n_track
        omega0 = np.asarray(initial_omega, dtype=float)
        axis = np.array([0.0, 1.0, 0.0])  # the bodies start unrotated
        rate = np.array([(omega0[b] - (omega0[r] if r is not None else 0.0)) @ axis
                         for b, r in zip(rotors.bodies, rotors.reactions)])
        torque0, _ = control.split_torque()
        theta0, speed0 = rotors.initial_state(torque0[rotors.slots], rate)
        node = mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0] * rotors.n,
                                               initialCoordinates=list(theta0), initialCoordinates_t=list(speed0),
                                               numberOfODE2Coordinates=rotors.n))
        nothing = exu.MatrixContainer()
        nothing.SetWithSparseMatrixCSR(rotors.n, rotors.n, [[0, 0, 0.0]])
        mbs.AddObject(eii.ObjectGenericODE2(nodeNumbers=[node], massMatrix=exu.MatrixContainer(np.diag(rotors.inertia)),
                                            jacobianUserFunction=lambda *args: nothing,
                                            visualization=eii.VObjectGenericODE2(show=False)))
        self._rotor_node = node
        self.rotors = rotors
        return node

    # ------------------------------------------------------------------------------------------------ track
    def _add_track(self, track):
        """The flexible track: one generic node with the rail's v, w and phi at each wheel (the track's coordinates
        in the vehicle's solver, massless: their equations are the track's loads over the step,
        :class:`vtsim.engine.track_coupling.TrackCoupling`), part of the vehicle's object. The track's own
        dynamics are integrated beside Exudyn's step by the coupling. Returns the node for the vehicle object."""
        X, X_t = track.wheel_motion(track.structure.start + track.x0, velocities=True)
        track.X = X
        node = self.mbs.AddNode(eii.NodeGenericODE2(referenceCoordinates=[0.0] * len(X), initialCoordinates=list(X),
                                                    initialCoordinates_t=list(X_t),
                                                    numberOfODE2Coordinates=len(X)))
        self._track_node = node
        self.element.rail_motion = track
        return [node]

    # ------------------------------------------------------------------------------------------------ state
    def state_from_coordinates(self, q, q_t):
        """Body positions, rotations, velocities and global angular velocities from Exudyn's ODE2 coordinates.

        A spinning body's node holds its rotation vector and body-frame angular velocity; another body's its
        Tait-Bryan angles x-y-z and their rates (:func:`vtsim.engine.fast_element.state_kernel`).
        """
        return fast_element.state_kernel(np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(q_t, dtype=float),
                                         self.reference_positions, self.rotation_kinds)

    @property
    def suspension(self):
        """The suspension's parts the force function evaluates in one compiled call: the translational springs and
        dampers and the nonlinear parts (:func:`vtsim.engine.suspension.merged`), or None without any."""
        key = (id(self.linear), id(self.nonlinear))
        if getattr(self, "_suspension_key", None) != key:
            self._suspension, self._suspension_key = merged(self.linear, self.nonlinear), key
        return self._suspension

    def _loads_key(self):
        """What the one-call force function's inputs are taken from (a change makes them be taken again)."""
        loads, el = self.loads, self.element
        return (id(loads.speed_reference), loads.drive_gain, loads.total_mass, len(loads.torques),
                id(loads.traction), id(self.linear), id(self.nonlinear), id(self.bearings), id(el.irregularity),
                id(el.rail_motion), id(self.rotors))

    def generalized_forces(self, t, q, q_t, distributions=False):
        """Generalised forces of the GenericODE2 object: global force and, per node, the body-frame torque
        (rotation vector) or its projection on the Tait-Bryan angles (compiled kernels of
        :mod:`vtsim.engine.fast_element`)."""
        # the state of this evaluation: a sample at the same state reads the element's results instead of
        # evaluating again (an implicit step ends with an evaluation at its converged state)
        self._evaluated = (t, np.array(q, dtype=float), np.array(q_t, dtype=float))
        key = self._loads_key()
        if key != self._one_call_key:        # a load changed since the inputs were taken
            self._one_call, self._one_call_key = force_function.one_call_inputs(self), key
        if self._one_call is not None and self.energy is None and not distributions:
            # every load has a compiled form: one compiled call (the same kernels as below, vtsim.engine.force_function)
            t0 = _time.perf_counter()
            if self.track is None:
                done = force_function.vehicle_forces(self, self._evaluated[1], self._evaluated[2], self._gf)
            else:
                done = self.track.vehicle_forces(t, self._evaluated[1], self._evaluated[2], self.element.fast,
                                                 self.reference_positions, self.rotation_kinds, self._one_call[:4],
                                                 self._one_call[12:], self._gf)
            self.element_time += _time.perf_counter() - t0
            if done:
                return self._gf.copy()
        nv, nt = 6 * self.n_bodies, self._n_track
        q_all, qt_all = self._evaluated[1], self._evaluated[2]
        if self.track is not None:
            self.track.set_state(t, q_all[nv:nv + nt])
        if self.rotors is not None:
            self._rotor_state = (q_all[nv + nt:], qt_all[nv + nt:])
        q, q_t = q_all[:nv], qt_all[:nv]
        position, rotation, velocity, omega = fast_element.state_kernel(q, q_t, self.reference_positions,
                                                                         self.rotation_kinds)
        force, moment = self._body_loads(t, position, rotation, velocity, omega, distributions)
        out = fast_element.generalized_forces_kernel(force, moment, rotation, q, self.rotation_kinds)
        if self.track is not None:
            out = np.concatenate([out, self.track.rail_loads(self.element.last)])
        if self.rotors is not None:
            out = np.concatenate([out, self._rotor_forces])
        return out

    def _body_loads(self, t, position, rotation, velocity, omega, distributions):
        """Contact, nonlinear suspension, drive and torque loads on the bodies (global force and moment)."""
        t0 = _time.perf_counter()
        force, moment = self.element.evaluate(position, rotation, velocity, omega, t, distributions=distributions)
        self.element_time += _time.perf_counter() - t0
        meter = self.energy
        if meter is not None:
            meter.keep("contact", force, moment)
        if meter is None:
            if self.suspension is not None:  # linear and nonlinear parts in one call, as the one-call path does
                f2, m2 = self.suspension.evaluate(position, rotation, velocity, omega)
                force += f2
                moment += m2
            self.bearings.add_moments(rotation, omega, moment)
        else:  # the energy keeps the nonlinear parts' power apart (the linear ones have their energy terms)
            if self.linear.count:
                f2, m2 = self.linear.evaluate(position, rotation, velocity, omega)
                force += f2
                moment += m2
            if self.nonlinear is not None:
                f2, m2 = self.nonlinear.evaluate(position, rotation, velocity, omega)
                force += f2
                moment += m2
                meter.keep("nonlinear", f2, m2)
            self.bearings.add_moments(rotation, omega, moment)
        if meter is not None:
            before = force.copy()
        self._apply_loads(t, position, rotation, velocity, omega, force, moment)
        if meter is not None:
            meter.keep("speed_holding", force - before, None)
        return force, moment

    def _apply_loads(self, t, position, rotation, velocity, omega, force, moment):
        loads = self.loads
        if loads.speed_reference is None and not loads.torques and loads.traction is None:
            return
        # This runs at every evaluation: the mean track position and tangent of the wheels, and the drive force, in
        # two compiled calls on the element's raw output (numpy's small-array calls here cost about a quarter of
        # an element evaluation)
        s_ref, tangent = self.track_reference()
        if loads.speed_reference is not None and loads.drive_bodies:
            v_ref = float(loads.speed_reference(t, s_ref))
            fast_element.drive_kernel(force, velocity, self._drive_index, tangent,
                                    loads.drive_gain * loads.total_mass, v_ref)
        for body, reaction, torque in loads.torques:
            value = float(torque(t, s_ref))
            axis = rotation[body][:, 1]
            moment[body] += value * axis
            if reaction is not None:
                moment[reaction] -= value * axis
        control = loads.traction
        if control is not None:
            if control._t is None:
                control.start(t, s_ref)
            through, brake = control.split_torque()
            direct = through.copy()     # a wheelset without a drivetrain takes the drive's torque directly
            rotors = self.rotors
            if rotors is not None:
                direct[rotors.slots] = 0.0
            for body, reaction, value in zip(control.bodies, control.reactions, direct + brake):
                axis = rotation[body][:, 1]
                moment[body] += value * axis
                if reaction is not None:
                    moment[reaction] -= value * axis
            state = {"motor_torque": np.zeros_like(direct), "coupling_torque": direct, "twist": np.zeros_like(direct),
                     "rotor_speed": np.zeros_like(direct), "brake_torque": brake}
            if rotors is not None:
                theta_m, omega_m = self._rotor_state
                self._rotor_forces = rotors.loads(theta_m, omega_m, rotation, omega, through[rotors.slots], moment)
                for name in ("motor_torque", "coupling_torque", "twist", "rotor_speed"):
                    state[name][rotors.slots] = rotors.last[name]
            control.drive_state = state

    def connector_motion(self, obj):
        """Displacement and rotation, velocity and angular velocity of an Exudyn connector of the suspension, as its
        stiffness and damping act: 6 components each, in its body0 axes."""
        out, var = self.mbs.GetObjectOutput, exu.OutputVariableType
        return (np.concatenate([out(obj, var.DisplacementLocal), out(obj, var.Rotation)]),
                np.concatenate([out(obj, var.VelocityLocal), out(obj, var.AngularVelocityLocal)]))

    def track_reference(self):
        """Mean track position (m) and unit tangent of the wheels at the element's last evaluation."""
        last = self.element.last
        return fast_element.track_reference_kernel(last._out, last._layout[1], last._layout[2], last._fast.n_wheels)

    def _step_traction(self, t):
        """Step the wheel-slip/slide controllers once at the end of an accepted step (their torque is held over
        the next step); creep speeds from the end-of-step body velocities along the wheels' mean track tangent."""
        if self.element.last is None:
            return
        s_ref, tangent = self.track_reference()
        _, q_t = self.current_state()
        self.loads.traction.step(t, q_t, tangent, s_ref)

    def force_jacobian(self, t, q, q_t, f_q=1.0, f_v=1.0):
        """Jacobian of the left-hand side of the GenericODE2 object, ``-(f_q dQ/dq + f_v dQ/dq_t)`` (6 B, 6 B).

        ``Q`` are the generalised forces of :meth:`generalized_forces`; the wheel–rail part is that of
        :func:`vtsim.engine.fast_element.jacobian_kernel` (normal contact stiffness and damping, linear creep
        damping and the creep stiffness of the rolling wheels, from one compiled evaluation of the element at this
        state). The suspension's translational springs and dampers and its nonlinear parts add their stiffness and
        damping (:meth:`vtsim.engine.nonlinear.NonlinearConnections.jacobian`; its rotational components are Exudyn
        connectors with their own Jacobians); the
        speed-holding drive is left out of it (soft against the contact).
        """
        q = np.array(q, dtype=float)  # a copy: the track keeps its part
        q_t = np.array(q_t, dtype=float)
        nv, nt = 6 * self.n_bodies, self._n_track
        if self.track is not None:
            self.track.set_state(t, q[nv:nv + nt])
        q, q_t = q[:nv], q_t[:nv]
        position, rotation, velocity, omega = fast_element.state_kernel(q, q_t, self.reference_positions,
                                                                         self.rotation_kinds)
        el = self.element
        el.evaluate(position, rotation, velocity, omega, t)
        self._evaluated = None
        jac = np.zeros((6 * self.n_bodies, 6 * self.n_bodies))
        fast = el.fast
        jac = fast_element.jacobian_kernel(el.last._out, position, rotation, omega, fast.cf, fast.ci,
                                           float(f_q), float(f_v), jac)
        for parts in (self.linear, self.nonlinear):
            if parts is not None and parts.count:
                parts.jacobian(position, rotation, velocity, omega, q, f_q, f_v, jac)
        self.bearings.jacobian(rotation, q, self.rotation_kinds, f_q, f_v, jac)
        extra = None
        if self.rotors is not None:
            extra = self.rotors.jacobian_triplets(q, float(f_q), float(f_v), fast_element.increment_map,
                                                  self.rotation_kinds)
        if self.track is not None:
            return self._track_jacobian(jac, position, rotation, velocity, omega, q, f_q, f_v, extra)
        if extra is not None:
            full = np.zeros((self._n_object, self._n_object))
            full[:nv, :nv] = jac
            np.add.at(full, (extra[0], extra[1]), extra[2])
            return full
        return jac

    #: Perturbations of the rail offsets for the flexible track's coupling Jacobian (m, rad, m/s): small against
    #: the contact's penetration (~0.1 mm) and creep velocities (~1 cm/s), large against round-off.
    TRACK_PERTURBATION = {"displacement": 1e-7, "roll": 1e-6, "velocity": 1e-5}

    def _track_jacobian(self, jac, position, rotation, velocity, omega, q, f_q, f_v, extra=None):
        """Jacobian of the vehicle object with a flexible track: the vehicle's block, the blocks that couple each
        wheel to its track coordinates (:meth:`TrackCoupling.jacobian_blocks`, from one-sided differences of the
        element on the rail offsets, all wheels at once: a wheel's contact loads depend on its own rail only,
        5 evaluations) and the track's stiffness over the step on its coordinates, ``f_q S^-1``."""
        from vtsim.engine import fast_element as fe
        from vtsim.engine.track_coupling import wheel_loads

        el = self.element
        tr = self.track
        last = el.last
        s_guess = el._s_guess
        nw = el.n_wheels
        stiffness = tr.condensed_stiffness()
        rate = tr.step_rate()
        if rate is not None and abs(f_v / f_q - rate) > 1e-6 * rate:
            # the track's coordinates take their rates from the track's own method: it must be the solver's
            raise RuntimeError(f"flexible track: Exudyn's Jacobian factors f_v / f_q = {f_v / f_q:.6g} 1/s differ "
                               f"from the track integrator's gamma / (h beta) = {rate:.6g} 1/s")
        f0, m0 = wheel_loads(last, position)
        rows = (fe.IRR_DY, fe.IRR_DZ, fe.IRR_ROLL, fe.IRR_VY, fe.IRR_VZ)
        p = self.TRACK_PERTURBATION
        steps = (p["displacement"], p["displacement"], p["roll"], p["velocity"], p["velocity"])
        sens_f = np.empty((nw, 3, 5))
        sens_m = np.empty((nw, 3, 5))
        deltas = []
        for row, h in zip(rows, steps):
            delta = np.zeros((fe.N_IRR, nw))
            delta[row] = h
            deltas.append(delta)
        el._s_guess = s_guess
        for j, (perturbed, h) in enumerate(zip(el.fast.evaluate_perturbed(position, rotation, velocity, omega,
                                                                          deltas), steps)):
            f1, m1 = wheel_loads(perturbed, position)
            sens_f[:, :, j] = (f1 - f0) / h
            sens_m[:, :, j] = (m1 - m0) / h
        el.last = last
        el._s_guess = s_guess
        Jwr, Jrw, Jrr = tr.jacobian_blocks(last, position, rotation, sens_f, sens_m, f_q, f_v)
        nv = 6 * self.n_bodies
        full = np.zeros((self._n_object, self._n_object))
        full[:nv, :nv] = jac
        body = np.asarray(el.wheels.body, dtype=int)
        wr = 6 * body[:, None] + np.arange(6)[None, :]            # (W, 6) wheel body coordinates
        lr = nv + 3 * np.arange(nw)[:, None] + np.arange(3)[None, :]  # (W, 3) the wheel's track coordinates
        np.add.at(full, (wr[:, :, None], lr[:, None, :]), Jwr)
        np.add.at(full, (lr[:, :, None], wr[:, None, :]), Jrw)
        np.add.at(full, (lr[:, :, None], lr[:, None, :]), Jrr)
        if stiffness is not None:
            full[nv:nv + 3 * nw, nv:nv + 3 * nw] += f_q * stiffness
        if extra is not None:  # the motor rotors' couplings
            np.add.at(full, (extra[0], extra[1]), extra[2])
        return full

    def _jacobian_function(self, mbs, t, item_number, q, q_t, f_q, f_v):
        self.jacobians += 1
        try:
            return self.force_jacobian(t, q, q_t, f_q, f_v)
        except KeyboardInterrupt:
            self.interrupted = True
            n = self._n_object
            return np.zeros((n, n))
        except Exception as exc:  # an exception inside Exudyn's callback would lose its message
            self.callback_error = exc
            raise

    def _force_function(self, mbs, t, item_number, q, q_t):
        self.evaluations += 1
        try:
            return self.generalized_forces(t, q, q_t)
        except RunStopped:
            raise
        except KeyboardInterrupt:
            # Ctrl-C arrives in whichever Python callback runs. Raising it through Exudyn would end in a "solver
            # failed" report; instead this step gets no forces and the post-step function stops the solver before
            # the step is recorded.
            self.interrupted = True
            return np.zeros(self._n_object)
        except Exception as exc:  # an exception inside Exudyn's callback would lose its message
            self.callback_error = exc
            raise

    def _coordinates(self):
        """All of Exudyn's ODE2 coordinates and velocities at the current state."""
        sd = self.mbs.systemData
        q = np.asarray(sd.GetODE2Coordinates(configuration=exu.ConfigurationType.Current))
        q_t = np.asarray(sd.GetODE2Coordinates_t(configuration=exu.ConfigurationType.Current))
        return q, q_t

    def _object_state(self):
        """Coordinates and velocities of the vehicle's GenericODE2 object (bodies, track coordinates, rotors)."""
        q, q_t = self._coordinates()
        return q[self._object_index], q_t[self._object_index]

    def current_state(self):
        """Positions, rotations, velocities and angular velocities at the current (end of step) state."""
        q = self.mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Current)
        q_t = self.mbs.systemData.GetODE2Coordinates_t(configuration=exu.ConfigurationType.Current)
        q = np.asarray(q)[self._coordinate_index]
        q_t = np.asarray(q_t)[self._coordinate_index]
        return q, q_t

    def non_finite_bodies(self, q, q_t) -> list:
        """Names of the bodies whose coordinates or velocities are not finite."""
        if all_finite(np.asarray(q, dtype=float).ravel(), np.asarray(q_t, dtype=float).ravel()):
            return []  # the usual case, in one compiled pass
        ok = np.isfinite(np.asarray(q).reshape(self.n_bodies, 6)).all(axis=1) & \
            np.isfinite(np.asarray(q_t).reshape(self.n_bodies, 6)).all(axis=1)
        return [self.topology.bodies[i].name for i in np.flatnonzero(~ok)]

    def _suspect_bodies(self) -> str:
        """Which bodies a solver failure involves: those with a non-finite state, else the fastest-moving one."""
        try:
            q, q_t = self.current_state()
        except Exception:  # the state itself may be unreadable after a failure
            return "state unreadable"
        bad = self.non_finite_bodies(q, q_t)
        if bad:
            return "non-finite state in " + ", ".join(bad)
        rates = np.abs(np.asarray(q_t).reshape(self.n_bodies, 6)[:, 3:]).max(axis=1)
        return f"fastest rotating body {self.topology.bodies[int(np.argmax(rates))].name}"

    def _evaluate_at_current(self, t, q=None, q_t=None):
        """Evaluate the forces at Exudyn's current state unless the last evaluation was at it (an implicit step
        ends with an evaluation at its converged state); ``q``, ``q_t``: the bodies' part, when already read."""
        last = self._evaluated
        if self.track is None and self.rotors is None and q is not None:
            q_all, q_t_all = q, q_t
        else:
            full, full_t = self._coordinates()
            q_all, q_t_all = full[self._object_index], full_t[self._object_index]
        same_time = self.track is None or last is None or last[0] == t   # the track's step needs the time too
        if last is None or not (same_time and last[1].tobytes() == np.asarray(q_all, dtype=float).tobytes()
                                and last[2].tobytes() == np.asarray(q_t_all, dtype=float).tobytes()):
            self.generalized_forces(t, q_all, q_t_all)

    # ------------------------------------------------------------------------------------------------ run
    def run(self, end_time: float, settings: SolverSettings, progress=None):
        """Integrate to ``end_time``; returns ``(status, message)``.

        ``status`` is one of :data:`STATUSES`: ``"completed"``; ``"derailed"`` or ``"lost_contact"`` (a failure
        limit of :class:`FailureLimits` with a finite, plausible state); ``"diverged"`` (a non-finite or exploding
        state, or a solver failure); ``"interrupted"`` (Ctrl-C). The message says when (t, s), where (which wheel or
        body) and why. The recorder keeps every sample taken until then.
        """
        mbs = self.mbs
        sim = exu.SimulationSettings()
        ti = sim.timeIntegration
        n_steps = max(1, int(round(end_time / settings.step)))
        ti.numberOfSteps = n_steps
        ti.endTime = n_steps * settings.step
        ti.verboseMode = 0
        sim.solution.file.write = False
        sim.solution.sensors.writePeriod = 1e9
        ti.explicit.computeEndOfStepAccelerations = False
        method = settings.method
        solver_type = exudyn_solver_type(method)
        if method in ("dopri5", "ode23"):
            ti.automaticStepSize = True
            ti.minimumStepSize = 1e-8
            ti.absoluteTolerance = settings.atol
            ti.relativeTolerance = settings.rtol
        else:
            ti.automaticStepSize = False
        if method in IMPLICIT_METHODS:
            ti.newton.useModifiedNewton = True
            ti.computeLoadsJacobian = 0
            # The Newton iteration stops when the residual has dropped by this factor from its value at the
            # predictor. On tangent track one iteration does it (two evaluations per step); in the curve, with
            # flange contact, two or three. Measured on the main job against RK44 at 1e-4 s (worst deviation in
            # the circle, share of each signal's range): 1e-2 gives 0.58 % at 3.3 evaluations per step, 2.5e-2
            # 1.6 % at 2.7, 5e-2 3.7 % at 2.2.
            ti.newton.relativeTolerance = settings.newton_tolerance
            ti.generalizedAlpha.spectralRadius = settings.spectral_radius
        recorder = self.recorder
        state = {"next_output": 0.0, "status": "completed", "message": ""}
        # A sample is due at the first step that reaches n * output_step. Exudyn's t is a sum of steps and drifts by
        # round-off; with a fixed step, half a step of tolerance keeps the samples on the output grid.
        tolerance = 1e-12 if ti.automaticStepSize else 0.5 * settings.step

        self.solver_used = {}

        track = self.track
        if self._n_object > SPARSE_SOLVER_COORDINATES:
            sim.linearSolver.solverType = exu.LinearSolverType.EigenSparse
        if track is not None:
            # the track runs the solver's own method beside it; its coordinates in the vehicle's solver are
            # massless, so Exudyn cannot solve for initial accelerations: the vehicle starts in equilibrium
            # (zero), the track from its own
            if method != "generalized_alpha":
                raise ValueError(f"flexible track: the solver must be generalised-alpha (the track's massless "
                                 f"coordinates need its damping), not {method}")
            track.configure(settings.step, settings.spectral_radius, start_time=float(ti.startTime))
            ti.generalizedAlpha.computeInitialAccelerations = False

        traction = self.loads.traction

        def post_step(mbs_, t):
            try:
                if traction is not None:
                    self._step_traction(t)
                if track is not None and t > track.time:
                    # the track takes the converged step's loads (from an evaluation at the converged state)
                    self._evaluate_at_current(t)
                    track.commit(t)
                    if track.shift_due(float(np.max(self.element._s_guess))):
                        track.shift()
                return sample(t)
            except KeyboardInterrupt:
                self.interrupted = True
                return False

        def where():
            s = recorder.last_s if recorder is not None else float("nan")
            t = recorder.last_time if recorder is not None else 0.0
            return t, s

        def sample(t):
            if self.interrupted:
                return False
            if not self.solver_used:
                # What Exudyn actually runs with (SolveDynamic sets these for the run and restores them after).
                ga = ti.generalizedAlpha
                self.solver_used = {"solver_type": str(ti.solverType), "use_newmark": bool(ga.useNewmark),
                                    "use_index2_constraints": bool(ga.useIndex2Constraints),
                                    "spectral_radius": float(ga.spectralRadius), "step": float(settings.step)}
            if t + tolerance < state["next_output"]:
                return True
            state["next_output"] = (np.floor((t + tolerance) / settings.output_step) + 1) * settings.output_step
            q, q_t = self.current_state()
            bad = self.non_finite_bodies(q, q_t)
            if bad:
                _, s = where()
                state["status"] = "diverged"
                state["message"] = (f"numerical divergence at t = {t:.4f} s (last sample at s = {s:.2f} m): the "
                                    f"state of {', '.join(bad)} is not finite (a smaller time step or an implicit "
                                    "solver may run)")
                return False
            # the element's outputs at the end-of-step state (the recorder solves the patch distributions it
            # keeps); an implicit step ends with an evaluation at its converged state, which is read as it is
            self._evaluate_at_current(t, q, q_t)
            if track is not None:
                self.track_samples.append(track.channels())
            if self.energy is not None:
                self.energy.sample(self, t, q, q_t)
            if recorder is not None:
                if traction is not None:
                    traction.record()
                failure = recorder.record(t, self, q)
                if failure:
                    state["status"], state["message"] = failure.kind, failure.message
                    return False
            if progress is not None:
                progress.update(t)
            return True

        self.solver_used = {}
        mbs.SetPostStepUserFunction(post_step)
        self.callback_error = None
        self.interrupted = False
        start = _time.perf_counter()
        # Exudyn warns at the end of a run ("... memory allocations, which seem to occur in every time step ...
        # solver may be slow") once it has allocated more vectors than Newton steps (explicit solvers: stages) and
        # more than exudyn.solver.solverCheckMemoryAllocationsThreshold (100 000) in all; the main job does after
        # about 13 s. Those are the two vectors of each evaluation's Python call (8 046 for 4 014 evaluations of
        # the main job, counted by exudyn.special.InfoStat), a heap allocation of the coordinates' size each against
        # some 300 us for the evaluation: how a user function returns its forces, nothing about the model. For the
        # run the threshold allows EVALUATIONS_PER_STEP_ALLOWED evaluations a step, so that allocations beyond
        # these are still reported, and Exudyn's other warnings stay on.
        allocations = exu_solver.solverCheckMemoryAllocationsThreshold
        exu_solver.solverCheckMemoryAllocationsThreshold = max(allocations, 2 * EVALUATIONS_PER_STEP_ALLOWED * n_steps)
        try:
            mbs.SolveDynamic(sim, solverType=solver_type)
        except KeyboardInterrupt:
            self.interrupted = True
        except Exception as exc:  # Exudyn wraps errors from user functions into RuntimeError
            cause = self.callback_error or exc
            if state["status"] == "completed" and not self.interrupted:
                t, s = where()
                state["status"] = "diverged"
                state["message"] = (f"numerical divergence: the solver failed after t = {t:.4f} s, s = {s:.2f} m "
                                    f"({self._suspect_bodies()}): {cause}")
        finally:
            exu_solver.solverCheckMemoryAllocationsThreshold = allocations
        if self.interrupted and state["status"] in ("completed", "diverged"):
            t, s = where()
            state["status"] = "interrupted"
            state["message"] = f"interrupted (Ctrl-C) after t = {t:.4f} s, s = {s:.2f} m"
        self.wall_time = _time.perf_counter() - start
        if progress is not None:
            progress.close()
        return state["status"], state["message"]
