"""Many rigs of one chain stepped together in one compiled call (the learning
environments' vector path).

:class:`RigBatch` holds the inputs of K torsional rigs, one row per rig, filled from
``RigModel.kernel_inputs``; ``advance_many`` runs ``integrator.advance_inline``, the single
rig's step loop, over them in a compiled loop: each rig has its own state, mode, friction
(its WOB), commands, substep count and step number, and all share the chain and the drive
model. A rig's steps are therefore the operations of ``RigModel.run`` on the same inputs,
with the same bits, whatever K and whichever rigs run beside it. One call replaces K Python
calls, so the cost per rig-step approaches the kernel's own.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numba import njit

from .drive import DRIVE_MODES
from .integrator import C_SPEED, C_TORQUE, WORK_ROWS, advance_inline
from .model import RigModel

__all__ = ["C_SPEED", "C_TORQUE", "RigBatch", "advance_many"]


@dataclass
class RigBatch:
    """The inputs of K torsional rigs of one chain to ``advance_many``: per rig (first axis
    K) the state ``x``, the bit mode ``modes``, the friction ``fr``, the drive and commands
    ``ctl`` (``C_SPEED`` and ``C_TORQUE`` the commanded speed, rad/s, and torque, N·m),
    the substeps ``nsub``, the step number ``step0`` and the step loop's ``work`` rows;
    shared, the ``chain`` arrays (inertia, stiffness, damping, ground damping), the
    ``drive`` model's code and the step ``dt`` (s)."""

    x: np.ndarray
    modes: np.ndarray
    fr: np.ndarray
    ctl: np.ndarray
    nsub: np.ndarray
    step0: np.ndarray
    work: np.ndarray
    chain: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    drive: int
    dt: float

    @classmethod
    def like(cls, model: RigModel, rigs: int) -> RigBatch:
        """``rigs`` rigs of ``model``'s chain, drive and step, each ``model`` as it is."""
        first = model.kernel_inputs()
        n = len(first.x)
        batch = cls(x=np.zeros((rigs, n)), modes=np.zeros(rigs, dtype=np.int64),
                    fr=np.zeros((rigs, len(first.fr))), ctl=np.zeros((rigs, len(first.ctl))),
                    nsub=np.ones(rigs, dtype=np.int64), step0=np.zeros(rigs, dtype=np.int64),
                    work=np.zeros((rigs, WORK_ROWS, n)), chain=first.chain,
                    drive=first.drive, dt=first.dt)
        for k in range(rigs):
            batch.load(k, model)
        return batch

    @classmethod
    def of(cls, models: Sequence[RigModel]) -> RigBatch:
        """One rig per model, in order (the first model's chain is the batch's)."""
        batch = cls.like(models[0], len(models))
        for k, model in enumerate(models):
            batch.load(k, model)
        return batch

    def load(self, k: int, model: RigModel) -> None:
        """Rig ``k`` takes ``model``'s current inputs (ValueError for another drive model,
        step or state size)."""
        inputs = model.kernel_inputs()
        if (inputs.drive, inputs.dt, len(inputs.x)) != (self.drive, self.dt, self.x.shape[1]):
            raise ValueError("RigBatch.load: the model's drive, step and chain size must be "
                             "the batch's")
        self.x[k] = inputs.x
        self.modes[k] = inputs.mode
        self.fr[k] = inputs.fr
        self.ctl[k] = inputs.ctl
        self.nsub[k] = inputs.nsub
        self.step0[k] = inputs.step

    @property
    def rigs(self) -> int:
        """K."""
        return self.x.shape[0]

    @property
    def time(self) -> np.ndarray:
        """Each rig's simulated time, s."""
        return self.step0 * self.dt


def advance_many(batch: RigBatch, nsteps: int, every: int, out: np.ndarray) -> None:
    """Integrate ``nsteps`` steps of ``batch.dt`` for each of its K rigs (``x``,
    ``modes`` and ``step0`` updated).

    Rig k writes a row into ``out[k]`` (K, rows, OUTPUT_FIELDS) after each step whose
    number is a multiple of ``every``. The loop is compiled per drive model on first use
    (cached on disk).
    """
    two = int(batch.chain[0].shape[0] == 2)
    _LOOPS[batch.drive][two](batch.x, batch.modes, *batch.chain, batch.fr, batch.ctl,
                             batch.dt, batch.nsub, nsteps, every, batch.step0, out, batch.work)
    batch.step0 += nsteps


def _many_loop(drive: int, two: int):
    """The loop over rigs with ``drive`` and ``two`` (two inertias) constants, as in
    ``integrator._step_loop``."""
    @njit(cache=True, _nrt=False)
    def loop(x, modes, inertia, stiffness, damping, ground, fr, ctl, dt, nsub, nsteps,
             every, step0, out, work):
        for k in range(x.shape[0]):
            rows = work[k]
            stages = None if two else rows
            modes[k] = advance_inline(x[k], modes[k], inertia, stiffness, damping, ground,
                                      fr[k], drive, ctl[k], dt, nsub[k], nsteps, every,
                                      step0[k], out[k], rows, stages)
    return loop


_LOOPS = tuple((_many_loop(code, 0), _many_loop(code, 1)) for code in range(len(DRIVE_MODES)))
