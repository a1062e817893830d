"""Put a vehicle on the track: static equilibrium, initial state, wheel–rail element, Exudyn model, recorder.

:func:`assemble` is the one place where the pieces meet; :func:`vtsim.simulation.run_scenario` calls it with what
a scenario names, and the engine's reference tests call it with their own closed-form pieces.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vtsim.engine.model import ExternalLoads, FailureLimits, SolverSettings, SpeedTable, VehicleModel
from vtsim.engine.nonlinear import NonlinearConnections
from vtsim.engine.recorder import PatchOutput, Recorder
from vtsim.engine.fast_element import IRR_DZ, N_IRR
from vtsim.engine.wheel_rail import DEFAULT_NORMAL_DAMPING, MIN_CURVATURE, WheelLayout, WheelRailElement
from vtsim.vehicle.build import start_position
from vtsim.vehicle.statics import solve_statics
from vtsim.vehicle.topology import SPINNING_KINDS


@dataclass
class Assembly:
    """Everything :func:`assemble` built."""

    model: VehicleModel
    element: WheelRailElement
    recorder: Recorder
    statics: object
    initial_dz: np.ndarray
    start_s: float
    slot_labels: list


def _contact_normal_force(contact_model, penetration, cp_scalar):
    """Normal force of the contact model at the given penetrations (for the initial vertical equilibrium)."""
    from vtsim.contact.inputs import ContactInput

    n = penetration.shape[0]
    inp = ContactInput(penetration=penetration, curvature_x=cp_scalar["curvature_x"],
                       curvature_y=cp_scalar["curvature_y"], creepage_x=np.zeros(n), creepage_y=np.zeros(n),
                       spin=np.zeros(n), speed=np.ones(n), rail_y=cp_scalar["rail_y"], track_s=np.zeros(n),
                       **cp_scalar.get("strips", {}))
    return contact_model.solve(inp).normal_force


def initial_wheel_heights(table, contact_model, wheel_load, n_iter: int = 40):
    """Vertical offset ``dz`` of each wheel (centred, no roll or yaw) at which its contacts carry ``wheel_load``.

    The vertical component of the normal forces of all the wheel's contact slots must equal its static load;
    solved by the secant method on ``dz`` (the gap is linear in it).

    Parameters
    ----------
    table : contact geometry with ``contact_points``
    contact_model : vtsim.contact.ContactModel
    wheel_load : ndarray, N

    Returns
    -------
    dz : ndarray, m
    """
    q = np.asarray(wheel_load, dtype=float)
    n = q.shape[0]
    zeros = np.zeros(n)
    need_strips = bool(getattr(getattr(contact_model, "normal_kernel", None), "strips", False))

    def vertical(dz):
        cp = table.contact_points(zeros, dz, zeros, zeros, strips=need_strips)
        k = cp.gap.shape[1]
        pen = np.where(cp.active, -cp.gap, 0.0).reshape(-1)
        scalars = dict(curvature_x=np.maximum(cp.curvature_x.reshape(-1), MIN_CURVATURE),
                       curvature_y=np.maximum(cp.curvature_y.reshape(-1), MIN_CURVATURE),
                       rail_y=cp.y_rail.reshape(-1))
        if need_strips:
            ny = cp.strip_y.shape[-1]
            scalars["strips"] = dict(strip_y=cp.strip_y.reshape(-1, ny), strip_gap=cp.strip_gap.reshape(-1, ny),
                                     strip_x0=cp.strip_x0.reshape(-1, ny),
                                     strip_radius=cp.strip_radius.reshape(-1, ny), yaw=np.zeros(n * k))
        fn = _contact_normal_force(contact_model, np.maximum(pen, 0.0), scalars).reshape(n, k)
        return np.sum(fn * cp.normal[:, :, 2], axis=1)

    # Bracket: start from the undeformed touching height and push down until the load is reached.
    cp0 = table.contact_points(zeros, zeros, zeros, zeros, strips=False)
    z_hi = -np.min(np.where(cp0.active, cp0.gap, np.inf), axis=1)  # the closest slot just touches
    z_touch = z_hi.copy()
    z_lo = z_hi - 2e-4
    f_lo = vertical(z_lo) - q
    f_hi = vertical(z_hi) - q
    for _ in range(n_iter):
        denom = np.where(np.abs(f_lo - f_hi) > 1e-9, f_lo - f_hi, 1e-9)
        z_new = z_lo - f_lo * (z_lo - z_hi) / denom
        z_new = np.clip(z_new, z_touch - 5e-3, z_touch)
        f_new = vertical(z_new) - q
        z_hi, f_hi = z_lo, f_lo
        z_lo, f_lo = z_new, f_new
        if np.max(np.abs(f_new) / q) < 1e-9:
            break
    return z_lo


def assemble(topology, layout, table, contact_model, speed: float, *, irregularity=None, start_s=None,
             nominal_half_spacing=None, speed_reference="hold", torques=(), solver: SolverSettings | None = None,
             duration: float = 1.0, limits: FailureLimits | None = None,
             normal_damping: float = DEFAULT_NORMAL_DAMPING, disturbance=(0.0, 0.0, 0.0),
             patches=None, track=None, window: TrackWindow | None = None, traction=None,
             energy: bool = False) -> Assembly:
    """Build the Exudyn model of ``topology`` running on ``layout``.

    Parameters
    ----------
    topology : vtsim.vehicle.topology.VehicleTopology
    layout : vtsim.track.Layout
        Must start with a tangent long enough to hold the vehicle at ``start_s`` (the car starts on straight
        level track, in static equilibrium).
    table : contact geometry (:class:`vtsim.geometry.ContactTable`) for the vehicle's wheel–rail pair
    contact_model : vtsim.contact.ContactModel
    speed : float, m/s
        Initial speed.
    irregularity : object, optional
        Rail offsets along the track (see :class:`~vtsim.engine.wheel_rail.WheelRailElement`).
    start_s : float, m, optional
        Track position of the vehicle reference point at t = 0 (default: the leading wheelset 1 m after s = 0
        plus the vehicle length behind it, i.e. the rear wheelset at s >= 1 m).
    nominal_half_spacing : float, m, optional
        Lateral position of the taping lines of a centred wheelset (default: from the topology's wheels).
    speed_reference : "hold", None, SpeedTable or callable
        ``"hold"``: hold the initial speed; None: coast freely; a :class:`~vtsim.engine.model.SpeedTable` or a
        callable ``v(t, s)``: a speed profile (a table runs inside the compiled force function, another callable in
        Python).
    torques : sequence of (wheelset index, callable T(t, s))
        Traction (positive) or braking torques on wheelsets (0-based); the reaction acts on the bogie.
    traction : vtsim.traction.loop.DriveControl, optional
        Torques under wheel-slip/slide control on its ``wheelsets`` (0-based), reaction on the bogie; bound here
        to the wheelset bodies and their nominal rolling radii. Its drives with a drivetrain get motor rotor DOFs
        (:mod:`vtsim.engine.drivetrain_coupling`), started with the coupling carrying the torque of the first step.
    energy : bool
        Record the energy and power channels (:mod:`vtsim.engine.energy`).
    solver : SolverSettings
    duration : float, s
        Used to size the recorder.
    limits : FailureLimits
    normal_damping : float, N s/m
    disturbance : array of 3 float, m/s
        Velocity added to every body at t = 0 in the track axes (x, y, z): a lateral kick for stability and
        hunting studies, a vertical one for a loss-of-contact check.
    patches : vtsim.engine.recorder.PatchOutput, optional
        Where the recorder stores patch distributions (default: every ``solver.patch_every``-th sample, all
        wheels).
    track : track parameter set, optional
        A flexible track (``structure.kind`` ``"ballasted"`` or ``"slab"``): the vehicle runs on a window of it
        (:class:`TrackWindow`, :class:`vtsim.engine.track_coupling.TrackCoupling`), starting in static equilibrium
        on the deflected rails. None or a rigid structure: rigid rails.
    window : TrackWindow, optional
        Size of the flexible track window.
    """
    topology.validate()
    solver = solver or SolverSettings()
    limits = limits or FailureLimits()
    names = [b.name for b in topology.bodies]
    index = {n: i for i, n in enumerate(names)}
    wheels = topology.wheels

    # Static equilibrium with the contact model's own secant stiffness at the nominal contact.
    def k_contact(q_load):
        from vtsim.contact.hertz import hertz_from_force

        cp = table.contact_points(np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1), strips=False)
        j = int(np.argmin(np.where(cp.active[0], cp.gap[0], np.inf)))
        h = hertz_from_force(np.array([q_load]), np.maximum(cp.curvature_x[0, j:j + 1], MIN_CURVATURE),
                             np.maximum(cp.curvature_y[0, j:j + 1], MIN_CURVATURE),
                             contact_model.material)
        return float(q_load / max(h.penetration[0], 1e-9))

    statics = solve_statics(topology, contact_stiffness=k_contact)
    q_static = statics.wheel_load

    # Initial heights: each wheel sinks into its rail until its contact carries the static load.
    dz = initial_wheel_heights(table, contact_model, q_static)
    xs = np.array([b.position[0] for b in topology.bodies])
    if start_s is None:
        start_s = start_position(topology)
    if nominal_half_spacing is None:
        nominal_half_spacing = float(np.max([abs(w.lateral_position) + abs(topology.bodies[index[w.body]].position[1])
                                             for w in wheels]))
    first = layout.sections[0]
    x_front = start_s + xs.max()
    if first.kind != "tangent" or first.length < x_front + 0.5:
        raise ValueError(f"layout: the first section must be a tangent at least {x_front + 0.5:.1f} m long so that "
                         f"the vehicle starts in equilibrium on straight track (it is a {first.kind} of "
                         f"{first.length:.1f} m); lengthen it")
    origin = np.array([start_s, 0.0, 0.0])
    positions = np.array([b.position for b in topology.bodies], dtype=float) + origin
    # Wheel-carrying bodies sit at their contact height; the rest of the vehicle sinks with the mean approach so
    # that the suspension stays at its nominal (preloaded) length.
    body_dz = np.zeros(len(names))
    carried = {}
    # The table's reference height (wheel just touching) differs slightly from the nominal radius.
    reference = float(getattr(table, "nominal_height", 0.0) or 0.0)
    for j, w in enumerate(wheels):
        lift = dz[j] + (reference - w.nominal_radius if reference else 0.0)
        carried.setdefault(index[w.body], []).append(lift)
    for b, values in carried.items():
        body_dz[b] = float(np.mean(values))
    others = [i for i in range(len(names)) if i not in carried]
    wheelset_like = [i for i, b in enumerate(topology.bodies) if b.kind in ("wheelset", "axle")]
    mean_dz = float(np.mean([v for values in carried.values() for v in values]))
    for i in others:
        body_dz[i] = mean_dz
    for i in wheelset_like:
        if i not in carried:  # an axle bridge of independent wheels follows its wheels
            body_dz[i] = mean_dz
    positions[:, 2] += body_dz

    velocity = np.zeros_like(positions)
    velocity[:, 0] = speed
    velocity += np.asarray(disturbance, dtype=float)
    omega = np.zeros_like(positions)
    cp0 = table.contact_points(np.zeros(1), dz[:1], np.zeros(1), np.zeros(1), strips=False)
    j0 = int(np.argmin(np.where(cp0.active[0], cp0.gap[0], np.inf)))
    r_roll = float(cp0.rolling_radius[0, j0])
    for i, b in enumerate(topology.bodies):
        if b.kind in SPINNING_KINDS:
            omega[i, 1] = speed / r_roll

    layout_wheels = WheelLayout(
        body=np.array([index[w.body] for w in wheels], dtype=int),
        side=np.array([float(w.side) for w in wheels]),
        lateral_position=np.array([w.lateral_position for w in wheels]),
        nominal_radius=np.array([w.nominal_radius for w in wheels]),
        wheelset=np.array([w.wheelset for w in wheels], dtype=int),
        labels=[w.name for w in wheels],
    )
    element = WheelRailElement(layout_wheels, table, contact_model, layout, nominal_half_spacing,
                               irregularity=irregularity, normal_damping=normal_damping)
    coupling = None
    if track is not None and track.structure.kind != "rigid":
        wheel_x = np.array([topology.bodies[index[w.body]].position[0] for w in wheels])
        coupling = flexible_track(track, start_s + wheel_x, layout_wheels.side,
                                  np.broadcast_to(element.nominal_height, (len(wheels),)), q_static,
                                  window or TrackWindow(), speed=speed)
        element.rail_motion = coupling
        # the vehicle sinks with the rails' static deflection under it
        irr = np.zeros((N_IRR, len(wheels)))
        coupling.add_offsets(start_s + wheel_x, irr)
        sink = np.zeros(len(names))
        count = np.zeros(len(names))
        np.add.at(sink, layout_wheels.body, irr[IRR_DZ])
        np.add.at(count, layout_wheels.body, 1.0)
        mean_sink = float(np.mean(irr[IRR_DZ]))
        positions[:, 2] += np.where(count > 0, sink / np.maximum(count, 1.0), mean_sink)
    _settle(element, topology, positions, velocity, omega, q_static, index)
    nonlinear = NonlinearConnections(topology, statics.connection_force, positions, origin)
    drive_bodies = [i for i, b in enumerate(topology.bodies) if b.kind == "carbody"] or [0]
    if speed_reference == "hold":
        speed_ref = SpeedTable([0.0], [float(speed)])
    else:
        speed_ref = speed_reference
    torque_items = []
    for ws_index, fn in torques:
        body = next(i for i, b in enumerate(topology.bodies) if b.kind in ("wheelset",) and
                    any(w.wheelset == ws_index and w.body == b.name for w in wheels))
        reaction = _bogie_of(topology, body)
        torque_items.append((body, reaction, fn))
    if traction is not None:
        bodies, reactions, radii = [], [], []
        for ws_index in traction.wheelsets:
            mine = [w for w in wheels if w.wheelset == ws_index]
            body = next((i for i, b in enumerate(topology.bodies) if b.kind == "wheelset" and
                         any(w.body == b.name for w in mine)), None)
            if body is None:
                raise ValueError(f"controlled drive on wheelset {ws_index + 1}: no solid-axle wheelset of that "
                                 "index")
            bodies.append(body)
            reactions.append(_bogie_of(topology, body))
            radii.append(float(np.mean([w.nominal_radius for w in mine])))
        traction.bind(bodies, reactions, radii)
        traction.start(0.0, float(start_s))   # the torque of the first step (the rotors start carrying it)
    loads = ExternalLoads(speed_reference=speed_ref, drive_bodies=drive_bodies, total_mass=topology.total_mass,
                          torques=torque_items, traction=traction)
    n_samples = int(math.ceil(duration / solver.output_step)) + 5
    k_slots = cp0.gap.shape[1]
    if patches is None:
        patches = PatchOutput(every=int(solver.patch_every))
    recorder = Recorder(element, names, q_static, n_samples, limits, k_slots,
                        body_masses=[b.mass for b in topology.bodies], patches=patches)
    model = VehicleModel(topology, statics, element, positions, velocity, omega, loads,
                         nonlinear=nonlinear if nonlinear.count else None, recorder=recorder, origin=origin,
                         track=coupling)
    if energy:
        from vtsim.engine.energy import EnergyMeter

        model.energy = EnergyMeter(model)
    slot_labels = [f"{w.name}.{k}" for w in wheels for k in range(k_slots)]
    return Assembly(model, element, recorder, statics, dz, start_s, slot_labels)


@dataclass
class TrackWindow:
    """Size of the flexible track window that follows the vehicle.

    Attributes
    ----------
    margin_behind, margin_ahead : float, m
        Track modelled behind the last and ahead of the first wheel (plus one shift distance ahead; the window
        then grows to whole structural periods on the track's grid). The rail's static deflection decays within
        about 3 / beta (beta = (k / 4 E I)^(1/4), 2-4 m on the shipped tracks); its waves are damped by the
        supports within a few metres at the frequencies that matter for the contact forces. Measured on the main
        job's metro car on slab track (0.5 s): the wheel loads with 5 m and with 20 m margins differ by at most
        20 N (0.04 % of the static 51.6 kN), below the Newton tolerance's own scatter (130 N). The default is
        10 m: on the ballasted track the Newton iteration leaves a scatter of a few hundred newtons (docs/engine.md,
        "Known limits") in which a margin study cannot show 5 m to be enough.
    shift : float, m
        Least distance the window moves at a time (rounded up to whole structural periods: sleeper spacing, slab
        length). A longer shift means fewer restarts of the integrator but more rail DOFs coupled to the vehicle.
    elements_per_bay : int
        Rail beam elements per support bay.
    """

    margin_behind: float = 10.0
    margin_ahead: float = 10.0
    shift: float = 1.2
    elements_per_bay: int = 2


def flexible_track(track, wheel_s, wheel_side, nominal_height, wheel_load, window: TrackWindow, speed=0.0):
    """The :class:`~vtsim.engine.track_coupling.TrackCoupling` of a track parameter set under wheels at
    ``wheel_s`` (m), in the quasi-static state of the wheel loads (N) moving at ``speed`` (m/s): the static
    deflection, and the velocity ``speed * dq/ds`` of that deflection moving with the wheels (starting the rails at
    rest under moving wheels would ring the track at its resonances for the first tens of milliseconds)."""
    from scipy.sparse.linalg import spsolve

    from vtsim.engine.track_coupling import TrackCoupling
    from vtsim.track.structure import build_structure

    probe = build_structure(track, length=1.0, start=0.0, elements_per_bay=window.elements_per_bay)
    period = probe.period
    shift = period * max(1, math.ceil(window.shift / period - 1e-9))
    s_min, s_max = float(np.min(wheel_s)), float(np.max(wheel_s))
    # the window starts on the track's grid of whole periods, so the sleepers and slab joints lie at the same
    # track positions whatever the margins and the vehicle's start (the margins only add track, never move it)
    start = period * math.floor((s_min - window.margin_behind) / period + 1e-9)
    length = (s_max - start) + window.margin_ahead + shift
    structure = build_structure(track, length=length, start=start, elements_per_bay=window.elements_per_bay)
    coupling = TrackCoupling(structure, wheel_side, wheel_s, nominal_height, shift)
    stiffness = structure.stiffness.tocsc()

    def loads(s):
        # the wheel loads at s as consistent nodal loads (the rails' own weight is in the reference state)
        dofs, N, _ = structure.rail_interpolation(np.asarray(s, dtype=float) - structure.start, coupling.rail)
        f = np.zeros(structure.n_dof)
        np.add.at(f, dofs.ravel(), (N[:, 1, :] * -np.asarray(wheel_load, dtype=float)[:, None]).ravel())
        return f

    s0 = np.asarray(wheel_s, dtype=float)
    ds = 1e-3
    f0 = loads(s0)
    q0 = spsolve(stiffness, f0)
    v0 = float(speed) * (spsolve(stiffness, loads(s0 + ds)) - spsolve(stiffness, loads(s0 - ds))) / (2.0 * ds)
    # the accelerations in equilibrium with that state (what the generalised-alpha method starts from)
    a0 = spsolve(structure.mass.tocsc(), f0 - structure.stiffness @ q0 - structure.damping @ v0)
    coupling.set_structure_state(q0, v0, a0)
    coupling.X = coupling.wheel_motion(s0)
    return coupling


def _settle(element, topology, positions, velocity, omega, q_static, index, iterations: int = 6):
    """Adjust the heights of the wheel-carrying bodies so that the full contact force balances the static loads.

    :func:`initial_wheel_heights` balances the normal forces alone; rolling wheels also carry spin creep forces,
    whose components normal to the track (the contact plane is tilted by the contact angle) add a few tenths of a
    percent. A few secant steps on each body's height with the element itself remove that (no transient at t = 0).
    """
    rot = np.repeat(np.eye(3)[None], len(topology.bodies), axis=0)
    bodies = sorted({index[w.body] for w in topology.wheels})
    target = np.zeros(len(topology.bodies))
    for j, w in enumerate(topology.wheels):
        target[index[w.body]] += q_static[j]
    target = target[bodies]

    def residual():
        force, _ = element.evaluate(positions, rot, velocity, omega)
        element._s_guess = None
        return force[bodies, 2] - target

    r0 = residual()
    # secant slope from a 1 um probe
    positions[bodies, 2] += 1e-6
    r1 = residual()
    slope = np.where(np.abs(r1 - r0) > 1e-6, (r1 - r0) / 1e-6, -1e9)
    positions[bodies, 2] -= 1e-6
    r = r0
    for _ in range(iterations):
        positions[bodies, 2] -= r / slope
        r = residual()
        if np.max(np.abs(r) / target) < 1e-7:
            break
    # Spin each wheel-carrying body so that its wheels roll without longitudinal creep: the contact point of the
    # wheel material must be at rest, V + omega * z_arm = 0, with z_arm the height of the loaded contacts below
    # the centre (the rolling radius where the wheel actually touches, not the nominal one).
    last = element.last
    fn = last["normal_force"]
    arm_z = last["position_global"][:, :, 2] - positions[element.wheels.body][:, None, 2]
    for b in bodies:
        if topology.bodies[b].kind not in SPINNING_KINDS:
            continue
        mine = element.wheels.body == b
        weight = fn[mine]
        if weight.sum() > 0:
            radius = -np.sum(arm_z[mine] * weight) / weight.sum()
            omega[b, 1] = velocity[b, 0] / radius
    residual()
    element.last = None


def _bogie_of(topology, body_index):
    """The body the primary suspension of a wheelset attaches to (reaction of a drive torque), or None."""
    name = topology.bodies[body_index].name
    for c in topology.connections:
        if c.kind == "primary" and c.body1 == name:
            return topology.body_index(c.body0)
    return None
