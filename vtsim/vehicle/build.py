"""From a vehicle parameter set (:mod:`vtsim.params.schemas_vehicle`) to the neutral topology.

Bodies, connections and wheels are placed in the vehicle frame (x forward, y left, z up from the top of rail).
Each suspension element becomes one :class:`~vtsim.vehicle.topology.ConnectionSpec` at its real attachment point
(lateral semi-spacing, height), with its nonlinear parts (bump stops, piecewise-linear springs, damper blow-off)
attached (all of them: one of each kind per direction). Independent wheels become bodies of their own, held on their axle bridge by a stiff bearing that leaves
the spin free (a penalty joint: the explicit integrators take no algebraic constraints). The vertical half car
(``kind = "half_car"``) is built as a symmetric twin of itself (:func:`_half_car`).
"""
from __future__ import annotations

import numpy as np

from vtsim.vehicle.topology import SPINNING_KINDS, BodySpec, ConnectionSpec, VehicleTopology, WheelSpec

#: Lateral distance of the taping line from the inner face of the wheel (EN 13715 for S1002; also the LM wheel
#: of TB/T 449), m.
TAPING_LINE_FROM_INNER_FACE = 0.070

#: Stiffness of the penalty bearing of an independent wheel (translations N/m, roll and yaw N m/rad), which stands
#: for a rigid bearing: a thousand times the primary suspension's (1e6 N/m), and within RK44's stability at the
#: reference step of 1e-4 s (a 220 kg wheel on it and its Hertz contact: omega h = 0.4; roll and yaw of a
#: 5 kg m^2 wheel: 0.6; RK44 holds to 2.8). The wheel's modes on it lie near 400 Hz (rolling fore-aft) and
#: 500 Hz (vertical and lateral), above the band the contact model resolves. With it the tram of Beretta et al.
#: (2005) curves quasi-statically and the fast preset agrees with RK44 (tests/test_engine_solvers.py). A ten times
#: softer penalty (wheel modes from 130 Hz) let each axle ring as it entered the R = 50 m curve: bursts of about a
#: second with the wheel loads' standard deviation up to 14 kN, against 0.1-1.2 kN at this stiffness.
BEARING_STIFFNESS = (2.0e9, 2.0e9, 2.0e9, 2.0e8, 0.0, 2.0e8)
#: Damping of the bearing: the same 4-5 % of critical on the wheel's modes as the softer penalty had.
BEARING_DAMPING = (6.3e4, 6.3e4, 6.3e4, 6.3e3, 0.0, 6.3e3)

_COMPONENT = {"x": 0, "y": 1, "z": 2}

#: Track position of the rearmost body centre at t = 0, m: the vehicle starts just past the start of its layout.
START_CLEARANCE = 1.0


def start_position(topology: VehicleTopology) -> float:
    """Track position (m) of the vehicle-frame origin at t = 0: the rearmost body centre at START_CLEARANCE."""
    return START_CLEARANCE - min(b.position[0] for b in topology.bodies)


def leading_wheel_x(topology: VehicleTopology) -> float:
    """Longitudinal position (m, vehicle frame) of the leading wheel's body centre."""
    return max(topology.bodies[topology.body_index(w.body)].position[0] for w in topology.wheels)


def taping_line_half_spacing(back_to_back: float) -> float:
    """Lateral distance of each wheel's taping line from the wheelset centre, m."""
    return 0.5 * back_to_back + TAPING_LINE_FROM_INNER_FACE


def _suspension_connection(name, kind, body0, body1, position, susp) -> ConnectionSpec:
    """One suspension element with every nonlinear part of its schema (at most one of each kind per direction)."""
    stiffness = [susp.kx, susp.ky, susp.kz, 0.0, 0.0, 0.0]
    damping = [susp.cx, susp.cy, susp.cz, 0.0, 0.0, 0.0]
    for blow in susp.blow_off:
        damping[_COMPONENT[blow.direction]] = blow.damping
    return ConnectionSpec(
        name=name, body0=body0, body1=body1, position=tuple(position), stiffness=tuple(stiffness),
        damping=tuple(damping), kind=kind,
        bump_stops=tuple((_COMPONENT[b.direction], b.clearance, b.stiffness) for b in susp.bump_stops),
        characteristics=tuple((_COMPONENT[c.direction], tuple(c.displacement), tuple(c.force))
                              for c in susp.characteristics),
        blow_offs=tuple((_COMPONENT[b.direction], b.velocity, b.force) for b in susp.blow_off),
        damper_characteristics=tuple((_COMPONENT[d.direction], tuple(d.velocity), tuple(d.force))
                                     for d in susp.damper_characteristics),
    )


def _bogie_connections(prefix, bogie_name, carbody_name, xb, secondary, anti_roll_bar, yaw_damper, traction_rod,
                       lateral_bump_stop):
    out = []
    for side, tag in ((1, "left"), (-1, "right")):
        out.append(_suspension_connection(
            f"{prefix}.secondary.{tag}", "secondary", bogie_name, carbody_name,
            (xb, side * secondary.lateral_semi_spacing, secondary.height), secondary))
    if anti_roll_bar is not None:
        out.append(ConnectionSpec(f"{prefix}.anti_roll_bar", bogie_name, carbody_name, (xb, 0.0, secondary.height),
                                  (0.0, 0.0, 0.0, anti_roll_bar.torsional_stiffness, 0.0, 0.0), (0.0,) * 6,
                                  kind="anti_roll_bar"))
    if yaw_damper is not None:
        for side, tag in ((1, "left"), (-1, "right")):
            blow = ()
            if yaw_damper.blow_off_velocity is not None:
                blow = ((0, yaw_damper.blow_off_velocity, yaw_damper.blow_off_force),)
            out.append(ConnectionSpec(f"{prefix}.yaw_damper.{tag}", bogie_name, carbody_name,
                                      (xb, side * yaw_damper.lateral_semi_spacing, yaw_damper.height), (0.0,) * 6,
                                      (yaw_damper.damping, 0.0, 0.0, 0.0, 0.0, 0.0), kind="yaw_damper",
                                      blow_offs=blow))
    if traction_rod is not None:
        out.append(ConnectionSpec(f"{prefix}.traction_rod", bogie_name, carbody_name, (xb, 0.0, traction_rod.height),
                                  (traction_rod.stiffness, 0.0, 0.0, 0.0, 0.0, 0.0),
                                  (traction_rod.damping, 0.0, 0.0, 0.0, 0.0, 0.0), kind="traction_rod"))
    if lateral_bump_stop is not None:
        c = _COMPONENT[lateral_bump_stop.direction]
        out.append(ConnectionSpec(f"{prefix}.bump_stop", bogie_name, carbody_name, (xb, 0.0, secondary.height),
                                  (0.0,) * 6, (0.0,) * 6, kind="bump_stop",
                                  bump_stops=((c, lateral_bump_stop.clearance, lateral_bump_stop.stiffness),)))
    return out


def _wheelset_bodies(name, index, x, ws, half_spacing):
    """Bodies, bearing connections and wheels of one wheelset (solid or with independent wheels)."""
    r0 = ws.rolling_radius
    bodies, conns, wheels = [], [], []
    if not ws.independent_wheels:
        bodies.append(BodySpec(name, "wheelset", ws.mass, (ws.ixx, ws.iyy, ws.izz), (x, 0.0, r0)))
        for side, tag in ((1, "left"), (-1, "right")):
            wheels.append(WheelSpec(f"{name}.{tag}", name, side, side * half_spacing, r0, ws.profile, index))
        return bodies, conns, wheels
    bodies.append(BodySpec(name, "axle", ws.mass, (ws.ixx, ws.iyy, ws.izz), (x, 0.0, r0)))
    for side, tag in ((1, "left"), (-1, "right")):
        wname = f"{name}.{tag}"
        # A wheel is a disc: roll and yaw inertia about half its spin inertia.
        inertia = (0.5 * ws.wheel_spin_inertia, ws.wheel_spin_inertia, 0.5 * ws.wheel_spin_inertia)
        bodies.append(BodySpec(wname, "wheel", ws.wheel_mass, inertia, (x, side * half_spacing, r0)))
        conns.append(ConnectionSpec(f"{wname}.bearing", name, wname, (x, side * half_spacing, r0),
                                    BEARING_STIFFNESS, BEARING_DAMPING, kind="wheel_bearing"))
        wheels.append(WheelSpec(wname, wname, side, 0.0, r0, ws.profile, index))
    return bodies, conns, wheels


def _primary(ws_name, bogie_name, x, primary):
    # body0 is the bogie: a connection acts in the axes of its body0, and those must not spin with the wheelset.
    return [_suspension_connection(f"{ws_name}.primary.{tag}", "primary", bogie_name, ws_name,
                                   (x, side * primary.lateral_semi_spacing, primary.height), primary)
            for side, tag in ((1, "left"), (-1, "right"))]


def build_topology(vehicle, name: str = "vehicle", half_spacing: float | None = None) -> VehicleTopology:
    """The neutral topology of a bogie car, a tram of modules or a half car.

    Parameters
    ----------
    vehicle : vtsim.params.schemas_vehicle.BogieCar, TramModules or HalfCar
        A half car becomes its symmetric twin (:func:`_half_car`).
    name : str
    half_spacing : float, m, optional
        Lateral distance of the taping lines from the wheelset centre; default from the back-to-back distance
        (:func:`taping_line_half_spacing`). Pass the wheel–rail pair's value so that wheels and contact geometry
        agree exactly.

    Returns
    -------
    VehicleTopology
    """
    kind = getattr(vehicle, "kind", None)
    if kind == "bogie_car":
        topo = _bogie_car(vehicle, name, half_spacing)
    elif kind == "tram_modules":
        topo = _tram(vehicle, name, half_spacing)
    elif kind == "half_car":
        topo = _half_car(vehicle, name, half_spacing)
    else:
        raise ValueError(f"vehicle {name!r}: kind {kind!r} cannot run in the 3D engine; expected 'bogie_car', "
                         f"'tram_modules' or 'half_car'")
    topo.validate()
    return topo


def _bogie_car(v, name, half_spacing=None) -> VehicleTopology:
    cb = v.carbody
    bodies = [BodySpec("carbody", "carbody", cb.mass, (cb.ixx, cb.iyy, cb.izz), (0.0, 0.0, cb.cg_height))]
    conns, wheels = [], []
    half = taping_line_half_spacing(v.wheelset.back_to_back) if half_spacing is None else half_spacing
    placements = v.wheelsets
    for b, xb in enumerate((v.bogie_semi_spacing, -v.bogie_semi_spacing), start=1):
        bg = v.bogie
        bodies.append(BodySpec(f"bogie{b}", "bogie", bg.mass, (bg.ixx, bg.iyy, bg.izz), (xb, 0.0, bg.cg_height)))
        conns += _bogie_connections(f"bogie{b}", f"bogie{b}", "carbody", xb, v.secondary, v.anti_roll_bar,
                                    v.yaw_damper, v.traction_rod, v.lateral_bump_stop)
    for p in placements:
        bb, cc, ww = _wheelset_bodies(p.name, p.index - 1, p.x, p.wheelset, half)
        bodies += bb
        conns += cc + _primary(p.name, f"bogie{p.bogie}", p.x, v.primary)
        wheels += ww
    return VehicleTopology(name, bodies, conns, wheels, v.wheelset.back_to_back, source=_source(v))


def _tram(v, name, half_spacing=None) -> VehicleTopology:
    bodies, conns, wheels = [], [], []
    bg = v.bogie
    half = taping_line_half_spacing(bg.wheelset.back_to_back) if half_spacing is None else half_spacing
    mods = v.modules
    bogie_of_module = {}
    n_bogie = 0
    for m in mods:
        cb = m.carbody
        bodies.append(BodySpec(m.name, "carbody", cb.mass, (cb.ixx, cb.iyy, cb.izz), (m.position, 0.0, cb.cg_height)))
        if m.kind == "A":
            n_bogie += 1
            bname = f"bogie{n_bogie}"
            xb = m.position + m.bogie_position
            bogie_of_module[m.name] = (bname, xb)
            f = bg.frame
            bodies.append(BodySpec(bname, "bogie", f.mass, (f.ixx, f.iyy, f.izz), (xb, 0.0, f.cg_height)))
            conns += _bogie_connections(bname, bname, m.name, xb, bg.secondary, bg.anti_roll_bar, bg.yaw_damper,
                                        bg.traction_rod, bg.lateral_bump_stop)
    for placement in v.wheelsets:
        bname, _ = bogie_of_module[placement.module]
        bb, cc, ww = _wheelset_bodies(placement.name, placement.index - 1, placement.x, placement.wheelset, half)
        bodies += bb
        conns += cc + _primary(placement.name, bname, placement.x, bg.primary)
        wheels += ww
    art = v.articulation
    for front, rear in zip(mods, mods[1:]):
        x = front.position - front.length / 2
        conns.append(ConnectionSpec(f"{front.name}-{rear.name}.articulation", front.name, rear.name,
                                    (x, 0.0, art.height), (art.kx, art.ky, art.kz, art.krx, art.kry, art.krz),
                                    (art.cx, art.cy, art.cz, art.crx, art.cry, art.crz), kind="articulation"))
    return VehicleTopology(name, bodies, conns, wheels, bg.wheelset.back_to_back, source=_source(v))


#: Guidance of the half car's twin (N/m per connection, longitudinal and lateral; assumed: the vertical model has
#: none). Stiff enough that the body follows the wheelset, with its modes away from the vertical ones: with four
#: connections, 20 MN/m in all against the 20 t body gives about 5 Hz lateral and longitudinal rigid-body modes
#: (the vertical body bounce is 1.7 Hz, the wheel on the track some 50-100 Hz), and the wheelset's
#: longitudinal mode against the body about 17 Hz. On smooth tangent track the run stays symmetric, so these
#: modes are not excited.
HALF_CAR_GUIDANCE = 5.0e6
#: Longitudinal and lateral positions of the half car's four connections from the wheelset centre, m (assumed):
#: at x = +-1 m the vertical springs give the body a pitch stiffness (the engine moves the wheelset-side
#: attachment onto the axle), at y = +-1 m (about the axlebox spacing) a roll stiffness.
HALF_CAR_CONNECTION_X = 1.0
HALF_CAR_CONNECTION_Y = 1.0
#: Height of the half car's body centre of gravity above the top of rail, m (assumed: the vertical model has no
#: height; any value gives the same vertical dynamics on tangent track, a low one keeps the roll on the springs
#: well stable, 2 kz (1 m)^2 = 2.3 MN m/rad against m g h = 0.24 MN m/rad).
HALF_CAR_CG_HEIGHT = 1.2
#: Radius of gyration of the half car's body about each axis, m (assumed: inertia 2 m_s (1 m)^2; with the springs
#: at +-1 m the pitch and roll modes are at the bounce frequency sqrt(kz / m_s), 1.7 Hz, and uncoupled from it).
HALF_CAR_GYRATION = 1.0


def _half_car(v, name, half_spacing=None) -> VehicleTopology:
    """The vertical half car as a symmetric twin: the paper's half car is one side of it.

    One solid wheelset of twice the wheel mass (two wheels, one per rail; :attr:`HalfCar.twin_wheelset`) under one
    body of kind ``"carbody"`` of twice the sprung mass, joined by four connections (at x = +-1 m, y = +-1 m) that
    carry 2 kz and 2 cz in total (kz / 2 and cz / 2 each). Each rail then carries one wheel of mass m under a
    sprung mass m_s on kz, cz: exactly the one-wheel system of "The dynamic stress state of the wheel-rail contact"
    (conference paper, section 2), as long as the run stays symmetric (tangent track, the same irregularity and
    friction on both rails). What the vertical model does not have (guidance, the body's pitch, roll and yaw) is
    given assumed values (:data:`HALF_CAR_GUIDANCE`, :data:`HALF_CAR_CONNECTION_X`, ...) chosen so that it does
    not affect the vertical dynamics.
    """
    ws = v.twin_wheelset
    m_body = 2.0 * v.sprung.mass
    inertia = m_body * HALF_CAR_GYRATION ** 2
    bodies = [BodySpec("carbody", "carbody", m_body, (inertia,) * 3, (0.0, 0.0, HALF_CAR_CG_HEIGHT))]
    half = taping_line_half_spacing(ws.back_to_back) if half_spacing is None else half_spacing
    bb, conns, wheels = _wheelset_bodies("ws1", 0, 0.0, ws, half)
    bodies += bb
    n = 4
    k = (HALF_CAR_GUIDANCE, HALF_CAR_GUIDANCE, 2.0 * v.suspension.kz / n, 0.0, 0.0, 0.0)
    c = (0.0, 0.0, 2.0 * v.suspension.cz / n, 0.0, 0.0, 0.0)
    # body0 is the carbody: a connection acts in the axes of its body0, which must not spin with the wheelset.
    for x, xtag in ((HALF_CAR_CONNECTION_X, "front"), (-HALF_CAR_CONNECTION_X, "rear")):
        for side, tag in ((1, "left"), (-1, "right")):
            conns.append(ConnectionSpec(f"ws1.primary.{xtag}.{tag}", "carbody", "ws1",
                                        (x, side * HALF_CAR_CONNECTION_Y, ws.rolling_radius), k, c, kind="primary"))
    return VehicleTopology(name, bodies, conns, wheels, ws.back_to_back, source=_source(v))


def _source(v) -> dict:
    src = getattr(v, "source", None)
    if src is None:
        return {}
    try:
        from dataclasses import asdict

        return {k: val for k, val in asdict(src).items() if val is not None}
    except TypeError:
        return {}


def wheelset_spin_rates(topology: VehicleTopology, speed: float, rolling_radius=None) -> np.ndarray:
    """Initial angular velocity (global, rad/s) of every body for rolling at ``speed`` on tangent track.

    Wheelsets and independent wheels spin at ``speed / r`` about their axle (+y for forward rolling along +x);
    ``rolling_radius`` (per body, m) defaults to each wheel's nominal radius.
    """
    omega = np.zeros((len(topology.bodies), 3))
    radius = {w.body: w.nominal_radius for w in topology.wheels}
    for i, b in enumerate(topology.bodies):
        if b.kind in SPINNING_KINDS:
            r = radius[b.name] if rolling_radius is None else rolling_radius[i]
            omega[i, 1] = speed / r
    return omega
