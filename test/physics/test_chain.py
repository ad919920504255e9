"""Chain construction: eqs (1)-(3) for N = 1, invariants for N > 1, bad lists."""

import math

import pytest

from drill_sim_ros.physics import ConfigError
from drill_sim_ros.physics.chain import chain_from_geometry, chain_from_lumped, polar_moment

TABLE1 = dict(length=2500.0, pipe_outer_diameter=0.127, pipe_inner_diameter=0.108,
              collar_length=428.9, collar_outer_diameter=0.180, collar_inner_diameter=0.103,
              shear_modulus=7.96e10, density=7800.0, bit_inertia=1.0,
              damping_per_length=0.0216, drive_inertia=2900.0)


def test_single_element_is_equations_1_to_3():
    chain = chain_from_geometry(**TABLE1, elements=1)
    # Hand-evaluated eqs: C = G Ip / L1 (eq. 3), b = b_f L1 / 3 (eq. 2), J2 by eq. (1).
    ip = math.pi / 32 * (0.127**4 - 0.108**4)
    assert chain.stiffness[0] == pytest.approx(387.909, abs=1e-3)
    assert chain.stiffness[0] == pytest.approx(7.96e10 * ip / 2500.0, rel=1e-12)
    assert chain.ground_damping.tolist() == pytest.approx([18.0, 18.0], rel=1e-12)
    j2 = 7800 * math.pi / 32 * (2500 / 3 * (0.127**4 - 0.108**4)
                                + 428.9 * (0.180**4 - 0.103**4)) + 1.0
    assert chain.inertia.tolist() == pytest.approx([2900.0, j2], rel=1e-12)
    assert j2 == pytest.approx(388.0, abs=0.01)


@pytest.mark.parametrize("n", [2, 5, 50])
def test_multi_element_keeps_total_inertia_and_compliance(n):
    chain = chain_from_geometry(**TABLE1, elements=n)
    ip = polar_moment(0.127, 0.108)
    pipe = 7800 * ip * 2500
    collar = 7800 * 428.9 * polar_moment(0.180, 0.103)
    assert len(chain.inertia) == n + 1 and chain.elements == n
    assert chain.inertia.sum() == pytest.approx(2900 + pipe + collar + 1.0, rel=1e-12)
    assert (1.0 / chain.stiffness).sum() == pytest.approx(2500 / (7.96e10 * ip), rel=1e-12)
    assert chain.ground_damping.sum() == pytest.approx(0.0216 * 2500, rel=1e-12)


def test_lumped_lengths_and_signs_are_checked():
    with pytest.raises(ConfigError, match=r"string\.stiffness: needs 1 values"):
        chain_from_lumped([1.0, 2.0], [3.0, 4.0], [0.0], [0.0, 0.0])
    with pytest.raises(ConfigError, match=r"string\.inertia: value 1 must be > 0"):
        chain_from_lumped([1.0, 0.0], [3.0], [0.0], [0.0, 0.0])
    with pytest.raises(ConfigError, match=r"string\.ground_damping: value 0 must be >= 0"):
        chain_from_lumped([1.0, 1.0], [3.0], [0.0], [-1.0, 0.0])
    with pytest.raises(ConfigError, match=r"string\.inertia: needs at least 2"):
        chain_from_lumped([1.0], [], [], [0.0])


def test_swapped_diameters_are_rejected():
    bad = dict(TABLE1, pipe_outer_diameter=0.108, pipe_inner_diameter=0.127)
    with pytest.raises(ConfigError, match=r"string\.pipe_inner_diameter"):
        chain_from_geometry(**bad, elements=1)
