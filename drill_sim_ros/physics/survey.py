"""The well's path from a survey (``well.survey_md``, ``well.survey_inclination``,
``well.survey_azimuth``) by the minimum-curvature method, and the soft-string contact force
of a lumped node lying on it.

Stations j have measured depth s_j (m), inclination I_j and azimuth A_j; the unit tangent
t = (sin I cos A, sin I sin A, cos I) in (north, east, true vertical depth down). Between two
stations the path is the circular arc that joins their tangents: dogleg
beta = arccos(t_1 . t_2), ratio factor RF = 2/beta tan(beta/2) (1 for beta = 0), and
Delta(N, E, TVD) = Delta s/2 (t_1 + t_2) RF. Along the arc the tangent turns uniformly,
t(s) = (sin((1 - f) beta) t_1 + sin(f beta) t_2)/sin(beta), f = (s - s_1)/Delta s, with the
constant curvature beta/Delta s. Above the first station and beyond the last one the path
goes on straight along that station's direction: drilling deepens the hole past the last
survey station while running, so the last direction is held (a survey is the plan to total
depth; refusing a string that reaches past it would stop a run that drills on).

The string's nodes slide along this path: node i's span is the part of the string it lumps
(half of each adjacent pipe segment; the last node also the rigid collar down to the bit),
[a, b] in current measured depth. The kernel reads a table of the path on a uniform grid
(``GRID`` m): the tangent t, Q(s) = int_0^s cos I t ds and TVD(s) = int_0^s cos I ds, each
linear between grid points. On a span with weight per length w (buoyed: the node's weight
over the span's current length, so that a stretched span keeps its weight) and axial force F
(the mean of the node's two spring forces) the along-hole weight is w (TVD(b) - TVD(a)) and
the contact force is the magnitude of the soft-string balance of the span (Johancsik,
Friesen & Dawson, SPE 11380, 1984, in vector form):

    N = | F (t(b) - t(a)) + w ((b - a) z - (Q(b) - Q(a))) |,     z = (0, 0, 1),

the tension pulling the string to the inside of a bend and the weight's part across the
hole; its components in the hole's high-side and lateral directions are JFD's
F dInc + w dL sin I and F dAzi sin I for a short span.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property, lru_cache

import numpy as np
from numba import njit

from .errors import ConfigError

GRID = 1.0  # m, spacing of the kernel's path table
MARGIN = 200.0  # m of straight extension tabulated above the surface and beyond the end
N_COL = 7  # table columns: t (3), Q (3), TVD
N_PIECE = 6  # scratch values per piece of a span: t(d) - t(c) (3), Q(d) - Q(c) - (d - c) z
#: Header of the survey block the kernel reads: table rows, first md, grid, collar length,
#: nodes, stations.
(S_ROWS, S_FIRST, S_GRID, S_COLLAR, S_NODES, S_STATIONS) = range(6)
N_HEAD = 6


def tangent(inclination: np.ndarray, azimuth: np.ndarray) -> np.ndarray:
    """Unit tangents (north, east, down) for angles in radians, shape (..., 3)."""
    si = np.sin(inclination)
    return np.stack([si * np.cos(azimuth), si * np.sin(azimuth), np.cos(inclination)], -1)


@dataclass(frozen=True, eq=False)
class Survey:
    """Survey stations: measured depth (m), inclination and azimuth (deg)."""

    md: np.ndarray
    inclination: np.ndarray
    azimuth: np.ndarray

    @classmethod
    def from_lists(cls, md, inclination, azimuth) -> Survey | None:
        """Checked stations, or None for a single station at the surface (no survey: the
        constant-inclination well)."""
        md, inc, azi = (np.array(a, dtype=float) for a in (md, inclination, azimuth))
        if len(inc) != len(md):
            raise ConfigError("well.survey_inclination", f"needs one value per "
                              f"well.survey_md station ({len(md)}), got {len(inc)}")
        if len(azi) != len(md):
            raise ConfigError("well.survey_azimuth", f"needs one value per well.survey_md "
                              f"station ({len(md)}), got {len(azi)}")
        for name, values in (("well.survey_md", md), ("well.survey_inclination", inc),
                             ("well.survey_azimuth", azi)):
            bad = np.flatnonzero(~np.isfinite(values))
            if bad.size:
                raise ConfigError(name, f"value {bad[0]} must be finite, got {values[bad[0]]}")
        bad = np.flatnonzero((inc < 0.0) | (inc > 180.0))
        if bad.size:
            raise ConfigError("well.survey_inclination", f"value {bad[0]} must be in "
                              f"[0, 180] deg, got {inc[bad[0]]:g}")
        if md[0] != 0.0:
            raise ConfigError("well.survey_md", f"must start at 0 (the surface), got {md[0]:g}")
        if len(md) < 2:
            return None
        steps = np.flatnonzero(np.diff(md) <= 0.0)
        if steps.size:
            j = steps[0] + 1
            raise ConfigError("well.survey_md", f"must increase strictly: value {j} "
                              f"({md[j]:g}) is not above value {j - 1} ({md[j - 1]:g})")
        if md[-1] > 1e5:
            raise ConfigError("well.survey_md", f"must be <= 100000 m, got {md[-1]:g}")
        return cls(md, inc, azi)


@dataclass(frozen=True, eq=False)
class WellPath:
    """The minimum-curvature path through a survey."""

    survey: Survey

    @cached_property
    def tangents(self) -> np.ndarray:
        """Station tangents, (stations, 3)."""
        s = self.survey
        return tangent(np.radians(s.inclination), np.radians(s.azimuth))

    @cached_property
    def doglegs(self) -> np.ndarray:
        """Dogleg beta of each interval, rad."""
        t = self.tangents
        return np.arccos(np.clip(np.sum(t[1:] * t[:-1], axis=1), -1.0, 1.0))

    def stations(self) -> np.ndarray:
        """(north, east, TVD) of each station, m (minimum curvature)."""
        t, beta = self.tangents, self.doglegs
        half = np.where(beta > 1e-9, np.tan(beta / 2.0) / np.where(beta > 1e-9, beta, 1.0)
                        * 2.0, 1.0)
        ds = np.diff(self.survey.md)
        steps = (ds * half / 2.0)[:, None] * (t[1:] + t[:-1])
        return np.vstack([np.zeros(3), np.cumsum(steps, axis=0)])

    def direction(self, md: float) -> np.ndarray:
        """Unit tangent at measured depth ``md`` (straight beyond both ends)."""
        s, t = self.survey.md, self.tangents
        if md <= s[0]:
            return t[0].copy()
        if md >= s[-1]:
            return t[-1].copy()
        j = int(np.searchsorted(s, md, side="right")) - 1
        f = (md - s[j]) / (s[j + 1] - s[j])
        beta = self.doglegs[j]
        if beta < 1e-9:
            v = (1.0 - f) * t[j] + f * t[j + 1]
        else:
            v = (math.sin((1.0 - f) * beta) * t[j] + math.sin(f * beta) * t[j + 1]) \
                / math.sin(beta)
        return v / np.linalg.norm(v)

    def angles(self, md: float) -> tuple[float, float]:
        """(inclination, azimuth) at ``md``, deg (azimuth in [0, 360); 0 where vertical)."""
        t = self.direction(md)
        inc = math.degrees(math.acos(max(-1.0, min(1.0, t[2]))))
        azi = math.degrees(math.atan2(t[1], t[0])) % 360.0 if math.hypot(t[0], t[1]) > 1e-12 \
            else 0.0
        return inc, azi

    def curvature(self, md: float) -> float:
        """Curvature (dogleg severity) at ``md``, rad/m (0 on the straight extensions)."""
        s = self.survey.md
        if md < s[0] or md >= s[-1]:
            return 0.0
        j = int(np.searchsorted(s, md, side="right")) - 1
        return float(self.doglegs[j] / (s[j + 1] - s[j]))

    def table(self, first: float, last: float, grid: float = GRID) -> np.ndarray:
        """Rows (t, Q, TVD) on the grid first, first + grid, ... past ``last``; Q and TVD
        from md 0 by Simpson's rule on each grid interval (exact to rounding for the arcs'
        smooth integrands at 1 m). The rows depend on the stations and the grid only, so a
        process computes them once for every configuration built on the same survey."""
        s = self.survey
        stations = np.concatenate([s.md, s.inclination, s.azimuth]).tobytes()
        return _path_table(stations, first, last, grid).copy()


@lru_cache(maxsize=16)
def _path_table(stations: bytes, first: float, last: float, grid: float) -> np.ndarray:
    """``WellPath.table`` of the survey whose md, inclination and azimuth are ``stations``
    (float64, one after the other)."""
    md, inclination, azimuth = np.frombuffer(stations).reshape(3, -1).copy()
    path = WellPath(Survey(md, inclination, azimuth))
    rows = math.ceil((last - first) / grid) + 2
    s = first + grid * np.arange(rows)
    out = np.empty((rows, N_COL))

    def integrand(md: float) -> np.ndarray:
        t = path.direction(md)
        return np.concatenate([t[2] * t, [t[2]]])

    # integrals from 0 to each grid point: from 0 to the grid point below 0, then on
    zero = math.floor(-first / grid)  # row index at or just below md 0
    values = np.empty((rows, 4))

    def simpson(a: float, b: float) -> np.ndarray:
        return (b - a) / 6.0 * (integrand(a) + 4.0 * integrand(0.5 * (a + b))
                                + integrand(b))

    acc = -simpson(s[zero], 0.0) if s[zero] < 0.0 else np.zeros(4)
    values[zero] = acc
    for k in range(zero + 1, rows):
        values[k] = values[k - 1] + simpson(s[k - 1], s[k])
    for k in range(zero - 1, -1, -1):
        values[k] = values[k + 1] - simpson(s[k], s[k + 1])
    for k in range(rows):
        out[k, :3] = path.direction(float(s[k]))
    out[:, 3:] = values
    return out


@dataclass(frozen=True, eq=False)
class StringOnPath:
    """The lumped string's layout along the path: each node's rest distance above the bit
    (m, to the node's point on the pipe; the last node's point is the collar's top), its
    buoyed weight (N) and weight per length of its span (N/m), the collar length (m)."""

    path: WellPath
    above_bit: np.ndarray
    weight: np.ndarray
    per_length: np.ndarray
    collar_length: float

    @classmethod
    def build(cls, path: WellPath, buoyed: np.ndarray, pipe_length: float,
              collar_length: float) -> StringOnPath:
        """Nodes at the pipe's N equal segments (N = len(buoyed) - 1), the last with the
        collar; spans half a segment either side (the ends: one half, the last node also
        the collar)."""
        n = len(buoyed)
        seg = pipe_length / (n - 1)
        above = collar_length + seg * np.arange(n - 1, -1, -1, dtype=float)
        span = np.full(n, seg)
        span[0] = seg / 2.0
        span[-1] = seg / 2.0 + collar_length
        return cls(path, above, np.asarray(buoyed, dtype=float), buoyed / span,
                   collar_length)

    def contact_radii(self, chain, pipe_radius: float):
        """``chain`` (an axial.AxialChain) with the last node's contact radius weighted by
        the weight of its span's parts (half a pipe segment at the pipe's radius, the
        collar and the bit at the chain's last radius): the torque arm of its contact
        force where the contact per length follows the weight, as on a straight hold."""
        n = len(self.weight)
        pipe = self.per_length[0] * self.path_segment / 2.0 if n > 2 else 0.0
        rest = self.weight[-1] - pipe
        radius = chain.radius.copy()
        radius[-1] = (pipe * pipe_radius + rest * chain.radius[-1]) / self.weight[-1]
        return replace(chain, radius=radius)

    @property
    def path_segment(self) -> float:
        """Length of one pipe segment, m."""
        return float(self.above_bit[0] - self.above_bit[1]) if len(self.above_bit) > 1 \
            else 0.0

    def node_md(self, bit_md: float, u: np.ndarray) -> np.ndarray:
        """Current md of each node's point for bit depth ``bit_md`` and displacements u."""
        return bit_md + (u - u[-1]) - self.above_bit

    def pack(self, bit_md_reach: float) -> np.ndarray:
        """The block the kernel reads after ``coupled.N_AX`` in ``ax``: header, the per-node
        rest distances, weights and weights per length, the stations' md, the table
        (rows x 7), then the scratch area ``path_geometry`` writes and ``path_contact``
        reads."""
        n = len(self.weight)
        first = -(self.above_bit[0] + MARGIN)
        last = max(bit_md_reach, float(self.path.survey.md[-1])) + MARGIN
        tab = self.path.table(first, last)
        md = self.path.survey.md
        head = np.array([tab.shape[0], first, GRID, self.collar_length, n, len(md)],
                        dtype=float)
        scratch = np.zeros(2 * n + N_PIECE * (n + len(md)))
        return np.concatenate([head, self.above_bit, self.weight, self.per_length, md,
                               tab.ravel(), scratch])

    def forces(self, bit_md: float, u: np.ndarray, spring: np.ndarray,
               line: float) -> tuple[np.ndarray, np.ndarray]:
        """(along-hole weight, contact force) per node, N, at displacements u with spring
        forces ``spring`` (N - 1 values) and line tension ``line``: the kernel's formula
        (the springs as stiffnesses 1 N/m stretched by the given forces)."""
        block = self.pack(bit_md)
        ax = np.concatenate([np.zeros(1), block])  # base 1, offset 0 at index 0
        ax[0] = bit_md - u[-1]
        n = len(u)
        x = np.zeros(4 * n + 3)
        gap = 1e-9  # m: springs of stiffness force/gap stretched by gap carry the forces
        x[2 * n + 1: 3 * n + 1] = u + gap * np.arange(n)
        ax[0] -= gap * (n - 1)
        weight, contact = np.zeros(n), np.zeros(n)
        path_forces(x, n, np.asarray(spring, dtype=float) / gap, np.zeros(n - 1), line, ax, 1, 0,
                    weight, contact)
        return weight, contact

    def rows(self, bit_md: float, u: np.ndarray) -> list[dict[str, float]]:
        """Each node's md, inclination, azimuth and TVD (at its point on the pipe)."""
        out = []
        tab_first = -(self.above_bit[0] + MARGIN)
        tab = self.path.table(tab_first, bit_md + MARGIN)
        for md in [*self.node_md(bit_md, u).tolist(), bit_md]:
            inc, azi = self.path.angles(md)
            k = (md - tab_first) / GRID
            j = min(max(math.floor(k), 0), tab.shape[0] - 2)
            f = k - j
            tvd = (1.0 - f) * tab[j, 6] + f * tab[j + 1, 6]
            out.append({"md": md, "inclination": inc, "azimuth": azi, "tvd": tvd})
        return out


@njit(cache=True, _nrt=False, inline="always")
def _boundary(x, k, n, ax, base, offset, u):
    """Current md of span boundary k (0: the top node's point, n: the bit)."""
    dist = base + N_HEAD
    off = ax[offset]
    if k == n:
        return x[u + n - 1] + off - ax[dist + n - 1] + ax[base + S_COLLAR]
    p = x[u + k] + off - ax[dist + k]
    if k == 0:
        return p
    return 0.5 * (p + x[u + k - 1] + off - ax[dist + k - 1])


@njit(cache=True, _nrt=False, inline="always")
def _at(ax, tab, rows, first, grid, s):
    """The path table's row at md ``s``, linear between grid points (straight beyond the
    ends): (t north, east, down, Q north, east, down, TVD)."""
    pos = (s - first) / grid
    j = math.floor(pos)
    if j < 0:
        j = 0
    elif j > rows - 2:
        j = rows - 2
    f = pos - j
    r = tab + j * N_COL
    return (ax[r] + f * (ax[r + N_COL] - ax[r]),
            ax[r + 1] + f * (ax[r + 1 + N_COL] - ax[r + 1]),
            ax[r + 2] + f * (ax[r + 2 + N_COL] - ax[r + 2]),
            ax[r + 3] + f * (ax[r + 3 + N_COL] - ax[r + 3]),
            ax[r + 4] + f * (ax[r + 4 + N_COL] - ax[r + 4]),
            ax[r + 5] + f * (ax[r + 5 + N_COL] - ax[r + 5]),
            ax[r + 6] + f * (ax[r + 6 + N_COL] - ax[r + 6]))


@njit(cache=True, _nrt=False)
def path_geometry(x, n, ax, base, offset, weight):
    """Each node's along-hole weight, N, into ``weight``, and the geometry of its span's
    pieces into the block's scratch area (``geometry_start``), from the survey block at
    ``ax[base:]``: node i's span [a, b] from the current displacements (``ax[offset]`` is
    the bit's md minus its displacement), cut at the survey stations it holds (the contact
    may change sides where the curvature jumps). The scratch area after the table holds
    each node's piece count, then its weight per length w, then the pieces: [c, d] keeps
    t(d) - t(c) and Q(d) - Q(c) - (d - c) z."""
    nodes = int(ax[base + S_NODES])
    rows = int(ax[base + S_ROWS])
    first = ax[base + S_FIRST]
    grid = ax[base + S_GRID]
    nst = int(ax[base + S_STATIONS])
    st = base + N_HEAD + 3 * nodes
    tab = st + nst
    geo = tab + rows * N_COL
    piece = geo + 2 * nodes
    u = 2 * n + 1
    a = _boundary(x, 0, n, ax, base, offset, u)
    ta0, ta1, ta2, qa0, qa1, qa2, za = _at(ax, tab, rows, first, grid, a)
    j = 0
    while j < nst and ax[st + j] <= a:
        j += 1
    for i in range(n):
        b = _boundary(x, i + 1, n, ax, base, offset, u)
        tb0, tb1, tb2, qb0, qb1, qb2, zb = _at(ax, tab, rows, first, grid, b)
        w = ax[base + N_HEAD + 2 * nodes + i]  # nominal; the stretched span keeps its mass
        if b > a:
            w = ax[base + N_HEAD + nodes + i] / (b - a)
        count = 0
        c, tc0, tc1, tc2, qc0, qc1, qc2 = a, ta0, ta1, ta2, qa0, qa1, qa2
        while j < nst and ax[st + j] < b:
            d = ax[st + j]
            td0, td1, td2, qd0, qd1, qd2, _ = _at(ax, tab, rows, first, grid, d)
            _store(ax, piece, c, d, tc0, tc1, tc2, qc0, qc1, qc2, td0, td1, td2, qd0, qd1,
                   qd2)
            piece += N_PIECE
            count += 1
            c, tc0, tc1, tc2, qc0, qc1, qc2 = d, td0, td1, td2, qd0, qd1, qd2
            j += 1
        _store(ax, piece, c, b, tc0, tc1, tc2, qc0, qc1, qc2, tb0, tb1, tb2, qb0, qb1, qb2)
        piece += N_PIECE
        ax[geo + i] = count + 1
        ax[geo + nodes + i] = w
        weight[i] = w * (zb - za)
        a, ta0, ta1, ta2, qa0, qa1, qa2, za = b, tb0, tb1, tb2, qb0, qb1, qb2, zb


@njit(cache=True, _nrt=False, inline="always")
def _store(ax, at, c, d, tc0, tc1, tc2, qc0, qc1, qc2, td0, td1, td2, qd0, qd1, qd2):
    """A piece [c, d]: t(d) - t(c), then Q(d) - Q(c) - (d - c) z, at ``ax[at:]``."""
    ax[at] = td0 - tc0
    ax[at + 1] = td1 - tc1
    ax[at + 2] = td2 - tc2
    ax[at + 3] = qd0 - qc0
    ax[at + 4] = qd1 - qc1
    ax[at + 5] = qd2 - qc2 - (d - c)


@njit(cache=True, _nrt=False)
def path_contact(x, n, kax, cax, line, ax, base, contact_force):
    """Each node's contact force, N, into ``contact_force``, on the span geometry
    ``path_geometry`` left: the sum over the span's pieces of
    |F (t(d) - t(c)) + w ((d - c) z - (Q(d) - Q(c)))| with the axial force
    F = (above + below)/2 from the spring forces either side (``line``, the drill-line
    tension, above the top node; tension positive)."""
    nodes = int(ax[base + S_NODES])
    geo = base + N_HEAD + 3 * nodes + int(ax[base + S_STATIONS]) \
        + int(ax[base + S_ROWS]) * N_COL
    piece = geo + 2 * nodes
    u, v = 2 * n + 1, 3 * n + 1
    above = line
    for i in range(n):
        below = 0.0
        if i < n - 1:
            below = kax[i] * (x[u + i + 1] - x[u + i]) + cax[i] * (x[v + i + 1] - x[v + i])
        force = 0.5 * (above + below)
        w = ax[geo + nodes + i]
        contact = 0.0
        for _ in range(int(ax[geo + i])):
            c0 = force * ax[piece] - w * ax[piece + 3]
            c1 = force * ax[piece + 1] - w * ax[piece + 4]
            c2 = force * ax[piece + 2] - w * ax[piece + 5]
            contact += math.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
            piece += N_PIECE
        contact_force[i] = contact
        above = below


def path_forces(x, n, kax, cax, line, ax, base, offset, weight, contact_force):
    """Each node's along-hole weight and contact force, N, into ``weight`` and
    ``contact_force`` (``path_geometry`` then ``path_contact``)."""
    path_geometry(x, n, ax, base, offset, weight)
    path_contact(x, n, kax, cax, line, ax, base, contact_force)
