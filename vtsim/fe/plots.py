"""Figures of the 2D FE results: maps over the section, strain per passage, von Mises stress–strain loops.

matplotlib is imported inside the functions (Agg backend when no display is available).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from vtsim.fe.fatigue import von_mises_strain, von_mises_stress


def _plt():
    from vtsim.plot.backend import pyplot

    return pyplot()


def _map(ax, xy, values, title, unit, depth_limit=None, x_window=None):
    sel = np.ones(len(values), bool)
    if depth_limit is not None:
        sel &= xy[:, 1] >= -depth_limit
    if x_window is not None:
        sel &= (xy[:, 0] >= x_window[0]) & (xy[:, 0] <= x_window[1])
    x, z, v = xy[sel, 0] * 1e3, xy[sel, 1] * 1e3, values[sel]
    tc = ax.tricontourf(x, z, v, levels=20, cmap="viridis")
    ax.figure.colorbar(tc, ax=ax, label=unit)
    ax.set_xlabel("x along the rail (mm)")
    ax.set_ylabel("z (mm), surface at 0")
    ax.set_title(title)
    ax.set_aspect("equal", adjustable="box")
    return tc


def plot_field_map(result, quantity: str = "accumulated_plastic_strain", passage: int = -1, ax=None,
                   depth_limit: float | None = 0.012, x_window=None):
    """Contour map of a per-point result over the section.

    Parameters
    ----------
    result : FEResult
    quantity : {"accumulated_plastic_strain", "von_mises_strain", "peak_von_mises_stress", "fatigue_parameter"}
    passage : int
        Passage index (ignored for the fatigue parameter, which belongs to the last recorded passage).
    ax : matplotlib Axes, optional
    depth_limit : float, m
        Show the points down to this depth.
    x_window : (float, float), m, optional
        Range along the rail.
    """
    plt = _plt()
    if ax is None:
        _, ax = plt.subplots(figsize=(9, 3.5))
    if quantity == "fatigue_parameter":
        if result.fatigue_parameter is None:
            raise ValueError("plot_field_map: the result has no fatigue parameter (run with fatigue=True)")
        xy, values, unit = result.gauss_xy[result.record], result.fatigue_parameter / 1e6, "FP (MJ/m^3)"
        title = "Jiang–Sehitoglu fatigue parameter (Andersson (2015), eq. 3.2), last recorded passage"
    else:
        names = {"accumulated_plastic_strain": ("accumulated equivalent plastic strain", "-", 1.0),
                 "von_mises_strain": ("von Mises strain (Andersson (2015), eq. 3.4), unloaded", "-", 1.0),
                 "peak_von_mises_stress": ("peak von Mises stress (Andersson (2015), eq. 3.5)", "MPa", 1e-6)}
        if quantity not in names:
            raise ValueError(f"quantity={quantity!r}: expected one of {sorted(names) + ['fatigue_parameter']}")
        label, unit, factor = names[quantity]
        values = getattr(result, quantity)[passage] * factor
        xy = result.gauss_xy
        n = result.n_passages
        title = f"{label}, after passage {passage % n + 1} of {n}"
    if x_window is None:
        xr = xy[values > 0.02 * np.nanmax(values), 0] if np.nanmax(values) > 0 else xy[:, 0]
        x_window = (xr.min() - 0.005, xr.max() + 0.005)
    _map(ax, xy, values, title, unit, depth_limit, x_window)
    return ax


def plot_passage_growth(result, ax=None):
    """Largest accumulated plastic strain and its increment per passage (shakedown vs ratchetting)."""
    plt = _plt()
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.5))
    n = np.arange(1, result.n_passages + 1)
    pmax = result.accumulated_plastic_strain.max(axis=1)
    ax.plot(n, pmax, "o-", label="max accumulated plastic strain")
    ax.plot(n, result.plastic_strain_increments(), "s--", label="increment in the passage")
    ax.set_xlabel("passage")
    ax.set_ylabel("equivalent plastic strain (-)")
    ax.legend()
    ax.grid(True, alpha=0.3)
    return ax


def plot_stress_strain(result, point: int | None = None, ax=None):
    """Von Mises stress against von Mises strain (Andersson (2015), eqs. 3.4-3.5) at one recorded point over the recorded
    passages: a closed or vanishing loop indicates shakedown, an open drifting one ratchetting.

    Parameters
    ----------
    point : int, optional
        Index into ``result.record`` (default: the recorded point with the largest final plastic strain).
    """
    plt = _plt()
    if ax is None:
        _, ax = plt.subplots(figsize=(5, 3.5))
    if result.stress_history.shape[0] == 0:
        raise ValueError("plot_stress_strain: no histories recorded")
    if point is None:
        point = int(np.argmax(result.accumulated_plastic_strain[-1, result.record]))
    for k, ip in enumerate(result.history_passages):
        s = von_mises_stress(result.stress_history[k, :, point]) / 1e6
        e = von_mises_strain(result.strain_history[k, :, point])
        ax.plot(e, s, label=f"passage {ip + 1}")
    x, z = result.gauss_xy[result.record[point]]
    ax.set_title(f"point x = {x * 1e3:.1f} mm, depth {-z * 1e3:.2f} mm")
    ax.set_xlabel("von Mises strain (-)")
    ax.set_ylabel("von Mises stress (MPa)")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    return ax


def save_plots(result, directory) -> list[Path]:
    """Write the standard figures (PNG) into ``directory``; returns their paths."""
    plt = _plt()
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = []
    jobs = [("fe_accumulated_strain.png", lambda ax: plot_field_map(result, "accumulated_plastic_strain", ax=ax)),
            ("fe_von_mises_strain.png", lambda ax: plot_field_map(result, "von_mises_strain", ax=ax)),
            ("fe_peak_von_mises.png", lambda ax: plot_field_map(result, "peak_von_mises_stress", ax=ax)),
            ("fe_passages.png", lambda ax: plot_passage_growth(result, ax=ax))]
    if result.stress_history.shape[0]:
        jobs.append(("fe_stress_strain.png", lambda ax: plot_stress_strain(result, ax=ax)))
    if result.fatigue_parameter is not None:
        jobs.append(("fe_fatigue_parameter.png", lambda ax: plot_field_map(result, "fatigue_parameter", ax=ax)))
    for name, job in jobs:
        fig, ax = plt.subplots(figsize=(9, 3.8) if "map" in name or "fe_" in name else (5, 3.5))
        job(ax)
        fig.tight_layout()
        path = directory / name
        fig.savefig(path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths


__all__ = ["plot_field_map", "plot_passage_growth", "plot_stress_strain", "save_plots"]
