"""Many rigs of one chain stepped together in one compiled call (the learning
environments' vector path).

``advance_many`` runs ``integrator._advance``, the single rig's step loop, over K rigs in
a compiled loop: each rig has its own state, mode, friction (its WOB), commands, substep
count and step number, and all share the chain and the drive model. A rig's steps are
therefore the operations of ``RigModel.run`` on the same inputs, with the same bits,
whatever K and whichever rigs run beside it. One call replaces K Python calls, so the cost
per rig-step approaches the kernel's own.
"""

from __future__ import annotations

from numba import njit

from .drive import DRIVE_MODES
from .integrator import C_SPEED, C_TORQUE, _advance

__all__ = ["C_SPEED", "C_TORQUE", "advance_many", "chain_of", "state_of"]


def chain_of(model):
    """(inertia, stiffness, damping, ground damping) of a torsional ``RigModel``'s chain
    and its drive's code: what ``advance_many``'s rigs share."""
    return model._arrays, model._drive


def state_of(model) -> dict:
    """A torsional ``RigModel``'s own inputs to ``advance_many``, copies: ``x`` (state),
    ``mode``, ``fr`` (friction), ``ctl`` (drive and commands, ``C_SPEED`` and
    ``C_TORQUE`` the commanded speed and torque), ``nsub`` and ``step0``."""
    return {"x": model._x.copy(), "mode": int(model._mode), "fr": model._fr.copy(),
            "ctl": model._ctl.copy(), "nsub": int(model.nsub), "step0": int(model.step_count)}


def advance_many(x, modes, inertia, stiffness, damping, ground, fr, drive, ctl, dt, nsub,
                 nsteps, every, step0, out, work):
    """Integrate ``nsteps`` steps of ``dt`` for each of K rigs.

    ``x`` (K, state), ``modes`` (K, int64, updated), ``fr`` (K, 5), ``ctl`` (K, 6),
    ``nsub`` and ``step0`` (K, int64) are the rigs' own; the chain arrays are shared.
    Rig k writes a row into ``out[k]`` (K, rows, OUTPUT_FIELDS) after each step whose
    number, counted from ``step0[k]``'s origin, is a multiple of ``every``; ``work`` is
    (K, 8, state). The loop is compiled per drive model on first use (cached on disk).
    """
    two = int(inertia.shape[0] == 2)
    _LOOPS[drive][two](x, modes, inertia, stiffness, damping, ground, fr, ctl, dt, nsub,
                       nsteps, every, step0, out, work)


def _many_loop(drive: int, two: int):
    """The loop over rigs with ``drive`` and ``two`` (two inertias) constants, as in
    ``integrator._step_loop``."""
    @njit(cache=True, _nrt=False)
    def loop(x, modes, inertia, stiffness, damping, ground, fr, ctl, dt, nsub, nsteps,
             every, step0, out, work):
        for k in range(x.shape[0]):
            rows = work[k]
            stages = None if two else rows
            modes[k] = _advance(x[k], modes[k], inertia, stiffness, damping, ground, fr[k],
                                drive, ctl[k], dt, nsub[k], nsteps, every, step0[k], out[k],
                                rows, stages)
    return loop


_LOOPS = tuple((_many_loop(code, 0), _many_loop(code, 1)) for code in range(len(DRIVE_MODES)))
