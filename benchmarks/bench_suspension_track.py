"""Per-call cost of the two pieces of every force evaluation besides the wheel-rail kernel, the nonlinear suspension
parts and the rail-offset lookup, on the tram (python benchmarks/bench_suspension_track.py [scenario]).

* ``NonlinearConnections.evaluate`` (bump stops, characteristics, blow-offs, damper tables) at a perturbed state;
* ``TrackIrregularity.rail_offsets`` at the arc lengths of the vehicle's wheels (the scenario's irregularities);
* ``NonlinearConnections.jacobian`` (where it exists) at the same state.

Each time is the best of several repeats in this process, also given as a multiple of one numpy multiply of 8
numbers measured alongside (the machine may be shared: the ratio is the comparable figure).
"""
import sys
import time

import numpy as np


def per_call(fn, repeat: int = 7, number: int = 2000) -> float:
    fn()
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def main(name: str = "tram_curve_R50") -> None:
    from vtsim.engine.nonlinear import NonlinearConnections
    from vtsim.engine.wheel_rail import rotation_from_rotation_vector
    from vtsim.params import load_scenario
    from vtsim.track import build_irregularity
    from vtsim.vehicle.build import build_topology, start_position

    sc = load_scenario(name)
    topo = build_topology(sc.vehicle, name="bench", half_spacing=0.75)
    ref = np.array([b.position for b in topo.bodies], dtype=float)
    nl = NonlinearConnections(topo, np.zeros((len(topo.connections), 6)), ref, (0.0, 0.0, 0.0))
    rng = np.random.default_rng(0)
    nb = len(topo.bodies)
    position = ref + rng.normal(0.0, 5e-3, (nb, 3))
    rotation = np.ascontiguousarray(rotation_from_rotation_vector(rng.normal(0.0, 5e-3, (nb, 3))))
    velocity = rng.normal(0.0, 0.05, (nb, 3))
    omega = rng.normal(0.0, 0.05, (nb, 3))
    a = np.arange(8.0)
    b = np.arange(8.0)
    t_mul = per_call(lambda: a * b, number=20000)
    t_nl = per_call(lambda: nl.evaluate(position, rotation, velocity, omega))
    start_s = start_position(topo)
    xs = np.array([bd.position[0] for bd in topo.bodies])
    s_front = start_s + xs.max() + 1.0
    irr = build_irregularity(sc.irregularities, 230.0, start=s_front, fade_in=10.0)
    wheels = [bd for bd in topo.bodies if bd.kind in ("wheel", "wheelset")]
    nw = 2 * sum(bd.kind == "wheelset" for bd in wheels) + sum(bd.kind == "wheel" for bd in wheels)
    s = s_front + 20.0 + np.linspace(0.0, 30.0, nw)
    side = np.where(np.arange(nw) % 2 == 0, 1, -1)
    t_irr = per_call(lambda: irr.rail_offsets(s, side))
    print(f"bodies {nb}, nonlinear connections {nl.count}, wheels {nw}")
    print(f"numpy multiply of 8 numbers: {t_mul * 1e6:8.2f} us")
    print(f"NonlinearConnections.evaluate: {t_nl * 1e6:8.2f} us = {t_nl / t_mul:7.1f} multiplies")
    print(f"TrackIrregularity.rail_offsets: {t_irr * 1e6:8.2f} us = {t_irr / t_mul:7.1f} multiplies")
    if hasattr(nl, "jacobian"):
        q = np.zeros(6 * nb)
        jac = np.zeros((6 * nb, 6 * nb))
        t_jac = per_call(lambda: nl.jacobian(position, rotation, velocity, omega, q, 1.0, 1.0, jac))
        print(f"NonlinearConnections.jacobian: {t_jac * 1e6:8.2f} us = {t_jac / t_mul:7.1f} multiplies")


if __name__ == "__main__":
    main(*sys.argv[1:])
