"""The vehicle's force function in one compiled call.

Exudyn calls the force function of the vehicle object at every evaluation (two to five a step). Its Python path
(:meth:`vtsim.engine.model.VehicleModel.generalized_forces`) calls a chain of compiled kernels: the body states
from Exudyn's coordinates, the wheels' track positions and the rail offsets of the track irregularity, the
wheel–rail element, the suspension's translational springs and dampers and nonlinear parts, the speed-holding
drive and Exudyn's generalised forces, with numpy and Python between them: about a fifth of an evaluation of the
metro car on rigid track and some 60 % on flexible track, measured in a loop at one state. Here the same kernels
are called in the same order from one kernel, so the forces are the same to the last bit
(``tests/test_engine_force_function.py``) and the Python between them is gone. On flexible track the same is done by
:func:`vtsim.engine.track_coupling.vehicle_forces_on_track_kernel`.

It applies where every load of the run has a compiled form: a reference speed that is a
:class:`vtsim.engine.model.SpeedTable` (or none), no torques or traction control, no motor rotors, no energy
output, irregularity defects of finite extent (tabulated) and, on flexible track, no irregularity. Otherwise the
Python path runs, as it does for the first evaluation (the element's arc-length guess comes from it).
"""
from __future__ import annotations

import numpy as np

from vtsim._jit import kernel
from vtsim.engine.fast_element import (_B_TRK, _B_TRK_P, _B_W_F, _I_CODE, _I_W_BODY, N_IRR, OK, _fb, _fv, _iv,
                                       drive_and_generalized_forces, element_kernel, output_layout, project_kernel,
                                       state_kernel)
from vtsim.engine.suspension import NO_BEARINGS, add_suspension_loads
from vtsim.track.rail_tables import OK as LOOKUP_OK
from vtsim.track.rail_tables import rail_offsets_kernel


@kernel
def vehicle_forces_kernel(q, q_t, reference_positions, rot_kind, s_guess, cf, ci, work, bits_tmp, k_tmp, ws_buf,
                          drive_bodies, drive_gain_mass, speed_s, speed_v, has_irr, side, grid_x, grid_c, grid_p,
                          def_i, def_f, def_c, has_nl, conn_i, conn_f, part_i, part_f, tab_x, tab_y, rot0, kin,
                          bearing_pair, bearing_kd, gf):
    """Exudyn's generalised forces of the vehicle on rigid track (6 B,) into ``gf``.

    In the order of the Python path: the body states (:func:`state_kernel`); with ``has_irr`` the wheels' track
    positions (:func:`project_kernel`) and the irregularity's rail offsets there
    (:func:`vtsim.track.rail_tables.rail_offsets_kernel` on the tables ``grid_x`` ... ``def_c`` of
    :meth:`vtsim.track.irregularity.TrackIrregularity.rail_offsets`, wheels' ``side``); the element
    (:func:`element_kernel`, constants ``cf``, ``ci``, work buffers); with ``has_nl`` the suspension's
    translational springs and dampers and its nonlinear parts (:func:`vtsim.engine.nonlinear.nonlinear_kernel` on
    the arrays ``conn_i`` ... ``kin`` of the model's ``suspension``, :func:`vtsim.engine.suspension.merged`); the
    wheel bearings' roll and yaw (:func:`vtsim.engine.suspension.bearing_kernel` on ``bearing_pair``,
    ``bearing_kd``); the speed-holding drive and the generalised forces
    (:func:`vtsim.engine.fast_element.drive_and_generalized_forces`, the reference speed interpolated in
    ``speed_s`` (m), ``speed_v`` (m/s); none without ``drive_bodies``).

    Returns the element's flat output (its force block with the nonlinear parts and the drive added, as on the
    Python path), or ``[-1, 0]`` when the irregularity's lookup refused a position (the Python path then raises
    its error); ``gf`` is written only when the status is 0.
    """
    position, rotation, velocity, omega = state_kernel(q, q_t, reference_positions, rot_kind)
    nb = position.shape[0]
    nw = s_guess.shape[0]
    irr = np.zeros((N_IRR, nw))
    if has_irr:
        _, s, _, _ = project_kernel(position, rotation, s_guess, _iv(ci, _I_W_BODY), _fb(cf, ci, _B_W_F),
                                    _fb(cf, ci, _B_TRK), _fv(cf, ci, _B_TRK_P))
        look = np.empty((4, nw))
        if rail_offsets_kernel(s, side, grid_x, grid_c, grid_p, def_i, def_f, def_c, look) != LOOKUP_OK:
            return np.array([-1.0, 0.0])
        irr[:4] = look
    out = element_kernel(position, rotation, velocity, omega, s_guess, irr, has_irr, cf, ci, work, bits_tmp, k_tmp,
                         ws_buf)
    if out[0] != OK:
        return out
    o_fm, o_wh, o_rot, o_sc, o_vec, o_st, end = output_layout(nb, nw, _iv(ci, _I_CODE)[2])
    fm = out[o_fm:o_wh].reshape((2, nb, 3))
    add_suspension_loads(position, rotation, velocity, omega, has_nl, conn_i, conn_f, part_i, part_f, tab_x, tab_y,
                         rot0, kin, bearing_pair, bearing_kd, fm)
    drive_and_generalized_forces(out, o_wh, o_rot, nw, fm, velocity, rotation, q, rot_kind, drive_bodies,
                                 drive_gain_mass, speed_s, speed_v, gf)
    return out


#: Stand-ins for the irregularity's tables and the nonlinear parts' arrays where a run has none (the kernel's
#: argument types stay those of a run that has them, so one compiled version serves both).
_NO_IRREGULARITY = (np.zeros(0), np.zeros((0, 4, 8)), np.array([0.0, 0.0, 1.0, 0.0]),
                    np.zeros((0, 3), dtype=np.int64), np.zeros((0, 3)), np.zeros((0, 4)))


def one_call_inputs(model):
    """The arguments of the one-call force function after the element's (drive, irregularity, nonlinear parts) for
    ``model`` (a :class:`vtsim.engine.model.VehicleModel`), or None where a load of its run needs the Python
    path (module docstring). On flexible track the drive's four and the suspension's eleven are used."""
    from vtsim.engine.model import SpeedTable

    loads, el = model.loads, model.element
    if (model.rotors is not None or loads.torques or loads.traction is not None
            or (el.rail_motion is not None and el.rail_motion is not model.track)):
        return None
    if model.track is not None and el.irregularity is not None:
        return None
    ref = loads.speed_reference
    if ref is None or not len(model._drive_index):
        drive = (np.zeros(0, dtype=np.int64), 0.0, np.zeros(1), np.zeros(1))
    elif isinstance(ref, SpeedTable):
        drive = (np.asarray(model._drive_index, dtype=np.int64), float(loads.drive_gain * loads.total_mass), ref.s,
                 ref.v)
    else:
        return None
    irregularity = (False, np.asarray(el.wheels.side, dtype=float)) + _NO_IRREGULARITY
    if el.irregularity is not None:
        lookup = getattr(el.irregularity, "_lookup_tables", None)
        if lookup is None:
            return None                 # another kind of irregularity object: its own Python
        tables, unbounded, _, _ = el.irregularity._tables or lookup()
        if unbounded:
            return None                 # defects without a finite extent are evaluated in closed form, in Python
        irregularity = (True, np.asarray(el.wheels.side, dtype=float)) + tuple(tables)
    nl = model.suspension
    if nl is not None and nl.count > 0:
        rot0, kin = nl._work
        nonlinear = (True, nl._conn_i, nl._conn_f, nl._part_i, nl._part_f, nl._tab_x, nl._tab_y, rot0, kin)
    else:
        nonlinear = (False, np.zeros((0, 3), dtype=np.int64), np.zeros((0, 3, 3)), np.zeros((0, 5), dtype=np.int64),
                     np.zeros((0, 2)), np.zeros(0), np.zeros(0), np.zeros((0, 3, 3)), np.zeros((0, 4, 3)))
    bearings = (model.bearings.pair, model.bearings.kd) if model.bearings.count else NO_BEARINGS
    return drive + irregularity + nonlinear + bearings


def vehicle_forces(model, q, q_t, gf) -> bool:
    """Exudyn's generalised forces of ``model`` on rigid track from its coordinates ``q``, ``q_t`` (6 B,) into
    ``gf``, in one call of :func:`vehicle_forces_kernel`; sets the element's ``last`` and arc-length guess as its
    evaluation does. Returns False, having done nothing, without an earlier evaluation's guess or where the
    irregularity's lookup refused a position (the Python path then evaluates, or raises its error)."""
    fast = model.element.fast
    el = fast.element
    guess = el._s_guess
    if guess is None or len(guess) != fast.n_wheels:
        return False
    out = vehicle_forces_kernel(q, q_t, model.reference_positions, model.rotation_kinds, guess, fast.cf, fast.ci,
                                *fast.work, *model._one_call, gf)
    if out[0] < 0:
        return False
    last = fast._last(out, model.n_bodies)
    el._s_guess = last["s"]
    el.last = last
    return True
