"""Speed of flexible track against rigid track, in one process.

Runs the main job's metro car (examples/metro_curve_R400.toml) for ``--duration`` simulated seconds on

* rigid track (the baseline),
* the floating slab track of the same paper (examples/metro_curve_R400_slab.toml),
* the ballasted track ballast_uic54 (the same scenario with ``track = "ballast_uic54"``),

and the slab track again with windows of other margins (how the cost grows with the modelled track length); with
``--curve``, also rigid and slab track on the main job's R = 400 m circle reached after a 14 m tangent and a 20 m
transition (the main job's first 3 s are tangent; in the circle the flanging wheelsets load the rails laterally
and roll them), its ratio against rigid track on the same layout. It reports for each: wall seconds per simulated second of the solve and of the whole run (with the track's
factorisation and the recording), force evaluations and Jacobians per simulated second, the window's size (m and
DOFs, of them the rail DOFs the wheels reach), and the ratio of the solve time to the rigid track's. A short warm-up
run of each case first loads (or compiles) the numba kernels.

With ``--main-job N`` it also runs the whole main job on rigid and on slab track (their shipped examples, 18 s
each), alternated N times, and prints the ratio of each pair.

Run:  python benchmarks/bench_flexible_track.py [--duration 1] [--margins 4,20,40] [--curve 4] [--main-job 2]
"""
from __future__ import annotations

import argparse
import os
import time


def cases(margins, curve):
    from vtsim.engine.assemble import TrackWindow
    from vtsim.params import load_scenario

    rigid = load_scenario("metro_curve_R400")
    slab = load_scenario("metro_curve_R400_slab")
    ballast = _with_track(rigid, "ballast_uic54")
    out = [("rigid", rigid, None, None), ("slab", slab, None, None), ("ballast", ballast, None, None)]
    out += [(f"slab, margins {m:g} m", slab, TrackWindow(margin_behind=m, margin_ahead=m), None) for m in margins]
    if curve:
        out += [("rigid, curve", _with_track(rigid, "rigid_cn60", short_curve=True), None, curve),
                ("slab, curve", _with_track(slab, "slab_floating", short_curve=True), None, curve)]
    return out


_SHORT_CURVE = """
[layout]
direction = "left"
sections = [{ kind = "tangent", length = "14 m" }, { kind = "transition", length = "20 m" },
            { kind = "curve", length = "150 m", radius = "400 m", cant = "105 mm" },
            { kind = "transition", length = "45 m" }, { kind = "tangent", length = "100 m" }]
"""


def _with_track(scenario, track, short_curve=False):
    """The scenario on another track set, or on the R = 400 m circle after a short tangent and transition
    (written next to a temporary copy of the scenario file)."""
    import re
    import tempfile
    from pathlib import Path

    from vtsim.params import load_scenario

    text = Path(scenario.path).read_text()
    text = re.sub(r'^track = "[^"]*"', f'track = "{track}"', text, flags=re.M)
    if short_curve:
        text = re.sub(r'^layout = "curves_yang2022:R400".*$', "", text, flags=re.M) + _SHORT_CURVE
    folder = Path(tempfile.mkdtemp())
    path = folder / Path(scenario.path).name
    path.write_text(text)
    os.environ["VTSIM_PATH"] = os.pathsep.join([str(Path(scenario.path).parent), os.environ.get("VTSIM_PATH", "")])
    return load_scenario(path)


def main(argv=None):
    from vtsim.simulation import simulate

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="simulated seconds per case")
    parser.add_argument("--margins", default="4,20,40", help="slab window margins to compare, m")
    parser.add_argument("--curve", type=float, default=0.0,
                        help="simulated seconds of the rigid and slab cases that run into the circle (0: none)")
    parser.add_argument("--main-job", type=int, default=0, metavar="PAIRS",
                        help="also the whole main job on slab and on rigid track, alternated this many times")
    args = parser.parse_args(argv)
    margins = [float(m) for m in args.margins.split(",") if m]
    print(f"load average before: {os.getloadavg()[0]:.2f}")
    rows = []
    base = base_curve = None
    for name, scenario, window, duration in cases(margins, args.curve):
        t0 = time.perf_counter()
        simulate(scenario, duration=0.01, window=window)
        warm = time.perf_counter() - t0
        t0 = time.perf_counter()
        r = simulate(scenario, duration=duration or args.duration, window=window)
        whole = time.perf_counter() - t0
        m = r.metadata
        if m["status"] != "completed":
            print(f"{name}: {m['status']}: {m['failure']}")
        sim_t = max(m["simulated_time"], 1e-9)
        solve = m["solve_wall_time"] / sim_t
        if duration:   # the curve cases against rigid track on the same layout
            base_curve = solve if base_curve is None else base_curve
        else:
            base = solve if base is None else base
        tw = m.get("track_window") or {}
        rows.append((name, solve, whole / sim_t, m["force_evaluations"] / sim_t, m["jacobian_evaluations"] / sim_t,
                     tw.get("length", 0.0), tw.get("dof", 0), tw.get("coupled_dof", 0),
                     solve / (base_curve if duration else base), warm))
    print(f"{'case':24s} {'solve s/s':>10s} {'whole s/s':>10s} {'evals/s':>9s} {'jac/s':>7s} {'window m':>9s} "
          f"{'DOF':>6s} {'reached':>8s} {'x rigid':>8s} {'warm-up s':>10s}")
    for row in rows:
        print(f"{row[0]:24s} {row[1]:10.2f} {row[2]:10.2f} {row[3]:9.0f} {row[4]:7.0f} {row[5]:9.1f} {row[6]:6d} "
              f"{row[7]:8d} {row[8]:8.2f} {row[9]:10.1f}")
    if args.main_job:
        main_job(args.main_job)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


def main_job(pairs):
    """The whole main job (examples/metro_curve_R400.toml, 18 s) on rigid track and on the slab track
    (examples/metro_curve_R400_slab.toml), alternated ``pairs`` times: solve seconds per simulated second and the
    ratio of each pair, so that a change of the machine's load between the two runs of a pair shows."""
    from vtsim.params import load_scenario
    from vtsim.simulation import simulate

    names = ("metro_curve_R400", "metro_curve_R400_slab")
    for name in names:      # warm-up: the kernels and the contact tables
        simulate(load_scenario(name), duration=0.01)
    print(f"{'main job':24s} {'solve s/s':>10s} {'evals/s':>9s} {'jac/s':>7s} {'status':>10s}")
    for _ in range(pairs):
        solve = {}
        for name in names:
            r = simulate(load_scenario(name))
            m = r.metadata
            sim_t = max(m["simulated_time"], 1e-9)
            solve[name] = m["solve_wall_time"] / sim_t
            print(f"{name:24s} {solve[name]:10.2f} {m['force_evaluations'] / sim_t:9.0f} "
                  f"{m['jacobian_evaluations'] / sim_t:7.0f} {m['status']:>10s}  ({sim_t:.1f} s simulated)")
        print(f"{'slab / rigid':24s} {solve[names[1]] / solve[names[0]]:10.2f}")


if __name__ == "__main__":
    main()
