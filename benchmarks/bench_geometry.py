"""Contact-geometry benchmark: contact-point evaluations per second, direct (trace line) and through a table,
and the interpolation error of the table against the direct computation.

Run: ``python benchmarks/bench_geometry.py`` (about a minute). Figures depend on the machine and its load, so a
baseline measured in the same process (one numpy addition of two 16 x 3 arrays) is printed with them.
"""
from __future__ import annotations

import time

import numpy as np

from vtsim import geometry as G
from vtsim import profiles as P


def _rate(fn, n_wheels, min_time=1.0):
    fn()
    reps, t = 0, 0.0
    t0 = time.perf_counter()
    while t < min_time:
        fn()
        reps += 1
        t = time.perf_counter() - t0
    per_call = t / reps
    return per_call, n_wheels / per_call


def main():
    pair = G.WheelRailPair(P.wheel_profile("S1002"), P.rail_profile("60E1", inclination=0.0), nominal_radius=0.46,
                           gauge=1.435, back_to_back=1.360, rail_inclination=1 / 40)
    print(f"pair: {pair}")
    t0 = time.perf_counter()
    table = pair.build_table((-0.012, 0.012), 481, (-0.02, 0.02), 21)
    print(f"table build: {table}, {time.perf_counter() - t0:.1f} s")
    t0 = time.perf_counter()
    # roll slices 5 mrad apart on the same (dy, yaw) grid (the flexible track's spacing)
    # (its dy range wider by the 2.3 mm that a slice 5 mrad away shifts the reading: phi r0)
    table_r = pair.build_table((-0.0145, 0.0145), 581, (-0.02, 0.02), 21, roll_range=(-0.01, 0.01), n_roll=5)
    print(f"table build: {table_r}, {time.perf_counter() - t0:.1f} s")

    a = np.zeros((16, 3))
    base, _ = _rate(lambda: a + a, 1, 0.3)
    print(f"\nbaseline: numpy add of two 16x3 arrays {base * 1e6:.2f} us")
    print(f"{'evaluation':48s} {'N':>4s} {'us/call':>9s} {'contacts/s':>12s} {'x baseline':>10s}")
    rng = np.random.default_rng(0)
    for n in (8, 16, 256):
        dy = rng.uniform(-0.008, 0.008, n)
        yaw = rng.uniform(-0.01, 0.01, n)
        dz = rng.uniform(-1e-4, 1e-4, n)
        roll = rng.uniform(-0.002, 0.002, n)
        cases = [
            ("direct trace line, with strips", lambda: pair.contact_points(dy, dz, roll, yaw)),
            ("direct trace line, no strips", lambda: pair.contact_points(dy, dz, roll, yaw, strips=False)),
            ("table (dy, yaw), with strips", lambda: table.contact_points(dy, dz, roll, yaw)),
            ("table (dy, yaw), no strips", lambda: table.contact_points(dy, dz, roll, yaw, strips=False)),
            ("table with roll slices, no strips", lambda: table_r.contact_points(dy, dz, roll, yaw, strips=False)),
        ]
        for name, fn in cases:
            per, rate = _rate(fn, n, 0.5 if n < 100 else 1.0)
            print(f"{name:48s} {n:4d} {per * 1e6:9.1f} {rate:12.0f} {per / base:10.1f}")

    # Interpolation error against the direct computation (random poses, contacts near touching).
    print("\ninterpolation error, table vs direct, 4000 random poses |dy| <= 10 mm, |yaw| <= 20 mrad:")
    n = 4000
    dy = rng.uniform(-0.010, 0.010, n)
    yaw = rng.uniform(-0.02, 0.02, n)
    small = rng.uniform(-3e-3, 3e-3, n)
    large = rng.uniform(3e-3, 10e-3, n) * rng.choice([-1.0, 1.0], n)
    dy_all = dy
    dy_large = dy * 0.7   # |dy| <= 7 mm: the (dy, yaw) table is read at dy + roll r0
    for label, tab, roll, dy in (("(dy, yaw) table, roll 0", table, np.zeros(n), dy_all),
                                 ("(dy, yaw) table, |roll| <= 3 mrad (first order)", table, small, dy_all),
                                 ("roll slices (5 mrad), |roll| <= 3 mrad", table_r, small, dy_all),
                                 ("(dy, yaw) table, 3 <= |roll| <= 10 mrad, |dy| <= 7 mm (first order)", table,
                                  large, dy_large),
                                 ("roll slices (5 mrad), 3 <= |roll| <= 10 mrad, |dy| <= 7 mm", table_r, large,
                                  dy_large)):
        d = pair.contact_points(dy, 0.0, roll, yaw)
        # heights such that the lowest contact of each wheel just touches
        sep = np.where(d.active, d.gap / np.cos(d.contact_angle), np.inf).min(1)
        d = pair.contact_points(dy, -sep, roll, yaw)
        t = tab.contact_points(dy, -sep, roll, yaw)
        m = d.active & t.active & (d.gap < 2e-4)
        print(f"  {label}: {m.sum()} contacts with gap < 0.2 mm, active-flag mismatches "
              f"{int((d.active != t.active).sum())}")
        for f, unit, scale in (("gap", "um", 1e6), ("rolling_radius", "um", 1e6), ("y_rail", "mm", 1e3),
                               ("contact_angle", "mrad", 1e3), ("x_shift", "um", 1e6)):
            e = np.abs(getattr(d, f) - getattr(t, f))[m] * scale
            print(f"    {f:15s} median {np.median(e):9.3g}  95% {np.percentile(e, 95):9.3g}  max {e.max():9.3g} {unit}")


if __name__ == "__main__":
    main()
