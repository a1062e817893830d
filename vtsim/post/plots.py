"""Figures of the damage post-processors (matplotlib, imported lazily; Agg backend without a display).

Each function returns the matplotlib Figure and saves it when ``path`` is given.
"""
from __future__ import annotations

import numpy as np


def _plt():
    from vtsim.plot.backend import pyplot

    return pyplot()


def _finish(fig, path):
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120)
        _plt().close(fig)
    return fig


def plot_exceedance(spectra, quantity: str = "normal", path=None, title: str = ""):
    """Exceedance probability per wheel passage of each wheel and contact type (Beretta et al. (2005), Fig. 6)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    if title:
        ax.set_title(title, fontsize=9)
    for (wheel, kind), s in sorted(spectra.samples.items()):
        lev, prob = spectra.exceedance(wheel, kind, quantity)
        ax.step(lev / 1e3, prob, where="post", label=s.label)
    ax.set_xlabel(f"{quantity} force (kN)")
    ax.set_ylabel("exceedance probability per passage")
    ax.set_yscale("log")
    ax.legend(fontsize=7)
    return _finish(fig, path)


def plot_load_spectrum(levels, cycles, quantity: str = "normal", path=None, title: str = ""):
    """Cycles exceeding each force level on the section (Beretta et al. (2005), Fig. 7)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    if title:
        ax.set_title(title, fontsize=9)
    ax.step(np.asarray(cycles), np.asarray(levels) / 1e3, where="post")
    ax.set_xscale("log")
    ax.set_xlabel("cycles exceeding")
    ax.set_ylabel(f"{quantity} force (kN)")
    return _finish(fig, path)


def plot_joint(hist, normal_bins, tangential_bins, path=None, title: str = ""):
    """Joint normal-tangential load spectrum (cycles per bin)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    if title:
        ax.set_title(title, fontsize=9)
    data = np.where(hist > 0, hist, np.nan)
    mesh = ax.pcolormesh(np.asarray(normal_bins) / 1e3, np.asarray(tangential_bins) / 1e3, data.T, shading="flat")
    fig.colorbar(mesh, ax=ax, label="cycles")
    ax.set_xlabel("normal force (kN)")
    ax.set_ylabel("tangential force (kN)")
    return _finish(fig, path)


def plot_shakedown(mu, p0_over_k, contact: str = "point", kinds=None, path=None, material: str = "perfectly-plastic",
                   aspect=None):
    """Shakedown map with the working points (Beretta et al. (2005), Fig. 8; regions of Johnson 1989).

    ``material`` and ``contact`` as in :func:`vtsim.post.shakedown.shakedown_limits`; with ``contact="auto"``
    ``aspect`` holds the ``a/b`` of each working point, the regions are shaded for the median ``a/b`` and the
    elastic-shakedown limits of the smallest and largest ``a/b`` are drawn as well.
    """
    from vtsim.post.shakedown import shakedown_limits

    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4.5))
    m = np.linspace(0.0, 0.6, 61)
    mu = np.asarray(mu)
    load = np.asarray(p0_over_k)
    if contact == "auto":
        asp = np.asarray(aspect, dtype=float) if aspect is not None else np.ones(1)
        if asp.size == 0:
            asp = np.ones(1)
        shade = float(np.median(asp))
        lim = shakedown_limits(m, contact, material, np.full(m.shape, shade))
        extra = sorted({float(asp.min()), float(asp.max())} - {shade})
        shape_text = f"ellipse a/b = {shade:.2f} (median)"
    else:
        lim = shakedown_limits(m, contact, material)
        extra = []
        shape_text = "circle" if contact == "point" else "line contact"
    top = max(8.0, float(np.nanmax(load)) * 1.1 if load.size else 8.0)
    el, es = lim["elastic"], lim["elastic_shakedown"]
    rat = np.minimum(np.maximum(lim["ratchetting"], es), top)
    ax.fill_between(m, 0, el, color="tab:green", alpha=0.15, lw=0)
    ax.fill_between(m, el, es, color="gold", alpha=0.25, lw=0)
    ax.fill_between(m, es, rat, color="tab:orange", alpha=0.2, lw=0)
    ax.fill_between(m, rat, top, color="tab:red", alpha=0.15, lw=0)
    ax.plot(m, el, "k:", label="elastic limit")
    ax.plot(m, es, "k--", label=f"elastic shakedown limit, {shape_text}")
    for r, style in zip(extra, ("-.", (0, (1, 3)))):
        ax.plot(m, shakedown_limits(m, contact, material, np.full(m.shape, r))["elastic_shakedown"], color="0.4",
                ls=style, lw=0.9, label=f"elastic shakedown limit, a/b = {r:.2f}")
    ax.plot(m[1:], lim["ratchetting"][1:], "k-", label="ratchetting limit (surface, 1/mu)")
    if kinds is None:
        ax.plot(mu, load, ".", ms=3, label="working points")
    else:
        from vtsim.post.spectra import KIND_NAMES

        for k in np.unique(kinds):
            sel = np.asarray(kinds) == k
            ax.plot(mu[sel], load[sel], ".", ms=3, label=KIND_NAMES.get(int(k), str(k)))
    ax.set_ylim(0, top)
    ax.set_xlim(0, 0.6)
    ax.text(0.03, 1.0, "elastic", fontsize=8)
    ax.text(0.5, 0.9 * top, "ratchetting", fontsize=8)
    ax.text(0.03, 0.9 * top, "plastic shakedown", fontsize=8)
    ax.set_title(f"shakedown map: {material} material", fontsize=9)
    ax.set_xlabel("traction coefficient  F_t / F_n")
    ax.set_ylabel("p0 / k")
    ax.legend(fontsize=7, loc="center right")
    return _finish(fig, path)


def plot_ratchetting(rmap, path=None, wheel=None, profile=None):
    """Probability, mean intensity and log10 life over the rail section (Beretta et al. (2005), Figs. 11-12).

    Without ``profile`` the maps are drawn over (position on the profile, depth). With a rail profile ``(y, z)``
    (m, ``z`` upwards) or a :class:`~vtsim.post.section.RailSection` they are drawn in the physical cross-section
    as Beretta et al. draw them: every map cell is the quadrilateral it covers below the surface, its depth
    measured along the inward normal; the axes are limited to the part of the head the map covers. An arc-length
    map (``rmap.coordinate == "arc"``) is placed by arc length along the profile, a lateral map by ``y``.
    """
    from vtsim.post.section import RailSection

    plt = _plt()
    wheels = list(rmap.probability)
    w = wheel or wheels[0]
    arc = getattr(rmap, "coordinate", "lateral") == "arc"
    prob = rmap.probability[w]
    inten = np.where(prob > 0, rmap.intensity[w], np.nan)
    life = np.where(np.isfinite(rmap.cycles), np.log10(rmap.cycles), np.nan)
    if profile is None:
        fig, axes = plt.subplots(3, 1, figsize=(6, 7), sharex=True)
    else:
        sec = profile if isinstance(profile, RailSection) else RailSection.from_curve(profile[0], profile[1])

        def edges(c):
            c = np.asarray(c, dtype=float)
            mid = 0.5 * (c[1:] + c[:-1])
            return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]]) if c.size > 1 else \
                np.array([c[0] - 1e-4, c[0] + 1e-4])

        s_edges = edges(rmap.lateral) if arc else sec.arc_length(edges(rmap.lateral))
        # depth edges: halfway between the nodes (geometrically for a geometric grid), the top one on the surface
        d = np.asarray(rmap.depth, dtype=float)
        d_edges = np.concatenate([[0.0], np.sqrt(d[1:] * d[:-1]) if np.all(d > 0) else 0.5 * (d[1:] + d[:-1]),
                                  [d[-1] * (d[-1] / d[-2]) ** 0.5 if d.size > 1 and d[-2] > 0 else d[-1]]])
        ys, zs = sec.below(s_edges, d_edges)
        # zoom on the cells that ratchet (a flange zone is about a millimetre deep on a 70 mm head), with a margin
        hit = np.isfinite(rmap.cycles) | (prob > 0)
        if not hit.any():
            hit = np.ones_like(hit)
        cy = np.stack([ys[:-1, :-1], ys[1:, :-1], ys[:-1, 1:], ys[1:, 1:]])[:, hit]
        cz = np.stack([zs[:-1, :-1], zs[1:, :-1], zs[:-1, 1:], zs[1:, 1:]])[:, hit]
        pad = max(1.5e-3, 0.3 * max(np.ptp(cy), np.ptp(cz)))
        ylim = (cy.min() - pad, cy.max() + pad)
        zlim = (cz.min() - pad, cz.max() + pad)
        keep = (sec.y >= ylim[0] - pad) & (sec.y <= ylim[1] + pad)
        wide = (ylim[1] - ylim[0]) > (zlim[1] - zlim[0])
        fig, axes = plt.subplots(3, 1, figsize=(6, 8)) if wide else plt.subplots(1, 3, figsize=(11, 5))
    for ax, data, label in ((axes[0], prob, f"p(y,z) {w}"),
                            (axes[1], inten, f"<tau/k_eff> {w}"), (axes[2], life, "log10 N (all wheels)")):
        if profile is None:
            x = rmap.lateral * 1e3
            im = ax.pcolormesh(x, rmap.depth * 1e3, data, shading="nearest")
            ax.invert_yaxis()
            ax.set_ylabel("depth (mm)")
        else:
            im = ax.pcolormesh(ys * 1e3, zs * 1e3, data, shading="flat")
            ax.plot(sec.y[keep] * 1e3, sec.z[keep] * 1e3, "k-", lw=0.8)
            ax.set_xlim(ylim[0] * 1e3, ylim[1] * 1e3)
            ax.set_ylim(zlim[0] * 1e3, zlim[1] * 1e3)
            ax.set_aspect("equal")
            ax.set_xlabel("y (mm, towards the field side)")
            ax.set_ylabel("z (mm)")
        fig.colorbar(im, ax=ax, label=label)
    if profile is None:
        axes[2].set_xlabel("arc length along the rail profile (mm)" if arc else
                           "lateral position on the rail profile (mm)")
    return _finish(fig, path)


def _length_unit(value):
    """(factor, name) to show lengths of magnitude ``value`` (m) in nm, um or mm."""
    v = float(value)
    return (1e9, "nm") if v < 1e-6 else (1e6, "um") if v < 1e-3 else (1e3, "mm")


def plot_wear_profile(lateral, depth, profile=None, path=None, *, arc_length: bool = False, parts=None,
                      what: str = "wear depth"):
    """Wear depth over the rail profile (Beretta et al. (2005), Fig. 13), readable on tread and flange together.

    Top: the depth on a logarithmic axis (a flange band wears tens of times faster than the tread), with the share
    of each part (``parts``, e.g. tread and flange contacts) as lines. Bottom, when ``profile`` is given: the rail
    section with the worn surface drawn inside it, the depth magnified normal to the surface (factor in the legend).

    Parameters
    ----------
    lateral : array_like, m
        Grid: the lateral coordinate of the profile, or its arc length when ``arc_length`` is True.
    depth : array_like, m
        Depth normal to the surface at the grid points (per passage, per MGT or after a horizon: see ``what``).
    profile : (array_like, array_like) or RailSection, optional, m
        Rail profile ``(y, z)`` (``z`` up) or a :class:`~vtsim.post.section.RailSection`.
    path : path-like, optional
    arc_length : bool
        True: ``lateral`` is the arc length along ``profile`` (0 at ``y = 0``).
    parts : dict of str to array_like, optional
        Depths (m) on the same grid that add up to ``depth`` (e.g. ``{"tread": ..., "flange": ...}``).
    what : str
        Label of the quantity, e.g. ``"wear per passage"``.
    """
    from vtsim.post.section import RailSection

    plt = _plt()
    grid = np.asarray(lateral, dtype=float)
    d = np.asarray(depth, dtype=float)
    positive_d = d[d > 0]
    fac, unit = _length_unit(positive_d.max() if positive_d.size else 1e-9)
    n_ax = 2 if profile is not None else 1
    fig, axes = plt.subplots(n_ax, 1, figsize=(6.5, 3.6 * n_ax), squeeze=False)
    ax = axes[0, 0]
    x = grid * 1e3
    width = float(np.median(np.diff(x))) if x.size > 1 else 0.25
    ax.bar(x, np.where(d > 0, d * fac, np.nan), width=width, color="tab:red", alpha=0.5, label="all contacts")
    for name, part in (parts or {}).items():
        ax.step(x, np.where(np.asarray(part) > 0, np.asarray(part) * fac, np.nan), where="mid", lw=1.0, label=name)
    if positive_d.size:
        ax.set_yscale("log")
        ax.set_ylim(positive_d.min() * fac * 0.5, positive_d.max() * fac * 2.0)
    ax.set_xlabel("arc length along the rail profile (mm)" if arc_length else
                  "lateral position on the rail profile (mm)")
    ax.set_ylabel(f"{what} ({unit})")
    ax.legend(fontsize=7)
    if profile is not None:
        sec = profile if isinstance(profile, RailSection) else RailSection.from_curve(profile[0], profile[1])
        s = grid if arc_length else sec.arc_length(grid)
        ax2 = axes[1, 0]
        keep = (sec.s >= s.min() - 10e-3) & (sec.s <= s.max() + 10e-3)
        ax2.plot(sec.y[keep] * 1e3, sec.z[keep] * 1e3, "k-", lw=0.8, label="profile")
        y0, z0 = sec.point(s)
        ny, nz = sec.inward_normal(s)
        # each part magnified on its own, so that its deepest point is drawn 2 mm inside the surface: a flange band
        # wearing 50 times faster than the tread would otherwise leave the tread on the profile line
        curves = {name: np.asarray(part, dtype=float) for name, part in (parts or {}).items()} or {"all": d}
        for name, part in curves.items():
            if not np.any(part > 0):
                continue
            mag = 2e-3 / part.max()
            on = part > 0
            ax2.plot((y0 + mag * part * ny)[on] * 1e3, (z0 + mag * part * nz)[on] * 1e3, "-", lw=1.0,
                     label=f"worn surface ({name}), depth x {mag:.3g}")
        ax2.set_aspect("equal")
        ax2.set_xlabel("y (mm, towards the field side)")
        ax2.set_ylabel("z (mm)")
        ax2.legend(fontsize=7)
    return _finish(fig, path)


def plot_per_wheel(position, series, ylabel: str, xlabel: str = "track position (m)", path=None,
                   marker: str | None = None, zero: bool = False):
    """A per-wheel quantity (T gamma, TFI, FI_surf) along the track, one panel per rail.

    Parameters
    ----------
    position : array_like, m
        Track position of each step (the axis, :func:`vtsim.post.position.track_position`).
    series : dict
        ``{(wheel, kind): values}``: ``wheel`` a label such as ``"ws1.left"``, ``kind`` 0 tread, 1 flange,
        2 flange back, -1 for the wheel as a whole, or a text naming a second quantity of the wheel (drawn dotted);
        ``values`` per step, NaN where the wheel has no such contact.
        A wheelset keeps its colour on both rails; the contact type is the line style.
    ylabel, xlabel : str
        Axis labels (the x label should say whose track position it is).
    marker : str, optional
        Matplotlib marker for sparse series (saved patch steps).
    zero : bool
        Draw the zero line (FI_surf: above zero is surface RCF).
    """
    from vtsim.post.spectra import KIND_NAMES

    plt = _plt()
    rails = sorted({w.rsplit(".", 1)[-1] for w, _ in series}) or ["rail"]
    wheelsets = sorted({w.rsplit(".", 1)[0] for w, _ in series})
    colours = {ws: f"C{i % 10}" for i, ws in enumerate(wheelsets)}
    styles = {-1: "-", 0: "-", 1: "--", 2: ":"}
    fig, axes = plt.subplots(len(rails), 1, figsize=(7, 2.6 * len(rails) + 0.6), sharex=True, squeeze=False)
    x = np.asarray(position, dtype=float)
    for ax, rail in zip(axes[:, 0], rails):
        for (w, k), v in series.items():
            if w.rsplit(".", 1)[-1] != rail:
                continue
            ws = w.rsplit(".", 1)[0]
            label = ws if k == -1 else f"{ws} {k if isinstance(k, str) else KIND_NAMES.get(k, str(k))}"
            style = ":" if isinstance(k, str) else styles.get(k, "-")
            ax.plot(x, np.asarray(v, dtype=float), style, color=colours[ws], lw=0.9, label=label,
                    marker=marker, ms=3)
        if zero:
            ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(f"{rail} rail", fontsize=9)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.legend(fontsize=7, ncol=2)
    axes[-1, 0].set_xlabel(xlabel)
    return _finish(fig, path)


def plot_temperature(patches, temperature, index: int = 0, base: float = 0.0, path=None, title=None):
    """Surface temperature of one patch, with the 727 C WEL contour (Scott et al. (2014), Section 4).

    ``temperature`` is drawn as ``base + temperature`` (C): a ``ContactTemperature.surface`` with ``base = 0``, or
    a flash-temperature rise with the bulk temperature as ``base``.
    """
    from vtsim.post.temperature import WEL_TEMPERATURE

    plt = _plt()
    fig, ax = plt.subplots(figsize=(5.5, 4.5))
    x = np.asarray(patches.x)[index] * 1e3
    y = np.asarray(patches.y)[index] * 1e3
    t = base + np.asarray(temperature)[index]
    mesh = ax.pcolormesh(x, y, t, shading="nearest")
    fig.colorbar(mesh, ax=ax, label="surface temperature (C)")
    if np.nanmax(t) > WEL_TEMPERATURE and t.shape[0] > 1 and t.shape[1] > 1:
        ax.contour(x, y, t, levels=[WEL_TEMPERATURE], colors="w")
    if title:
        ax.set_title(title, fontsize=9)
    ax.set_xlabel("x (mm, rolling direction)")
    ax.set_ylabel("y (mm)")
    ax.set_aspect("equal")
    return _finish(fig, path)


def plot_traction_event(analysis, path=None, position=None, steps=None, title: str = ""):
    """Traction and re-adhesion against time: the quantities of :func:`vtsim.post.traction.traction_analysis`.

    Stacked panels: demanded / applied / achieved tractive effort per driven wheelset (and the effort the wheelset
    receives through a modelled drivetrain, a friction brake's effort where recorded); creep speed and filtered
    creep with the creep limit; controller level; T-gamma and q0 of the contacts of the driven wheelsets; their
    peak tangential stress (solid: closed form, markers: stored patch distributions); the friction coefficient
    where known. Re-adhesion events are marked with their time and track position.

    Parameters
    ----------
    analysis : TractionAnalysis
    path : str or Path, optional
        Where to save the figure.
    position : TrackPosition, optional
        Track position for the upper time axis (:func:`vtsim.post.position.track_position`); drawn when it grows
        with time.
    steps : array of bool, optional
        Output steps to draw (a stretch of track); default all.
    title : str
    """
    from vtsim.post.traction import SOURCE_PATCH

    plt = _plt()
    t_all = np.asarray(analysis.time, dtype=float)
    sel = np.ones(t_all.size, bool) if steps is None else np.asarray(steps, bool)
    t = t_all[sel]
    wheelsets = analysis.wheelsets
    colours = {w.label: f"C{i % 10}" for i, w in enumerate(wheelsets)}
    has_friction = any(w.friction is not None for w in wheelsets)
    n_panels = 7 if has_friction else 6
    fig, axes = plt.subplots(n_panels, 1, figsize=(8, 1.9 * n_panels + 0.8), sharex=True)
    kmh = 3.6
    ax = axes[0]
    for w in wheelsets:
        c = colours[w.label]
        ax.plot(t, w.demand[sel] / 1e3, ":", color=c, lw=1.0, label=f"{w.label} demanded")
        ax.plot(t, w.applied[sel] / 1e3, "--", color=c, lw=1.0, label=f"{w.label} applied (torque / r)")
        if "coupling_torque" in w.extra:
            ax.plot(t, w.received[sel] / 1e3, "-.", color=c, lw=1.0,
                    label=f"{w.label} received (coupling torque / r)")
        if "brake_torque" in w.extra:
            ax.plot(t, w.extra["brake_torque"][sel] / analysis.radius / 1e3, color=c, lw=0.8, alpha=0.5,
                    label=f"{w.label} brake (brake torque / r)")
        ax.plot(t, w.achieved[sel] / 1e3, "-", color=c, lw=1.2, label=f"{w.label} achieved (creep forces)")
    ax.set_ylabel("tractive effort\n(kN)", fontsize=8)
    ax.legend(fontsize=6, ncol=2, loc="best")
    ax = axes[1]
    for w in wheelsets:
        c = colours[w.label]
        ax.plot(t, w.creep_speed[sel] * kmh, "-", color=c, lw=0.7, alpha=0.6, label=f"{w.label} creep speed")
        ax.plot(t, w.creep_filtered[sel] * kmh, "-", color=c, lw=1.2, label=f"{w.label} filtered creep")
        if np.isfinite(w.creep_limit):
            ax.axhline(w.creep_limit * kmh, color=c, ls="--", lw=0.8, label=f"{w.label} creep limit")
    ax.set_ylabel("creep speed\n(km/h)", fontsize=8)
    ax.legend(fontsize=6, ncol=2, loc="best")
    ax = axes[2]
    for w in wheelsets:
        ax.plot(t, w.level[sel], color=colours[w.label], lw=1.2, label=w.label)
    ax.set_ylabel("controller level\n(-)", fontsize=8)
    ax.set_ylim(-0.05, 1.05)
    ax.legend(fontsize=6, ncol=4, loc="best")
    ct = analysis.contacts
    styles = ("-", "--", ":", "-.")

    def contact_lines(ax, values, scale, ylabel, mark_patch=False):
        seen = {}
        for j, lab in enumerate(ct.labels):
            c = colours.get(ct.wheelset[j], "k")
            k = seen.setdefault(ct.wheelset[j], [0])
            style = styles[k[0] % len(styles)]
            k[0] += 1
            act = ct.active[sel, j]
            y = np.where(act, values[sel, j] * scale, np.nan)
            ax.plot(t, y, style, color=c, lw=1.0, label=lab)
            if mark_patch:
                stored = act & (ct.peak_source[sel, j] == SOURCE_PATCH)
                if stored.any():
                    ax.plot(t[stored], y[stored], "o", color=c, ms=3, mfc="none",
                            label=f"{lab} (stored patch)")
        ax.set_ylabel(ylabel, fontsize=8)
        ax.legend(fontsize=6, ncol=3, loc="best")

    contact_lines(axes[3], ct.tgamma, 1.0, "T gamma\n(N)")
    contact_lines(axes[4], ct.q0, 1e-6, "q0 = T gamma V / (pi a b)\n(W/mm^2)")
    closed = np.where(ct.peak_source == SOURCE_PATCH, ct.closed_form_stress, ct.peak_stress)
    contact_lines(axes[5], closed, 1e-6, "peak tangential\nstress (MPa)")
    if (ct.peak_source == SOURCE_PATCH).any():
        for j, lab in enumerate(ct.labels):
            stored = sel & (ct.peak_source[:, j] == SOURCE_PATCH)
            if stored.any():
                axes[5].plot(t_all[stored], ct.peak_stress[stored, j] * 1e-6, "o", color=colours.get(ct.wheelset[j]),
                             ms=3, mfc="none", label=f"{lab} stored patch")
        axes[5].legend(fontsize=6, ncol=3, loc="best")
    axes[5].set_title("lines: closed form (Hertz ellipse, Carter's bound mu p0); circles: stored patch distributions",
                      fontsize=7)
    if has_friction:
        ax = axes[6]
        for w in wheelsets:
            if w.friction is not None:
                ax.plot(t, w.friction[sel], color=colours[w.label], lw=1.2, label=f"{w.label} ({w.friction_source})")
        ax.set_ylabel("friction\ncoefficient (-)", fontsize=8)
        ax.legend(fontsize=6, ncol=2, loc="best")
    for e in analysis.events:
        if not sel[e.index]:
            continue
        for ax in axes:
            ax.axvline(e.time, color=colours.get(e.wheelset, "k"), lw=0.7, ls=(0, (4, 3)))
        axes[0].annotate(f"{e.wheelset} re-adhesion\nt = {e.time:.3f} s, s = {e.position:.2f} m",
                         (e.time, 0.0), xycoords=("data", "axes fraction"), fontsize=6, va="bottom", ha="left",
                         xytext=(3, 3), textcoords="offset points")
    axes[-1].set_xlabel("time (s)")
    if position is not None and t.size > 1:
        s = np.asarray(position.s, dtype=float)[sel]
        if np.all(np.diff(s) > 0) and np.all(np.diff(t) > 0):
            def along(x, xp, fp):        # linear, extrapolated beyond the ends (tick positions outside the data)
                x = np.asarray(x, dtype=float)
                lo = fp[0] + (x - xp[0]) * (fp[1] - fp[0]) / (xp[1] - xp[0])
                hi = fp[-1] + (x - xp[-1]) * (fp[-1] - fp[-2]) / (xp[-1] - xp[-2])
                return np.where(x < xp[0], lo, np.where(x > xp[-1], hi, np.interp(x, xp, fp)))

            top = axes[0].secondary_xaxis("top", functions=(lambda x: along(x, t, s), lambda y: along(y, s, t)))
            top.set_xlabel(position.label, fontsize=8)
    if title:
        fig.suptitle(title, fontsize=9)
    return _finish(fig, path)


__all__ = ["plot_exceedance", "plot_load_spectrum", "plot_joint", "plot_shakedown", "plot_ratchetting",
           "plot_wear_profile", "plot_per_wheel", "plot_temperature", "plot_traction_event"]
