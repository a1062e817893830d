"""Input of the contact kernels: the kinematics and geometry of ``P`` patches."""
from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

_SCALARS = ("penetration", "curvature_x", "curvature_y", "creepage_x", "creepage_y", "spin", "speed",
            "rail_y", "track_s", "yaw", "rail_direction")
_STRIPS = ("strip_y", "strip_gap", "strip_x0", "strip_radius", "strip_curvature_x")


@dataclass
class ContactInput:
    """Kinematics and geometry of ``P`` contact patches (arrays of shape (P,) unless stated).

    Attributes
    ----------
    penetration : ndarray, m
        Normal approach, > 0 in contact; patches with <= 0 return zero force.
    curvature_x, curvature_y : ndarray, 1/m
        Hertz gap curvatures ``A`` (rolling) and ``B`` (lateral), ``h = A x^2 + B y^2``. Needed by ``hertz``.
    creepage_x, creepage_y : ndarray, -
        Kalker creepages of the wheel relative to the rail (see :mod:`vtsim.contact.patch`).
    spin : ndarray, 1/m
    speed : ndarray, m/s
        Rolling speed ``V`` (> 0); used for slip velocities, slip-dependent friction and power density.
    rail_y : ndarray, m, optional
        Lateral position of the contact point on the rail profile (friction profiles; the profile coordinate of
        :mod:`vtsim.profiles`, positive towards the field side); default 0.
    track_s : ndarray, m, optional
        Position along the track (friction zones); default 0.
    strip_y : ndarray (P, m), m, optional
        Lateral strip coordinates relative to the contact point, increasing along each row (strip models).
    strip_gap : ndarray (P, m), m, optional
        Undeformed separation of each strip along the contact normal: either relative to the contact point (0
        there) or absolute as in :class:`vtsim.geometry.ContactPoints` (``gap = -penetration`` on the strip through
        the contact); the kernels use it relative to its minimum over the strips of the patch.
    strip_x0 : ndarray (P, m), m, optional
        Yaw-induced longitudinal offset of each strip centre (Yang et al. 2022, eqs. 7-8); default 0.
    strip_radius : ndarray (P, m), m, optional
        Wheel radius at each strip (front edge of the patch, Kik-Piotrowski).
    strip_curvature_x : ndarray (P, m), 1/m, optional
        Longitudinal gap curvature of each strip in the contact plane (``cos(gamma)/(2R)`` at contact angle
        ``gamma``); when absent the strip models use the contact-point ``curvature_x`` scaled by ``R_c/R(y)``,
        or ``1/(2R)`` without it.
    yaw : ndarray, rad, optional
        Wheelset yaw angle (informative: its effect enters through ``strip_x0``).
    friction_index : ndarray of int, optional
        Which of the ContactModel's friction models applies to each patch (default 0).
    rail_direction : ndarray, -, optional
        +1 where the contact-plane ``y`` points the way the rail-profile coordinate grows (towards the field
        side), -1 where it points the other way; the friction of a cell is taken at
        ``rail_y + rail_direction * y``. Default +1.
    """

    penetration: np.ndarray
    curvature_x: np.ndarray | None = None
    curvature_y: np.ndarray | None = None
    creepage_x: np.ndarray | None = None
    creepage_y: np.ndarray | None = None
    spin: np.ndarray | None = None
    speed: np.ndarray | None = None
    rail_y: np.ndarray | None = None
    track_s: np.ndarray | None = None
    strip_y: np.ndarray | None = None
    strip_gap: np.ndarray | None = None
    strip_x0: np.ndarray | None = None
    strip_radius: np.ndarray | None = None
    strip_curvature_x: np.ndarray | None = None
    yaw: np.ndarray | None = None
    rail_direction: np.ndarray | None = None
    friction_index: np.ndarray | None = None

    @property
    def n_patches(self) -> int:
        return int(np.atleast_1d(self.penetration).shape[0])

    @property
    def has_strips(self) -> bool:
        return self.strip_y is not None and self.strip_gap is not None

    def validated(self, need_curvatures: bool = False, need_strips: bool = False) -> "ContactInput":
        """Return a copy with float arrays of consistent shapes; raise ValueError naming a bad field.

        The strip fields are checked (and kept) only when ``need_strips`` is set; otherwise the copy has none.
        """
        pen = np.atleast_1d(np.asarray(self.penetration, dtype=float))
        if pen.ndim != 1:
            raise ValueError(f"ContactInput: penetration has shape {pen.shape}, expected (P,)")
        P = pen.shape[0]
        defaults = {"creepage_x": 0.0, "creepage_y": 0.0, "spin": 0.0, "speed": 1.0, "rail_y": 0.0,
                    "track_s": 0.0, "yaw": 0.0, "rail_direction": 1.0}
        kw = {"penetration": pen}
        present = [pen]
        for name in _SCALARS[1:]:
            value = getattr(self, name)
            if value is None:
                if name in defaults:
                    kw[name] = np.full(P, defaults[name])
                    continue
                if need_curvatures:
                    raise ValueError(f"ContactInput: {name} is required by the Hertz normal model (1/m, shape (P,))")
                kw[name] = None
                continue
            arr = np.asarray(value, dtype=float)
            if arr.ndim == 0:
                arr = np.full(P, float(arr))
            if arr.shape != (P,):
                raise ValueError(f"ContactInput: {name} has shape {arr.shape}, expected ({P},) like penetration")
            kw[name] = arr
            present.append(arr)
        # one reduction for the common all-finite case; locate the culprit only on failure
        if not np.isfinite(np.concatenate(present).sum()):
            for name, arr in kw.items():
                if arr is not None and not np.all(np.isfinite(arr)):
                    i = int(np.flatnonzero(~np.isfinite(arr))[0])
                    raise ValueError(f"ContactInput: {name}[{i}] = {arr[i]!r}, expected a finite number")
        if kw["speed"].min() <= 0:
            i = int(np.flatnonzero(kw["speed"] <= 0)[0])
            raise ValueError(f"ContactInput: speed[{i}] = {kw['speed'][i]!r} m/s, expected a rolling speed > 0")
        if need_curvatures:
            for name in ("curvature_x", "curvature_y"):
                if kw[name].min() > 0:
                    continue
                bad = (kw[name] <= 0) & (pen > 0)
                if np.any(bad):
                    i = int(np.flatnonzero(bad)[0])
                    raise ValueError(f"ContactInput: {name}[{i}] = {kw[name][i]!r} 1/m, expected > 0 for Hertz")
                # patches out of contact may carry no curvature (inactive geometry slots): any positive value
                # gives them the same empty patch
                kw[name] = np.where(kw[name] > 0, kw[name], 1.0)
        if need_strips and not self.has_strips:
            raise ValueError("ContactInput: strip_y and strip_gap (P, ny) are required by the strip-based normal "
                             "models (kik_piotrowski, mkp_yaw)")
        if self.has_strips and need_strips:
            sy = np.asarray(self.strip_y, dtype=float)
            if sy.ndim != 2 or sy.shape[0] != P or sy.shape[1] < 2:
                raise ValueError(f"ContactInput: strip_y has shape {sy.shape}, expected ({P}, m) with m >= 2")
            kw["strip_y"] = sy
            for name in _STRIPS[1:]:
                value = getattr(self, name)
                if value is None:
                    if name == "strip_curvature_x":
                        kw[name] = None
                        continue
                    if name == "strip_x0":
                        value = 0.0
                    elif name == "strip_radius":
                        raise ValueError("ContactInput: strip_radius (P, m) is required with strip_y (wheel radius "
                                         "at each strip, m)")
                arr = np.broadcast_to(np.asarray(value, dtype=float), sy.shape)
                if arr.shape != sy.shape:
                    raise ValueError(f"ContactInput: {name} has shape {arr.shape}, expected {sy.shape}")
                kw[name] = np.ascontiguousarray(arr)
            for name in _STRIPS:
                if kw[name] is not None and not np.all(np.isfinite(kw[name])):
                    raise ValueError(f"ContactInput: {name} contains non-finite values")
            # rows of patches out of contact (inactive geometry slots: strip_y all 0, gap 1 m) are not used
            idle = pen <= 0
            bad_y = np.any(np.diff(sy, axis=1) <= 0, axis=1) & ~idle
            if np.any(bad_y):
                i = int(np.flatnonzero(bad_y)[0])
                raise ValueError(f"ContactInput: strip_y[{i}] must increase strictly along the row (m)")
            bad_r = np.any(kw["strip_radius"] <= 0, axis=1) & ~idle
            if np.any(bad_r):
                i = int(np.flatnonzero(bad_r)[0])
                raise ValueError(f"ContactInput: strip_radius[{i}] must be > 0 (m)")
            if np.any(idle):
                m = sy.shape[1]
                filler = np.linspace(-1e-3, 1e-3, m)
                kw["strip_y"] = np.where(idle[:, None], filler, sy)
                kw["strip_gap"] = np.where(idle[:, None], 1.0, kw["strip_gap"])
                kw["strip_x0"] = np.where(idle[:, None], 0.0, kw["strip_x0"])
                kw["strip_radius"] = np.where(idle[:, None], 1.0, kw["strip_radius"])
                if kw["strip_curvature_x"] is not None:
                    kw["strip_curvature_x"] = np.where(idle[:, None], 1.0, kw["strip_curvature_x"])
        else:
            for name in _STRIPS:
                kw[name] = None
        kw["friction_index"] = self.friction_index
        return ContactInput(**kw)

    def select(self, index) -> "ContactInput":
        """The patches picked by ``index``."""
        kw = {}
        for f in fields(self):
            v = getattr(self, f.name)
            kw[f.name] = None if v is None else np.asarray(v)[index]
        return ContactInput(**kw)

    @classmethod
    def concatenate(cls, inputs) -> "ContactInput":
        """One input of the patches of ``inputs`` (a sequence of :class:`ContactInput` with the same fields set), in
        their order: a batch for one call of :meth:`vtsim.contact.ContactModel.solve`."""
        inputs = list(inputs)
        if not inputs:
            raise ValueError("ContactInput.concatenate: no inputs")
        kw = {}
        for f in fields(cls):
            values = [getattr(i, f.name) for i in inputs]
            given = [v is not None for v in values]
            if not any(given):
                kw[f.name] = None
            elif not all(given):
                raise ValueError(f"ContactInput.concatenate: {f.name} is given in some inputs and not in others")
            else:
                kw[f.name] = np.concatenate([np.atleast_1d(np.asarray(v)) for v in values])
        return cls(**kw)
