"""Figures of solved contact patches and creep-force curves (matplotlib, imported lazily).

* :func:`plot_pressure`, :func:`plot_traction`, :func:`plot_stick_slip` and :func:`plot_patch` draw one patch of a
  :class:`~vtsim.contact.patch.PatchSet` with distributions (the pressure, the shear-stress magnitude and
  direction, and the stick/slip map of Yang et al. 2022, Figs. 11-13);
* :func:`plot_creep_curves` draws force against creepage for several contact models.

Cells are drawn as the rectangles of the strip-adapted grid (each strip has its own cell length), so
non-elliptic and yaw-shifted patches appear as computed.
"""
from __future__ import annotations

import numpy as np


def _pyplot():
    from vtsim.plot.backend import pyplot

    return pyplot()


def _check(patches, index):
    if not patches.has_distributions:
        raise ValueError("plot: the PatchSet has no distributions; solve with distributions=True and a grid model "
                         "(fastsim, fastrip, fastrip_yaw)")
    if not (0 <= index < patches.n_patches):
        raise ValueError(f"plot: index = {index!r}, expected 0 <= index < {patches.n_patches}")


def _cells(patches, index, unit=1e3):
    """Rectangles (n_cells, 4, 2) of one patch in mm, and the mask of cells inside the contact."""
    x = patches.x[index]
    dx = np.broadcast_to(np.diff(x, axis=1)[:, :1], x.shape)
    with np.errstate(invalid="ignore", divide="ignore"):
        dy = np.where(dx > 0, patches.area[index] / np.where(dx > 0, dx, 1.0), 0.0)
    y = patches.y[index]
    inside = patches.pressure[index] > 0
    x0, x1 = (x - dx / 2) * unit, (x + dx / 2) * unit
    y0, y1 = (y - dy / 2) * unit, (y + dy / 2) * unit
    verts = np.stack([np.stack([x0, y0], -1), np.stack([x1, y0], -1), np.stack([x1, y1], -1),
                      np.stack([x0, y1], -1)], axis=-2)
    return verts[inside], inside


def _cell_plot(ax, patches, index, values, cmap, label, norm=None):
    from matplotlib.collections import PolyCollection
    verts, inside = _cells(patches, index)
    coll = PolyCollection(verts, array=np.asarray(values)[inside], cmap=cmap, norm=norm, edgecolors="none")
    ax.add_collection(coll)
    if verts.size:
        ax.set_xlim(verts[..., 0].min(), verts[..., 0].max())
        ax.set_ylim(verts[..., 1].min(), verts[..., 1].max())
    ax.set_xlabel("x, rolling direction (mm)")
    ax.set_ylabel("y, lateral (mm)")
    ax.set_aspect("equal")
    ax.figure.colorbar(coll, ax=ax, label=label)
    return coll


def plot_pressure(patches, index: int = 0, ax=None):
    """Normal pressure of patch ``index`` (MPa), Yang et al. 2022, Fig. 11."""
    _check(patches, index)
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots()
    _cell_plot(ax, patches, index, patches.pressure[index] / 1e6, "viridis", "pressure (MPa)")
    ax.set_title("normal pressure")
    return ax


def plot_traction(patches, index: int = 0, ax=None, arrows: int = 12):
    """Tangential traction of patch ``index``: magnitude (MPa) and direction (quiver), Yang et al. 2022, Figs. 12-13.

    Parameters
    ----------
    arrows : int
        Roughly how many arrows along each direction (cells are subsampled).
    """
    _check(patches, index)
    plt = _pyplot()
    if ax is None:
        _, ax = plt.subplots()
    tx, ty = patches.traction_x[index], patches.traction_y[index]
    _cell_plot(ax, patches, index, np.hypot(tx, ty) / 1e6, "magma", "traction (MPa)")
    ny, nx = tx.shape
    sj = max(1, ny // arrows)
    si = max(1, nx // arrows)
    sel = (slice(None, None, sj), slice(None, None, si))
    inside = patches.pressure[index][sel] > 0
    mag = np.hypot(tx[sel], ty[sel])
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(mag > 0, tx[sel] / mag, 0.0)
        v = np.where(mag > 0, ty[sel] / mag, 0.0)
    ax.quiver(patches.x[index][sel][inside] * 1e3, patches.y[index][sel][inside] * 1e3, u[inside], v[inside],
              color="w", pivot="mid", scale=arrows * 1.6, width=0.004)
    ax.set_title("traction on the wheel: magnitude and direction")
    return ax


def plot_stick_slip(patches, index: int = 0, ax=None):
    """Stick (adhesion) and slip zones of patch ``index``."""
    _check(patches, index)
    plt = _pyplot()
    from matplotlib.colors import ListedColormap
    if ax is None:
        _, ax = plt.subplots()
    coll = _cell_plot(ax, patches, index, patches.stick[index].astype(float), ListedColormap(["tab:red", "tab:blue"]),
                      "slip (0) / stick (1)")
    coll.set_clim(0, 1)
    ax.set_title("stick / slip")
    return ax


def plot_patch(patches, index: int = 0):
    """Pressure, traction and stick/slip map of one patch side by side (Yang et al. 2022, Figs. 11-13)."""
    _check(patches, index)
    plt = _pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    plot_pressure(patches, index, axes[0])
    plot_traction(patches, index, axes[1])
    plot_stick_slip(patches, index, axes[2])
    fig.tight_layout()
    return fig


def creep_curves(models, base_input, creepages, direction: str = "x"):
    """Force against creepage for each model (data for :func:`plot_creep_curves`).

    Parameters
    ----------
    models : dict of str -> ContactModel
    base_input : ContactInput
        One patch (P = 1); its creepages are replaced.
    creepages : array_like, -  (1/m for "spin")
    direction : {"x", "y", "spin"}
        Which creepage is swept; the others are those of ``base_input``.

    Returns
    -------
    dict of str -> (force_x, force_y) arrays normalised by mu Fn, and ``"creepage"``.
    """
    from vtsim.contact.inputs import ContactInput  # local: plots must not be needed by the kernels
    field = {"x": "creepage_x", "y": "creepage_y", "spin": "spin"}.get(direction)
    if field is None:
        raise ValueError(f"creep_curves: direction = {direction!r}, expected 'x', 'y' or 'spin'")
    c = np.asarray(creepages, dtype=float)
    n = c.size
    inp = base_input.validated(need_curvatures=False)
    kw = {}
    for name in ContactInput.__dataclass_fields__:
        v = getattr(inp, name)
        kw[name] = None if v is None else np.repeat(np.asarray(v)[:1], n, axis=0)
    kw[field] = c
    sweep = ContactInput(**kw)
    out = {"creepage": c}
    for label, model in models.items():
        ps = model.solve(sweep)
        cap = np.maximum(ps.friction_mean * ps.normal_force, 1e-300)
        out[label] = (ps.force_x / cap, ps.force_y / cap)
    return out


def plot_creep_curves(models, base_input, creepages, direction: str = "x", ax=None):
    """Creep-force curves ``|F|/(mu Fn)`` against creepage for several models (e.g. FASTSIM, FaStrip, Polach)."""
    plt = _pyplot()
    data = creep_curves(models, base_input, creepages, direction)
    if ax is None:
        _, ax = plt.subplots()
    comp = 1 if direction in ("y", "spin") else 0
    for label, value in data.items():
        if label == "creepage":
            continue
        ax.plot(data["creepage"], -value[comp], label=label)
    ax.set_xlabel({"x": "longitudinal creepage", "y": "lateral creepage", "spin": "spin (1/m)"}[direction])
    ax.set_ylabel("-F/(mu Fn) " + ("(lateral)" if comp else "(longitudinal)"))
    ax.axhline(1.0, color="0.6", lw=0.8, ls="--")
    ax.legend()
    ax.grid(True, alpha=0.3)
    return ax
