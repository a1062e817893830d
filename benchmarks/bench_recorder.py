"""Cost of recording one output sample against one force evaluation, on the README's main job.

Runs the metro car of ``metro_curve_R400`` for ``--duration`` simulated seconds (after a short warm-up run that
loads or compiles the numba kernels) and reports, measured in the same process:

* microseconds per call of ``Recorder.record`` (one output sample: channels, failure watch, and the patch
  distributions on the samples that store them);
* microseconds per force evaluation (``VehicleModel.generalized_forces``, the element plus suspension and drive);
* their ratio.

``--patch-every N`` stores patch distributions on every N-th sample (of the scenario's ``patch_wheels`` within its
``patch_distance``), to see their share.

Run:  python benchmarks/bench_recorder.py [--duration 0.3] [--patch-every 10]
"""
from __future__ import annotations

import argparse
import time


def measure(duration: float, patch_every: int):
    from vtsim.engine import model as model_mod
    from vtsim.engine import recorder as recorder_mod
    from vtsim.params import load_scenario
    import vtsim.simulation as sim

    calls = {"record": [0, 0.0], "forces": [0, 0.0]}
    record = recorder_mod.Recorder.record
    forces = model_mod.VehicleModel.generalized_forces

    def timed_record(self, *args, **kw):
        t0 = time.perf_counter()
        out = record(self, *args, **kw)
        calls["record"][0] += 1
        calls["record"][1] += time.perf_counter() - t0
        return out

    def timed_forces(self, *args, **kw):
        t0 = time.perf_counter()
        out = forces(self, *args, **kw)
        calls["forces"][0] += 1
        calls["forces"][1] += time.perf_counter() - t0
        return out

    scenario = load_scenario("metro_curve_R400")
    scenario = scenario.with_settings(output=scenario.output.replace(patch_every=patch_every))
    recorder_mod.Recorder.record = timed_record
    model_mod.VehicleModel.generalized_forces = timed_forces
    try:
        sim.simulate(scenario, duration=duration)
    finally:
        recorder_mod.Recorder.record = record
        model_mod.VehicleModel.generalized_forces = forces
    n_r, t_r = calls["record"]
    n_f, t_f = calls["forces"]
    return n_r, 1e6 * t_r / max(n_r, 1), n_f, 1e6 * t_f / max(n_f, 1)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--duration", type=float, default=0.3, help="simulated seconds (default 0.3)")
    p.add_argument("--patch-every", type=int, default=0,
                   help="store patch distributions every N-th sample (default 0: none)")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    measure(0.02, 0)
    print(f"warm-up (kernels loaded or compiled): {time.perf_counter() - t0:.1f} s")
    n_r, us_r, n_f, us_f = measure(args.duration, args.patch_every)
    print(f"samples recorded: {n_r}, {us_r:.1f} us per sample")
    print(f"force evaluations: {n_f}, {us_f:.1f} us per evaluation")
    print(f"recording / force evaluation: {us_r / us_f:.3f}")


if __name__ == "__main__":
    main()
