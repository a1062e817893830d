"""The Jacobian of the wheel–rail forces that the implicit solvers use (VehicleModel.force_jacobian).

Reference: central finite differences of the generalised forces themselves (what Exudyn computes without a
Jacobian function, at 1 + 2n force evaluations), on the metro car in a perturbed state: wheelsets off centre,
yawed, turned about their axles and moving laterally, so that every term (normal stiffness, creep damping, the creep
stiffness of the rolling wheels, the rotation columns) is exercised. The wheelsets' rotations are perturbed as
Exudyn's implicit solvers move a Lie-group node, by composing the rotation with a body-frame increment.
"""
import numpy as np
import pytest

from engine_support import (coordinate_step, metro_car_assembly,  # noqa: F401  (the module sets up the test path)
                            metro_car_at_rest_state)
from vtsim.engine.suspension import LinearConnections


@pytest.fixture(scope="module")
def perturbed_car():
    asm, _, _ = metro_car_assembly(start_s=10.0)
    # the wheel-rail part alone: without the suspension's springs and dampers in the force function (their own
    # Jacobian is checked in tests/test_engine_suspension.py)
    model = asm.model
    model.linear = LinearConnections(model.topology, [], np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), [],
                                     model.reference_positions, model.origin)
    q, qt = (np.array(v) for v in asm.model.current_state())
    rng = np.random.default_rng(1)
    wheelsets = [b for b, body in enumerate(asm.model.topology.bodies) if body.kind == "wheelset"]
    for b in wheelsets:
        q[6 * b + 1] += rng.uniform(-3e-3, 3e-3)      # lateral offset, m
        q[6 * b + 4] += 1.0                            # turned 1 rad about the axle (rotation vector mixes)
        q[6 * b + 5] += rng.uniform(-2e-3, 2e-3)      # yaw, rad
        qt[6 * b + 1] += rng.uniform(-0.02, 0.02)     # lateral velocity, m/s
    return asm.model, q, qt, wheelsets


def _finite_differences(model, q, qt):
    n = q.size

    def gf(a, b):
        return np.array(model.generalized_forces(0.0, a, b))

    dq, dv = np.zeros((n, n)), np.zeros((n, n))
    kinds = model.rotation_kinds
    for j in range(n):
        h = 1e-7 if j % 6 < 3 else 1e-6
        # a wheelset's rotation moved by composition: the Newton increment of its Lie-group node
        dq[:, j] = -(gf(coordinate_step(q, j, h, kinds), qt) - gf(coordinate_step(q, j, -h, kinds), qt)) / (2 * h)
        e = np.zeros(n)
        e[j] = 1e-5
        dv[:, j] = -(gf(q, qt + e) - gf(q, qt - e)) / (2e-5)
    return dq, dv


def test_jacobian_matches_finite_differences(perturbed_car):
    model, q, qt, wheelsets = perturbed_car
    kq = model.force_jacobian(0.0, q, qt, 1.0, 0.0)
    kv = model.force_jacobian(0.0, q, qt, 0.0, 1.0)
    both = model.force_jacobian(0.0, q, qt, 0.3, 2.0)
    np.testing.assert_allclose(both, 0.3 * kq + 2.0 * kv, rtol=1e-12, atol=1e-6)  # the factors of Exudyn
    fq, fv = _finite_differences(model, q, qt)
    blocks = np.zeros(kq.shape, bool)
    for b in wheelsets:
        blocks[6 * b:6 * b + 6, 6 * b:6 * b + 6] = True
    # Only the wheelsets carry contact forces: nothing outside their diagonal blocks.
    assert np.all(kq[~blocks] == 0.0) and np.all(kv[~blocks] == 0.0)
    # The left-out terms (contact geometry changing with the pose, creep coefficients with the load, the tangent
    # against the secant of saturated creep) are small: the wheelset blocks agree within 6 % (measured 3 %).
    for mine, fd in ((kq, fq), (kv, fv)):
        err = np.linalg.norm(mine[blocks] - fd[blocks]) / np.linalg.norm(fd[blocks])
        assert err < 0.06, err
    # The dominant entries one by one: vertical contact stiffness, longitudinal and lateral creep damping (the
    # secant of the partly saturated creep force is above its tangent; measured 5.4 % on one longitudinal entry).
    for b in wheelsets:
        z, y, x = 6 * b + 2, 6 * b + 1, 6 * b
        assert kq[z, z] == pytest.approx(fq[z, z], rel=0.02)
        assert kv[x, x] == pytest.approx(fv[x, x], rel=0.10)
        assert kv[y, y] == pytest.approx(fv[y, y], rel=0.15)
