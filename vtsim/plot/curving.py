"""Standard curving plots of a results file, against the track position of the leading wheelset.

One figure per quantity group, one line per wheel (or wheelset): wheel loads and lateral forces, derailment
quotient Y/Q, wheelset lateral displacement and angle of attack, creepages and contact positions on the rail
profile, normal force and peak pressure of each contact slot; on flexible track the rail's vertical and lateral
deflection and the nearest support's force under each wheel.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np


def _figure(rows: int, figsize):
    """A figure of ``rows`` axes over one shared x axis, outside pyplot: these figures are only written to files,
    and a bare matplotlib Figure draws them without importing pyplot and its backend machinery (0.35 s of the main
    job's 1.9 s of plotting, measured; the file's format picks the renderer, Agg for PNG)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize)
    return fig, fig.subplots(rows, 1, sharex=True)


#: A plotted signal of more than twice this many points is reduced to the minimum and maximum of each of this many
#: bins (in time order): at the figures' width (about 1000 pixels) the picture is the same, peaks included, and an
#: 18 s run's 18 000 samples per line draw in a fraction of the time.
PLOT_BINS = 2000


def envelope(x, y, bins: int = PLOT_BINS):
    """``(x, y)`` reduced to the samples of the minimum and the maximum of ``y`` in each of ``bins`` equal runs of
    samples, in their order (all samples when there are fewer than ``2 bins``). NaN (gaps) are kept where a bin
    holds nothing else."""
    y = np.asarray(y)
    n = y.shape[0]
    if n <= 2 * bins:
        return x, y
    per = n // bins
    m = per * bins
    yb = y[:m].reshape(bins, per)
    nan = np.isnan(yb)
    lo = np.where(nan, np.inf, yb).argmin(axis=1)
    hi = np.where(nan, -np.inf, yb).argmax(axis=1)
    start = np.arange(bins) * per
    idx = np.unique(np.concatenate([start + lo, start + hi, np.arange(m, n)]))
    return np.asarray(x)[idx], y[idx]


def plot_results(results, out=None, fmt: str = "png") -> list:
    """Write the standard curving figures of ``results``; returns the file paths.

    Parameters
    ----------
    results : vtsim.results.Results
    out : path-like, optional
        Folder for the figures (created); default ``<results file stem>_plots`` beside the results file, or
        ``./plots``.
    fmt : str
        Image format (``"png"``, ``"pdf"``, ``"svg"``).
    """
    if out is None:
        src = results.metadata.get("results_file")
        out = Path(src).with_name(Path(src).stem + "_plots") if src else Path("plots")
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    # every figure shares one axis: where the leading wheelset is on the layout (the travelled distance would put
    # a curve 13 m off for the metro car's leading wheelset; vtsim.post.position)
    from vtsim.post.position import track_position

    where = track_position(results, "leading")
    s, xlabel = where.s, where.label
    files = []
    wheel_labels = results.group_labels("wheel")
    title = results.metadata.get("title") or results.metadata.get("scenario_name", "")

    def save(fig, name):
        fig.suptitle(title, fontsize=10)
        # margins in inches, fixed: matplotlib's tight layout draws the whole figure once more to measure its
        # labels (a third of the plotting time of the main job); these figures' labels are of known size
        w, h = fig.get_size_inches()
        fig.subplots_adjust(left=0.85 / w, right=1.0 - 0.2 / w, bottom=0.55 / h, top=1.0 - 0.45 / h, hspace=0.12)
        path = out / f"{name}.{fmt}"
        fig.savefig(path, dpi=110)
        files.append(path)

    # Wheel forces
    fig, axes = _figure(3, (9, 9))
    for j, label in enumerate(wheel_labels):
        style = "-" if label.endswith("left") else "--"
        axes[0].plot(*envelope(s, results["wheel.Q"][:, j] / 1e3), style, label=label)
        axes[1].plot(*envelope(s, results["wheel.Y"][:, j] / 1e3), style, label=label)
        axes[2].plot(*envelope(s, results["wheel.Y_over_Q"][:, j]), style, label=label)
    axes[0].set_ylabel("Q (kN)")
    axes[1].set_ylabel("Y (kN)")
    axes[2].set_ylabel("Y/Q")
    axes[2].set_xlabel(xlabel)
    axes[0].legend(fontsize=7, ncol=4)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    save(fig, "wheel_forces")

    # Wheelset motion
    body_labels = results.group_labels("body")
    rows = [i for i, name in enumerate(body_labels) if name.startswith("ws") and "." not in name]
    fig, axes = _figure(2, (9, 6))
    for i in rows:
        axes[0].plot(*envelope(s, results["body.y"][:, i] * 1e3), label=body_labels[i])
        axes[1].plot(*envelope(s, results["body.yaw"][:, i] * 1e3), label=body_labels[i])
    axes[0].set_ylabel("lateral displacement (mm)")
    axes[1].set_ylabel("angle of attack (mrad)")
    axes[1].set_xlabel(xlabel)
    axes[0].legend(fontsize=8)
    for ax in axes:
        ax.grid(True, alpha=0.3)
    save(fig, "wheelset_motion")

    # Contacts: creepages, position on the rail, normal force, peak pressure
    contact_labels = results.group_labels("contact")
    active = results["contact.active"] > 0.5
    fig, axes = _figure(4, (9, 11))
    quantities = [("contact.creepage_x", 1.0, "long. creepage"), ("contact.creepage_y", 1.0, "lat. creepage"),
                  ("contact.y_rail", 1e3, "contact on rail (mm)"), ("contact.peak_pressure", 1e-6, "p0 (MPa)")]
    for ax, (name, scale, ylabel) in zip(axes, quantities):
        data = np.where(active, results[name] * scale, np.nan)
        for j, label in enumerate(contact_labels):
            if label.startswith("ws1") and np.any(active[:, j]):
                ax.plot(*envelope(s, data[:, j]), ".", ms=1.5, label=label)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3, markerscale=6)
    axes[-1].set_xlabel(xlabel)
    save(fig, "contacts_ws1")

    # Flexible track: what the rail does under each wheel as the car passes
    if "track.rail_vertical" in results.channels:
        fig, axes = _figure(3, (9, 9))
        quantities = [("track.rail_vertical", 1e3, "rail vertical (mm)"),
                      ("track.rail_head_lateral", 1e3, "rail head lateral (mm)"),
                      ("track.support_force_vertical", 1e-3, "nearest support force (kN)")]
        for ax, (name, scale, ylabel) in zip(axes, quantities):
            if name not in results.channels:
                continue
            data = results[name] * scale
            for j, label in enumerate(wheel_labels):
                ax.plot(*envelope(s, data[:, j]), "-" if label.endswith("left") else "--", lw=0.8, label=label)
            ax.set_ylabel(ylabel)
            ax.grid(True, alpha=0.3)
        axes[0].set_title("flexible track under each wheel", fontsize=9)
        axes[0].legend(fontsize=7, ncol=4)
        axes[-1].set_xlabel(xlabel)
        save(fig, "track_under_wheels")

    # Traction: efforts, creep, controller and the contacts' T-gamma, q0 and stresses (vtsim post ... traction)
    from vtsim.post.traction import has_traction, traction_analysis

    if has_traction(results):
        from vtsim.post.plots import plot_traction_event

        path = out / f"traction.{fmt}"
        plot_traction_event(traction_analysis(results), path, position=where, title=title)
        files.append(path)
    return files
