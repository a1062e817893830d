"""``vtsim study report``: the standard comparison plots of a study, from its ``summary.csv``.

* ``index_vs_radius.png``: TFI, the raw energy index (integral of WI), T gamma and Y/Q of the leading bogie's
  wheels on the outer and inner rail against the curve radius, dry and lubricated;
* ``dry_vs_lubricated.png``: bars of the outer and inner wheels' TFI and energy index, dry against lubricated, per
  curve;
* ``lubricant_friction_sweep.png``: the same indices against the gauge-corner friction, per curve that has
  several values, the dry run as a dashed line;
* ``trends.csv``: the numbers behind them (per curve, wheel and rail: dry, lubricated, their ratio);
* for a study with ``[traffic]``: ``spectra_Q.png``, ``spectra_Y.png`` (load cycles exceeding each level per
  rail), ``spectra_position_pressure.png`` (contact cycles by position on the rail profile and peak pressure),
  ``life_map.png`` (ratchetting life in years over the rail's lateral position and depth) and ``spectra.npz``.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

__all__ = ["report", "read_summary"]

#: Indices compared, as (column suffix, axis label).
INDICES = (("TFI_mean_N", "TFI (N), mean over the circle"), ("EI_mean_N", "energy index, integral of WI (N)"),
           ("tgamma_mean_N", "T gamma (N), mean"), ("YQ_max_abs", "max |Y/Q|"))


def read_summary(path) -> list[dict]:
    """The rows of a ``summary.csv`` with numbers as floats (empty cells: NaN)."""
    rows = []
    with open(path, newline="") as f:
        for raw in csv.DictReader(f):
            row = {}
            for k, v in raw.items():
                try:
                    row[k] = float(v) if v not in ("", None) else math.nan
                except ValueError:
                    row[k] = v
            rows.append(row)
    return rows


def _wheel(row, wheelset: str, role: str) -> str | None:
    outer = row.get("outer_rail")
    if not isinstance(outer, str) or outer not in ("left", "right"):
        return None
    side = outer if role == "outer" else ("left" if outer == "right" else "right")
    return f"{wheelset}.{side}"


def _value(row, wheelset, role, index):
    w = _wheel(row, wheelset, role)
    v = row.get(f"{w}.{index}") if w else None
    return float(v) if isinstance(v, float) else math.nan


def _lubricated(row) -> bool:
    mu = row.get("gauge_corner_mu")
    return isinstance(mu, float) and not math.isnan(mu)


def _groups(rows):
    """(dry rows, lubricated rows at the most common lubricant friction, that friction)."""
    ok = [r for r in rows if r.get("status") == "completed" and isinstance(r.get("radius_m"), float)]
    dry = [r for r in ok if not _lubricated(r)]
    lub = [r for r in ok if _lubricated(r)]
    mus = [r["gauge_corner_mu"] for r in lub]
    mu = max(set(mus), key=mus.count) if mus else None
    return ok, dry, [r for r in lub if r["gauge_corner_mu"] == mu], mu


def _by_radius(rows):
    out = {}
    for r in rows:
        out.setdefault(r["radius_m"], r)
    return dict(sorted(out.items()))


def report(study) -> list[str]:
    """Draw the study's comparison plots (and a traffic study's spectra) into its folder; returns what it wrote."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(study.folder)
    path = folder / "summary.csv"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no summary yet; run 'vtsim study run {study.path}' first")
    rows = read_summary(path)
    out = [f"{len(rows)} runs in {path}"]
    ok, dry, lub, mu = _groups(rows)
    wheelsets = ("ws1", "ws2")
    radii = sorted({r["radius_m"] for r in ok if math.isfinite(r["radius_m"])})
    if len(radii) >= 2:
        fig, axes = plt.subplots(2, 2, figsize=(11, 8), constrained_layout=True)
        for ax, (index, label) in zip(axes.flat, INDICES):
            for group, name, style in ((dry, "dry", "-"), (lub, f"lubricated {mu}", "--")):
                table = _by_radius(group)
                if not table:
                    continue
                for ws in wheelsets:
                    for role, marker in (("outer", "o"), ("inner", "s")):
                        ys = [_value(r, ws, role, index) for r in table.values()]
                        if all(math.isnan(y) for y in ys):
                            continue
                        ax.plot(list(table), ys, style, marker=marker, ms=4,
                                label=f"{ws} {role} rail, {name}")
            ax.set_xlabel("curve radius (m)")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes.flat[0].legend(fontsize=7)
        fig.suptitle(f"{study.title or study.name}: indices against radius (leading bogie)")
        fig.savefig(folder / "index_vs_radius.png", dpi=120)
        plt.close(fig)
        out.append(f"wrote {folder / 'index_vs_radius.png'}")
    trend_rows = []
    d_by, l_by = _by_radius(dry), _by_radius(lub)
    both = [R for R in d_by if R in l_by]
    for R in sorted(set(d_by) | set(l_by)):
        for ws in wheelsets:
            for role in ("outer", "inner"):
                for index, _ in INDICES:
                    dv = _value(d_by[R], ws, role, index) if R in d_by else math.nan
                    lv = _value(l_by[R], ws, role, index) if R in l_by else math.nan
                    trend_rows.append({"radius_m": R, "wheel": f"{ws} {role}", "index": index, "dry": dv,
                                       f"lubricated_{mu}": lv,
                                       "ratio": lv / dv if dv and not math.isnan(dv) else math.nan})
    if both:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), constrained_layout=True)
        x = np.arange(len(both))
        for ax, index in zip(axes, ("TFI_mean_N", "EI_mean_N")):
            for k, (role, group, name) in enumerate((("outer", d_by, "dry"), ("outer", l_by, "lub"),
                                                     ("inner", d_by, "dry"), ("inner", l_by, "lub"))):
                vals = [_value(group[R], "ws1", role, index) for R in both]
                ax.bar(x + (k - 1.5) * 0.2, vals, 0.2, label=f"ws1 {role} rail, {name}")
            ax.set_xticks(x, [f"R{R:g}" for R in both])
            ax.set_ylabel(dict(INDICES)[index])
            ax.grid(alpha=0.3, axis="y")
        axes[0].legend(fontsize=8)
        fig.suptitle(f"dry against lubricated (gauge-corner mu {mu}), leading wheelset")
        fig.savefig(folder / "dry_vs_lubricated.png", dpi=120)
        plt.close(fig)
        out.append(f"wrote {folder / 'dry_vs_lubricated.png'}")
    sweeps = {}
    for r in ok:
        if _lubricated(r):
            sweeps.setdefault(r["radius_m"], []).append(r)
    sweeps = {R: sorted(v, key=lambda r: r["gauge_corner_mu"]) for R, v in sweeps.items() if len(v) >= 2}
    if sweeps:
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.5), constrained_layout=True)
        for ax, index in zip(axes, ("TFI_mean_N", "EI_mean_N")):
            for R, group in sorted(sweeps.items()):
                mus = [r["gauge_corner_mu"] for r in group]
                for role, style in (("outer", "-o"), ("inner", "--s")):
                    line, = ax.plot(mus, [_value(r, "ws1", role, index) for r in group], style, ms=4,
                                    label=f"R{R:g} ws1 {role}")
                    if R in d_by:
                        ax.axhline(_value(d_by[R], "ws1", role, index), color=line.get_color(), ls=":", lw=1)
                for r in group:
                    trend_rows.append({"radius_m": R, "wheel": "ws1 outer", "index": f"{index} at mu "
                                       f"{r['gauge_corner_mu']:g}", "dry": _value(d_by[R], "ws1", "outer", index)
                                       if R in d_by else math.nan, f"lubricated_{mu}": _value(r, "ws1", "outer",
                                                                                               index),
                                       "ratio": math.nan})
            ax.set_xlabel("gauge-corner friction coefficient")
            ax.set_ylabel(dict(INDICES)[index])
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        fig.suptitle("sweep of the lubricant friction (dotted: dry)")
        fig.savefig(folder / "lubricant_friction_sweep.png", dpi=120)
        plt.close(fig)
        out.append(f"wrote {folder / 'lubricant_friction_sweep.png'}")
    if trend_rows and (len(radii) >= 2 or both or sweeps):
        with open(folder / "trends.csv", "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(dict.fromkeys(k for r in trend_rows for k in r)), restval="")
            w.writeheader()
            w.writerows(trend_rows)
        out.append(f"wrote {folder / 'trends.csv'}")
    if study.traffic is not None:
        out += _traffic_report(study, folder, plt)
    return out


def _traffic_report(study, folder, plt) -> list[str]:
    from vtsim.study.runner import read_records
    from vtsim.study.traffic import traffic_spectra

    spec = traffic_spectra(study, read_records(folder))
    lines = [f"traffic: {spec.passages:.6g} passages from {spec.runs} runs"
             + ("" if spec.runs == len(study.cases) else
                f" of {len(study.cases)} (the finished runs stand for the whole traffic: run the rest)")]
    arrays = {"q_levels": spec.q_levels, "y_levels": spec.y_levels, "position_bins": spec.position_bins,
              "pressure_bins": spec.pressure_bins, "passages": spec.passages}
    for name, levels, cycles, unit in (("Q", spec.q_levels, spec.q_cycles, "Q (kN)"),
                                       ("Y", spec.y_levels, spec.y_cycles, "|Y| (kN)")):
        fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
        for rail, cyc in sorted(cycles.items()):
            ax.semilogx(np.maximum(cyc, 1e-3), levels / 1e3, label=f"{rail} rail ({spec.wheels[rail]} wheels)")
            arrays[f"{name}_cycles.{rail}"] = cyc
        ax.set_xlabel(f"load cycles exceeding the level in {study.traffic.years:g} years")
        ax.set_ylabel(unit)
        ax.set_xlim(left=1.0)
        ax.grid(alpha=0.3, which="both")
        ax.legend()
        fig.savefig(folder / f"spectra_{name}.png", dpi=120)
        plt.close(fig)
        lines.append(f"wrote {folder / f'spectra_{name}.png'}")
    for rail, cyc in sorted(spec.q_cycles.items()):
        counted = spec.wheel_passages[rail]
        # the two counts are sums of weighted samples: with no wheel unloaded they differ by round-off, either way
        lines.append(f"{rail} rail: {counted:.6g} wheel passages = {spec.passages:.6g} passages x "
                     f"{counted / spec.passages:.4g} wheels (the vehicle has {spec.wheels[rail]} on this rail); "
                     f"{cyc[0]:.6g} of them with Q > 0 ({max(0.0, 100 * (1 - cyc[0] / counted)):.2f} % of the samples with "
                     "the wheel unloaded to zero)")
    rails = sorted(spec.position_pressure)
    fig, axes = plt.subplots(1, len(rails), figsize=(6 * len(rails), 4.5), constrained_layout=True, squeeze=False)
    for ax, rail in zip(axes[0], rails):
        h = spec.position_pressure[rail]
        arrays[f"position_pressure.{rail}"] = h
        im = ax.pcolormesh(spec.position_bins * 1e3, spec.pressure_bins / 1e6, np.log10(np.maximum(h.T, 1.0)),
                           shading="flat", cmap="viridis")
        fig.colorbar(im, ax=ax, label="log10 contact cycles")
        ax.set_xlabel("contact position on the rail profile (mm)")
        ax.set_ylabel("peak pressure (MPa)")
        ax.set_title(f"{rail} rail")
    fig.savefig(folder / "spectra_position_pressure.png", dpi=120)
    plt.close(fig)
    lines.append(f"wrote {folder / 'spectra_position_pressure.png'}")
    if spec.life:
        fig, axes = plt.subplots(1, len(spec.life), figsize=(6 * len(spec.life), 4), constrained_layout=True,
                                 squeeze=False)
        for ax, (rail, m) in zip(axes[0], sorted(spec.life.items())):
            years = np.where(np.isfinite(m["years"]), m["years"], np.nan)
            arrays[f"life_years.{rail}"] = m["years"]
            arrays[f"life_lateral.{rail}"], arrays[f"life_depth.{rail}"] = m["lateral"], m["depth"]
            if np.isfinite(years).any():
                im = ax.pcolormesh(m["lateral"] * 1e3, m["depth"] * 1e3, np.log10(years), shading="nearest",
                                   cmap="inferno")
                fig.colorbar(im, ax=ax, label="log10 life (years)")
                shortest = float(np.nanmin(years))
                lines.append(f"{rail} rail: shortest ratchetting life {shortest:.3g} years "
                             f"({shortest * study.traffic.passages_per_day * 365:.3g} passages)")
            else:
                lines.append(f"{rail} rail: no ratchetting (shear below k_eff everywhere)")
            ax.invert_yaxis()
            ax.set_xlabel("lateral position on the rail profile (mm)")
            ax.set_ylabel("depth below the surface (mm)")
            ax.set_title(f"{rail} rail: ratchetting life over the traffic")
        fig.savefig(folder / "life_map.png", dpi=120)
        plt.close(fig)
        lines.append(f"wrote {folder / 'life_map.png'}")
    np.savez_compressed(folder / "spectra.npz", **arrays)
    lines.append(f"wrote {folder / 'spectra.npz'}")
    return lines
