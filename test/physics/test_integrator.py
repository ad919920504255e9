"""The two-inertia register RK4 step against the array step it replaces for N = 2: the
same operations in the same order, so equal bits, over random states, step lengths, modes,
drives (PI saturated or not) and friction laws (sigma and ws at 1 and away from it)."""

import numpy as np
import pytest

from drill_sim_ros.physics.drive import IDEAL_SPEED, PI_SPEED, TORQUE
from drill_sim_ros.physics.friction import flat_ratio
from drill_sim_ros.physics.integrator import N_CTL, _rk4, _rk4_two, _substep


def _draw(rng, drive):
    inertia = rng.uniform(1.0, 3000.0, 2)
    stiffness, damping = rng.uniform(10.0, 1e4, 1), rng.uniform(0.0, 50.0, 1)
    ground = rng.uniform(0.0, 40.0, 2)
    static = rng.uniform(1e3, 6e4)
    coulomb = static * rng.uniform(0.2, 1.0)
    fr = np.array([static, coulomb, rng.choice([1.0, rng.uniform(0.1, 5.0)]),
                   rng.choice([1.0, rng.uniform(0.5, 2.5)]), flat_ratio(static, coulomb)])
    ctl = np.zeros(N_CTL)
    ctl[:5] = [rng.uniform(0.0, 5e4), rng.uniform(0.0, 5e4), rng.choice([1e2, 1e6]),
               rng.uniform(-60.0, 60.0), rng.uniform(-5e4, 5e4)]
    x = np.concatenate([rng.uniform(-300.0, 300.0, 2), rng.uniform(-80.0, 80.0, 2),
                        rng.uniform(-2.0, 2.0, 1)])
    return x, (inertia, stiffness, damping, ground, fr, drive, ctl)


@pytest.mark.parametrize("drive", [IDEAL_SPEED, PI_SPEED, TORQUE])
def test_register_step_is_bit_identical_to_the_array_step(drive):
    rng = np.random.default_rng(1234 + drive)
    work = np.zeros((8, 5))
    for _ in range(400):
        x, params = _draw(rng, drive)
        h = rng.choice([1e-3, rng.uniform(0.0, 2e-3)])
        for mode in (-1, 0, 1):
            general, two, chosen = np.empty(5), np.empty(5), np.empty(5)
            _rk4(x, h, mode, *params[:6], params[6], work, general)
            _rk4_two(x, h, mode, *params[:6], params[6], two)
            _substep(x, h, mode, *params[:6], params[6], None, chosen)
            assert two.tobytes() == general.tobytes(), (x, h, mode, params)
            assert chosen.tobytes() == two.tobytes()
            _substep(x, h, mode, *params[:6], params[6], work, chosen)
            assert chosen.tobytes() == general.tobytes()
