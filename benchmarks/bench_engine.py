"""Speed of the engine: the main job and the tram, by solver and contact model, in one process.

For each case it runs a scenario for ``--duration`` simulated seconds (default: the scenario's whole run) and
reports

* force evaluations per simulated second (and Jacobian evaluations of the implicit solver);
* wall seconds per simulated second of the solve (Exudyn, the force function, the recorder) and of the whole run
  as ``vtsim run`` does it (contact table, assembly and statics, solve, writing the results file; no plots);
* the share of the solve spent in the wheel–rail element, and microseconds per evaluation, also in units of one
  numpy multiply of 8 numbers measured in the same process (the machine may be shared: the ratio corrects for
  its load);
* the ratio of each case's solve and whole-run time to the baseline case (the first: the explicit RK44 at
  2.5e-4 s, the former default) run in the same process;
* one evaluation of Exudyn's right-hand side at each run's last state, by part: vtsim's force function, Exudyn's
  connectors by type, the Python callback and the bodies with their loads (:mod:`vtsim.engine.diagnostics`; not
  counted in the whole-run time).

Before the timed runs a short warm-up run of each case loads (or, the first time, compiles and caches) the numba
kernels, so that compile time is not counted; the warm-up time is printed.

Run:  python benchmarks/bench_engine.py [--duration 2] [--cases main-rk44,main-fast,...] [--out DIR]
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time

import numpy as np

#: name -> (scenario, solver preset or (solver, step), contact model "normal:tangential" or None)
CASES = {
    "main-rk44": ("metro_curve_R400", ("RK44", 2.5e-4), None),
    "main-fast": ("metro_curve_R400", "fast", None),
    "polach-fast": ("metro_curve_R400", "fast", "hertz:polach"),
    "mkp-fast": ("metro_curve_R400", "fast", "mkp_yaw:fastrip_yaw"),
    "tram-fast": ("tram_curve_R50", "fast", None),
}


def numpy_op_time(repeat: int = 200000) -> float:
    a = np.ones(8)
    t = time.perf_counter()
    for _ in range(repeat):
        a * a
    return (time.perf_counter() - t) / repeat


def scenario_for(case):
    from vtsim.params import load_scenario

    name, solver, model = CASES[case]
    sc = load_scenario(name)
    s = sc.settings
    run = s.run.replace(preset=solver, solver=None, time_step=None) if isinstance(solver, str) else \
        s.run.replace(preset=None, solver=solver[0], time_step=solver[1])
    contact = s.contact
    if model is not None:
        normal, tangential = model.split(":")
        contact = contact.replace(normal=normal, tangential=tangential)
    return sc.with_settings(run=run, contact=contact)


def run_case(sc, duration, out_dir):
    """Whole run as ``vtsim run`` without plots: returns (results, whole wall time, write time)."""
    from vtsim.simulation import save_results, simulate

    t0 = time.perf_counter()
    res = simulate(sc, duration=duration, evaluation_cost=True)
    t1 = time.perf_counter()
    path, _ = save_results(res, os.path.join(out_dir, f"{sc.name}.h5"))
    t2 = time.perf_counter()
    measuring = res.metadata.get("evaluation_cost", {}).get("wall_time", 0.0)  # not part of a run
    return res, t2 - t0 - measuring, t2 - t1, path


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=None, help="simulated seconds per case (default: whole run)")
    ap.add_argument("--cases", default=",".join(CASES), help=f"comma-separated, from {', '.join(CASES)}")
    ap.add_argument("--out", default=None, help="folder for the results files (default: a temporary one)")
    args = ap.parse_args(argv)
    import numba

    cases = args.cases.split(",")
    out_dir = args.out or tempfile.mkdtemp(prefix="vtsim-bench-")
    print(f"numba {numba.__version__}; load average {os.getloadavg()[0]:.2f} (2 shared cores)")
    rows = []
    for case in cases:
        sc = scenario_for(case)
        t0 = time.perf_counter()
        from vtsim.simulation import simulate

        simulate(sc, duration=0.01)  # warm-up: load (or compile and cache) the kernels
        print(f"{case}: warm-up run (kernel load/compile included) {time.perf_counter() - t0:.1f} s")
        res, whole, write, path = run_case(sc, args.duration, out_dir)
        rows.append((case, res, whole, write, os.path.getsize(path)))
    base = numpy_op_time()
    print(f"baseline: one numpy multiply of 8 numbers = {base * 1e6:.3f} us; load average "
          f"{os.getloadavg()[0]:.2f}")
    print(f"{'case':12s} {'step ms':>7s} {'sim s':>6s} {'evals/s':>8s} {'jac':>5s} {'solve/sim':>9s} "
          f"{'whole/sim':>9s} {'write s':>7s} {'MB':>6s} {'element':>7s} {'us/eval':>8s} {'in ops':>7s} "
          f"{'solve x':>7s} {'whole x':>7s}")
    ref = None
    for case, res, whole, write, size in rows:
        m = res.metadata
        sim = max(m["simulated_time"], 1e-12)
        n_ev = max(m["force_evaluations"], 1)
        solve = m["solve_wall_time"] / sim
        whole_rate = whole / sim
        if ref is None:
            ref = (solve, whole_rate)
        per_eval = m["solve_wall_time"] / n_ev
        print(f"{case:12s} {m['solver']['step'] * 1e3:7.3f} {sim:6.2f} {m['force_evaluations'] / sim:8.0f} "
              f"{m.get('jacobian_evaluations', 0):5d} {solve:9.3f} {whole_rate:9.3f} {write:7.2f} {size / 1e6:6.1f} "
              f"{m['element_wall_time'] / max(m['solve_wall_time'], 1e-12):7.0%} {per_eval * 1e6:8.0f} "
              f"{per_eval / base:7.0f} {ref[0] / solve:7.2f} {ref[1] / whole_rate:7.2f}   ({res.status})")
    print("solve x, whole x: how many times faster than the first case in this process")
    print()
    print("One evaluation of Exudyn's right-hand side at the run's last state, by part (hot caches, outside the run;")
    print("vtsim.engine.diagnostics): us and share of the whole")
    print(f"{'case':12s} {'coords':>6s} {'whole us':>9s} {'force fn':>15s} {'connectors':>15s} {'callback':>15s} "
          f"{'bodies+loads':>15s}  connectors by type")
    for case, res, *_ in rows:
        c = res.metadata.get("evaluation_cost")
        if c is None:
            print(f"{case:12s} (not measured: {res.status})")
            continue
        total = c["total"]
        conn = sum(c["connectors"].values())
        cell = lambda v: f"{v * 1e6:7.1f} ({v / total:4.0%})"  # noqa: E731
        kinds = ", ".join(f"{c['counts'][k]} {k.replace('Connector', '')} {v * 1e6:.1f}"
                          for k, v in c["connectors"].items())
        print(f"{case:12s} {c['counts']['coordinates']:6d} {total * 1e6:9.1f} {cell(c['force_function']):>15s} "
              f"{cell(conn):>15s} {cell(c['callback']):>15s} {cell(c['bodies_and_loads']):>15s}  {kinds}")


if __name__ == "__main__":
    main()
