"""The kernel's inlined e^x: glibc's bits where glibc's FMA variant runs, correctly rounded
to within glibc's error bound everywhere, and the library's own result outside its range."""

import math
import platform
from decimal import Decimal, localcontext
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from drill_sim_ros.physics.exponential import exp
from drill_sim_ros.physics.friction import flat_ratio


def _glibc_fma_variant() -> bool:
    """Whether the C library's exp is glibc's (>= 2.28) variant for x86-64 with FMA and AVX2,
    the one the kernel's e^x reproduces."""
    name, version = platform.libc_ver()
    if platform.machine() != "x86_64" or name != "glibc":
        return False
    if tuple(int(p) for p in version.split(".")[:2]) < (2, 28):
        return False
    cpuinfo = Path("/proc/cpuinfo")
    flags = next((line.split(":", 1)[1].split() for line in cpuinfo.read_text().splitlines()
                  if line.startswith("flags")), []) if cpuinfo.exists() else []
    return "fma" in flags and "avx2" in flags


needs_glibc_fma = pytest.mark.skipif(not _glibc_fma_variant(),
                                     reason="the C library's exp is not glibc's FMA variant")


@njit
def _differing(xs):
    """How many of ``xs`` get other bits from the inlined e^x than from the library's."""
    count = 0
    for x in xs:
        if exp(x) != math.exp(x):
            count += 1
    return count


@njit
def _library(x):
    """The C library's e^x as compiled code calls it (no OverflowError, unlike math.exp)."""
    return math.exp(x)


def _bit_patterns(rng, n, top_from, top_to):
    """Doubles of both signs with biased exponents in [top_from, top_to), uniform bits."""
    tops = rng.integers(top_from, top_to, n, dtype=np.uint64)
    words = (tops << np.uint64(52)) | rng.integers(0, 1 << 52, n, dtype=np.uint64)
    words |= rng.integers(0, 2, n, dtype=np.uint64) << np.uint64(63)
    return words.view(np.float64)


@needs_glibc_fma
@pytest.mark.parametrize("seed", range(3))
def test_the_inlined_exp_has_the_library_s_bits(seed):
    rng = np.random.default_rng(seed)
    flat = flat_ratio(57950.0, 37000.0)
    samples = {
        "the kernel's arguments: -(w/ws) below Table 1's flat ratio":
            -rng.uniform(0.0, flat, 2_000_000),
        "every exponent of the inlined range, both signs": _bit_patterns(rng, 2_000_000,
                                                                         0x3C9, 0x408),
        "next to the table's nodes k ln2/128, where r is about 0 or +-ln2/256":
            (rng.integers(-40 * 185, 185, 1_000_000) / 2.0 * math.log(2.0) / 128.0
             + rng.uniform(-1e-12, 1e-12, 1_000_000)),
    }
    for what, xs in samples.items():
        assert _differing(xs) == 0, what
    xs = samples["the kernel's arguments: -(w/ws) below Table 1's flat ratio"][:20_000]
    assert all(exp(x) == math.exp(x) for x in xs)  # Python's math.exp: the same library


@pytest.mark.parametrize("seed", range(2))
def test_the_inlined_exp_is_within_glibc_s_error_bound(seed):
    """Against e^x to 40 digits: glibc states 0.509 ulp for this method with FMA."""
    rng = np.random.default_rng(100 + seed)
    xs = np.concatenate([-rng.uniform(0.0, 40.0, 1500), rng.uniform(-500.0, 500.0, 500)])
    worst = 0.0
    with localcontext() as ctx:
        ctx.prec = 40
        for x in xs:
            got = exp(float(x))
            exact = Decimal(float(x)).exp()
            worst = max(worst, float(abs(Decimal(got) - exact) / Decimal(math.ulp(got))))
    assert worst < 0.51


@pytest.mark.parametrize("x", [0.0, -0.0, 2.0 ** -60, -(2.0 ** -55), 5e-324, 512.0, -512.0,
                               -708.5, -745.2, -746.0, 709.7, 710.0, -1e300, math.inf,
                               -math.inf])
def test_inputs_outside_its_range_get_the_library_s_result(x):
    assert np.float64(exp(x)).tobytes() == np.float64(_library(x)).tobytes()


def test_nan_stays_nan():
    assert math.isnan(exp(math.nan))
