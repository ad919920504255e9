"""The lumped torsional chain: N+1 inertias (0 = top drive, N = bit) joined by N springs.

Spring i joins inertia i and i+1 and carries tau_i = k_i (phi_i - phi_{i+1})
+ c_i (w_i - w_{i+1}) (N·m); every inertia also has an absolute damper g_i to ground.
N = 1 is the paper's two-inertia model, eq. (6).

The substep rule needs the fastest rate |lambda|max of the linear chain. Up to
``DENSE_NODES`` nodes it is the exact one, from all eigenvalues of the first-order system;
beyond, :func:`pencil_rate_bound` bounds it in O(N) from the largest eigenvalues of two
symmetric tridiagonal matrices, so that a chain of 2,000 elements is checked in
milliseconds instead of minutes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError

#: Most nodes for which ``linear_rate`` solves the dense eigenvalue problem (2(N+1) states,
#: a fraction of a second); larger chains take the O(N) bound of ``pencil_rate_bound``.
DENSE_NODES = 201


@dataclass(frozen=True, eq=False)
class Chain:
    """Lumped parameters in SI units: kg·m², N·m/rad, N·m·s/rad."""

    inertia: np.ndarray  # (N+1,)
    stiffness: np.ndarray  # (N,)
    damping: np.ndarray  # (N,) relative
    ground_damping: np.ndarray  # (N+1,) absolute

    @property
    def elements(self) -> int:
        """Number of springs N."""
        return len(self.stiffness)

    def linear_rate(self, kp: float = 0.0, ki: float = 0.0) -> float:
        """|lambda|max of the linearised free chain (1/s), with a PI speed loop of gains
        ``kp`` (N·m·s/rad) and ``ki`` (N·m/rad) on the top drive when either is > 0; inf if
        it is not finite. Cached per gains: an eigenvalue problem of size 2(N+1) is solved
        once per chain and drive, never per command."""
        key = (kp, ki)
        cache = self.__dict__.setdefault("_rates", {})
        if key not in cache:
            n = len(self.inertia)
            if n > DENSE_NODES:  # the PI loop: a damper kp and a spring ki to ground at node 0
                k_diag, k_off = spring_matrix(self.stiffness)
                c_diag, c_off = spring_matrix(self.damping)
                k_diag[0] += ki
                c_diag = c_diag + self.ground_damping
                c_diag[0] += kp
                cache[key] = pencil_rate_bound(self.inertia, (k_diag, k_off), (c_diag, c_off))
                return cache[key]
            a = system_matrix(self.inertia, self.stiffness, self.damping, self.ground_damping)
            if kp > 0.0 or ki > 0.0:
                a = np.pad(a, ((0, 1), (0, 1)))
                a[n, n] -= kp / self.inertia[0]
                a[n, 2 * n] = ki / self.inertia[0]
                a[2 * n, n] = -1.0
            with np.errstate(all="ignore"):
                finite = bool(np.isfinite(a).all())
                rate = float(np.max(np.abs(np.linalg.eigvals(a)))) if finite else math.inf
            cache[key] = rate if math.isfinite(rate) else math.inf
        return cache[key]

    def as_dict(self) -> dict[str, list[float]]:
        """Plain lists, as ``drill-sim params`` prints them."""
        return {
            "inertia": self.inertia.tolist(),
            "stiffness": self.stiffness.tolist(),
            "damping": self.damping.tolist(),
            "ground_damping": self.ground_damping.tolist(),
        }


#: Largest lumped inertia, stiffness or damping accepted (SI units): far beyond any rig,
#: small enough that no product in the model overflows.
MAX_ELEMENT = 1.0e12


def chain_from_lumped(inertia: Sequence[float], stiffness: Sequence[float],
                      damping: Sequence[float], ground_damping: Sequence[float]) -> Chain:
    """Check an explicit element list (``string.model: lumped``) and build the chain."""
    n = len(inertia)
    if n < 2:
        raise ConfigError("string.inertia", f"needs at least 2 values (top drive, bit), got {n}")
    for name, values, length in (("string.stiffness", stiffness, n - 1),
                                 ("string.damping", damping, n - 1),
                                 ("string.ground_damping", ground_damping, n)):
        if len(values) != length:
            raise ConfigError(name, f"needs {length} values for {n} inertias, got {len(values)}")
    for name, values, strict in (("string.inertia", inertia, True),
                                 ("string.stiffness", stiffness, True),
                                 ("string.damping", damping, False),
                                 ("string.ground_damping", ground_damping, False)):
        for i, value in enumerate(values):
            if not math.isfinite(value) or value < 0 or (strict and value == 0):
                need = "> 0" if strict else ">= 0"
                raise ConfigError(name, f"value {i} must be {need}, got {value:g}")
            if value > MAX_ELEMENT:  # larger products (J * dw/dt) could overflow
                raise ConfigError(name, f"value {i} must be <= {MAX_ELEMENT:g}, got {value:g}")
    return Chain(np.array(inertia, dtype=float), np.array(stiffness, dtype=float),
                 np.array(damping, dtype=float), np.array(ground_damping, dtype=float))


def spring_matrix(springs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(diagonal, off-diagonal) of the symmetric tridiagonal matrix of N springs joining
    N+1 nodes in a row (stiffnesses or dampers)."""
    springs = np.asarray(springs, dtype=float)
    diag = np.zeros(len(springs) + 1)
    diag[:-1] += springs
    diag[1:] += springs
    return diag, -springs


def pencil_rate_bound(mass: np.ndarray, stiffness: tuple[np.ndarray, np.ndarray],
                      damping: tuple[np.ndarray, np.ndarray]) -> float:
    """Upper bound on |lambda| of M x'' + C x' + K x = 0 (1/s), M diagonal positive, K and C
    symmetric tridiagonal positive semi-definite, each given as (diagonal, off-diagonal).

    An eigenpair (lambda, x) with x^H M x = 1 satisfies lambda^2 + c lambda + k = 0 with
    c = x^H C x and k = x^H K x real and >= 0: |lambda| = sqrt(k) if c^2 < 4k, else
    |lambda| <= c. So |lambda| <= max(sqrt(lambda_max(M^-1 K)), lambda_max(M^-1 C)), the
    largest eigenvalues of the symmetric M^-1/2 K M^-1/2 and M^-1/2 C M^-1/2 (LAPACK's
    bisection, O(N)). For a lightly damped chain it exceeds the exact rate by the damping's
    small share; inf if anything is not finite."""
    from scipy.linalg import eigvalsh_tridiagonal  # here: its import is 0.2 s of every start

    mass = np.asarray(mass, dtype=float)
    root = np.sqrt(mass)
    bounds = []
    with np.errstate(all="ignore"):
        for diag, off in (stiffness, damping):
            d, e = diag / mass, off / (root[:-1] * root[1:])
            if not (np.isfinite(d).all() and np.isfinite(e).all()):
                return math.inf
            n = len(d)
            bounds.append(float(eigvalsh_tridiagonal(d, e, select="i",
                                                     select_range=(n - 1, n - 1))[0]))
    rate = max(math.sqrt(max(bounds[0], 0.0)), bounds[1])
    return rate if math.isfinite(rate) else math.inf


def system_matrix(inertia: np.ndarray, stiffness: np.ndarray, damping: np.ndarray,
                  ground: np.ndarray) -> np.ndarray:
    """Linear part of the free chain's dynamics, d[phi, w]/dt = A [phi, w] (1/s)."""
    n = len(inertia)
    k_mat = np.zeros((n, n))
    c_mat = np.diag(np.asarray(ground, dtype=float))
    for i, (k, c) in enumerate(zip(stiffness, damping, strict=True)):
        for mat, v in ((k_mat, k), (c_mat, c)):
            mat[i, i] += v
            mat[i + 1, i + 1] += v
            mat[i, i + 1] -= v
            mat[i + 1, i] -= v
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -k_mat / inertia[:, None]
    a[n:, n:] = -c_mat / inertia[:, None]
    return a


def polar_moment(outer: float, inner: float) -> float:
    """Polar second moment of area of a tube, pi/32 (D^4 - d^4), m^4."""
    return math.pi / 32.0 * (outer**4 - inner**4)


def chain_from_geometry(*, length: float, pipe_outer_diameter: float, pipe_inner_diameter: float,
                        collar_length: float, collar_outer_diameter: float,
                        collar_inner_diameter: float, shear_modulus: float, density: float,
                        bit_inertia: float, damping_per_length: float, elements: int,
                        drive_inertia: float) -> Chain:
    """Chain from pipe geometry (``string.model: geometry``).

    N = 1 is exactly eqs (1)-(3): J2 = rho (L1/3 Ip + L2 Ic) + J_bit, C = G Ip / L1, and
    b = b_f L1 / 3 on both inertias (eq. (6)). For N > 1 the pipe is cut into N equal
    segments (k = N G Ip / L1, so the total compliance L1/(G Ip) is kept), each segment's
    inertia rho Ip L1/N and ground damping b_f L1/N split half to each end node (so the
    pipe's total inertia is kept); the rigid collar and the bit join the last node.
    """
    for name, value in (("string.length", length), ("string.shear_modulus", shear_modulus),
                        ("string.density", density), ("drive.inertia", drive_inertia),
                        ("string.pipe_outer_diameter", pipe_outer_diameter)):
        if value <= 0:
            raise ConfigError(name, f"must be > 0, got {value:g}")
    if pipe_inner_diameter >= pipe_outer_diameter:
        raise ConfigError("string.pipe_inner_diameter",
                          f"must be smaller than string.pipe_outer_diameter "
                          f"({pipe_outer_diameter:g} m), got {pipe_inner_diameter:g} m")
    if collar_length > 0 and collar_inner_diameter >= collar_outer_diameter:
        raise ConfigError("string.collar_inner_diameter",
                          f"must be smaller than string.collar_outer_diameter "
                          f"({collar_outer_diameter:g} m), got {collar_inner_diameter:g} m")
    ip = polar_moment(pipe_outer_diameter, pipe_inner_diameter)
    collar = density * collar_length * polar_moment(collar_outer_diameter, collar_inner_diameter)
    n = elements
    if n == 1:
        j_bit = density * length / 3.0 * ip + collar + bit_inertia
        b = damping_per_length * length / 3.0
        return Chain(np.array([drive_inertia, j_bit]), np.array([shear_modulus * ip / length]),
                     np.zeros(1), np.array([b, b]))
    seg_inertia = density * ip * length / n
    seg_damping = damping_per_length * length / n
    inertia = np.full(n + 1, seg_inertia)
    inertia[0] = inertia[-1] = seg_inertia / 2.0
    inertia[0] += drive_inertia
    inertia[-1] += collar + bit_inertia
    ground = np.full(n + 1, seg_damping)
    ground[0] = ground[-1] = seg_damping / 2.0
    return Chain(inertia, np.full(n, shear_modulus * ip * n / length), np.zeros(n), ground)
