"""``RigModel``: the drilling rig as a small dynamics class with ``reset()`` and ``step()``.

One object holds the chain, the friction, the drive and the state; a real-time timer, a
lockstep loop and a batch run all drive it the same way, so their outputs are bit-identical
for the same configuration and commands.

>>> model = RigModel(RigConfig.from_params())      # the paper's case
>>> out = model.step(Commands(speed_setpoint=50.0))
>>> out.bit_speed                                   # rad/s
0.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from . import coupled as cp
from . import hydraulics as hy
from . import regenerative as rg
from .axial import hanging_state
from .config import MAX_WOB, RigConfig
from .errors import ConfigError, StateError
from .friction import flat_ratio
from .integrator import (
    C_KI,
    C_KP,
    C_LIMIT,
    C_SPEED,
    C_TORQUE,
    F_FLAT,
    N_CTL,
    N_OUT,
    OUTPUT_FIELDS,
    WORK_ROWS,
    advance,
    advance_pair,
    bit_load,
    write_outputs,
)

__all__ = ["AXIAL_COLUMN", "AXIAL_FIELDS", "HYDRAULIC_COLUMN", "HYDRAULIC_FIELDS",
           "OUTPUT_FIELDS", "Commands", "DrillingOutputs", "HydraulicOutputs", "KernelInputs",
           "Outputs", "RigModel"]
AXIAL_FIELDS = cp.AXIAL_FIELDS
AXIAL_COLUMN = cp.AXIAL_COLUMN
HYDRAULIC_FIELDS = cp.HYDRAULIC_FIELDS
HYDRAULIC_COLUMN = cp.HYDRAULIC_COLUMN


@dataclass(frozen=True)
class Commands:
    """Inputs held over a step; None keeps the current value."""

    speed_setpoint: float | None = None  # rad/s (ideal_speed, pi_speed)
    torque: float | None = None  # N·m (torque mode)
    wob: float | None = None  # N (friction from weight on bit; axial off)
    block_speed: float | None = None  # m/s, positive lowers the block (axial on)
    flow_rate: float | None = None  # m³/s, the pumps' flow (hydraulics on)


class Outputs(NamedTuple):
    """The rig's outputs after a step, SI units."""

    time: float  # s
    top_drive_angle: float  # rad
    top_drive_speed: float  # rad/s
    bit_angle: float  # rad
    bit_speed: float  # rad/s, exactly 0.0 while stuck
    string_torque: float  # m, N·m, at the surface (eq. 8)
    friction_torque: float  # m_f, N·m (eqs 4-5)
    bit_torque: float  # Δm = m - m_f, N·m (eq. 8)
    motor_torque: float  # M, N·m
    stuck: float  # 1.0 while the bit sticks


class DrillingOutputs(NamedTuple):
    """``Outputs`` (the same first fields) and the drilling ones, with axial dynamics."""

    time: float
    top_drive_angle: float
    top_drive_speed: float
    bit_angle: float
    bit_speed: float
    string_torque: float
    friction_torque: float  # N·m, the torque the rock puts on the bit
    bit_torque: float
    motor_torque: float
    stuck: float
    hook_load: float  # N, drill-line tension
    block_position: float  # m, grows as the block lowers
    block_speed: float  # m/s, positive lowering
    bit_depth: float  # m along the hole
    hole_depth: float  # m
    wob: float  # N, bit-rock axial force
    rop: float  # m/s, rate of penetration
    depth_of_cut: float  # m per revolution (0 while not cutting)
    on_bottom: float  # 1.0 while the bit touches bottom
    bit_axial_speed: float  # m/s, down the hole


class HydraulicOutputs(NamedTuple):
    """``DrillingOutputs`` (the same first fields) and the hydraulic ones."""

    time: float
    top_drive_angle: float
    top_drive_speed: float
    bit_angle: float
    bit_speed: float
    string_torque: float
    friction_torque: float
    bit_torque: float
    motor_torque: float
    stuck: float
    hook_load: float
    block_position: float
    block_speed: float
    bit_depth: float
    hole_depth: float
    wob: float
    rop: float
    depth_of_cut: float
    on_bottom: float
    bit_axial_speed: float
    flow_rate: float  # m³/s, the pumps' flow
    standpipe_pressure: float  # Pa
    differential_pressure: float  # Pa, across the mud motor (0 without one)
    motor_speed: float  # rad/s, the rotor relative to its housing (exactly 0 stalled)
    motor_angle: float  # rad, the rotor relative to its housing
    rotor_torque: float  # N·m, the torque on the rotor (its motor torque while it turns)


class KernelInputs(NamedTuple):
    """A torsional model's inputs to the step loop (``integrator.advance``), copies of its
    own: what one rig holds, and what rigs of one chain share (``vector.RigBatch``)."""

    x: np.ndarray  # state: angles (rad), speeds (rad/s), PI integral (rad)
    mode: int  # bit mode: 1 slipping forward, -1 backward, 0 stuck
    fr: np.ndarray  # friction (integrator.F_*)
    ctl: np.ndarray  # drive gains and commands (integrator.C_*)
    nsub: int  # RK4 substeps per step
    step: int  # step number (t = step · dt)
    chain: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # inertia, stiffness,
    # damping, ground damping (shared, not copied)
    drive: int  # the drive model's code (drive.DRIVE_MODES)
    dt: float  # s


class RigModel:
    """Fixed-step simulation of the rig; ``dt = 1 / rate_hz``."""

    def __init__(self, config: RigConfig) -> None:
        self._ctl = np.zeros(N_CTL)
        self.reset(config)

    # ----------------------------------------------------------------- set-up
    def reset(self, config: RigConfig | None = None, angles: np.ndarray | None = None,
              speeds: np.ndarray | None = None) -> Outputs | DrillingOutputs:
        """Back to t = 0 (at rest unless ``angles``/``speeds`` are given), optionally with a
        new configuration (structural changes included); returns the initial outputs."""
        if config is not None:
            self.config = config
        cfg = self.config
        chain = cfg.chain
        self.dt = 1.0 / cfg.rate_hz
        self._n = n = len(chain.inertia)
        hydraulic = cfg.hydraulics is not None
        self.width = N_OUT if cfg.axial is None else \
            cp.N_HYDRAULIC_OUT if hydraulic else cp.N_AXIAL_OUT  # columns of a row
        self._row = np.zeros((1, self.width))
        self._tuple = Outputs if cfg.axial is None else \
            HydraulicOutputs if hydraulic else DrillingOutputs
        self._x = np.zeros(2 * n + 1 if cfg.axial is None else
                           4 * n + 5 if hydraulic else 4 * n + 3)
        if angles is not None:
            self._x[:n] = angles
        if speeds is not None:
            self._x[n: 2 * n] = speeds
        self._work = np.zeros((WORK_ROWS if cfg.axial is None else WORK_ROWS + 1,
                               len(self._x)))
        self.step_count = 0
        self.fault = ""  # why stepping stopped (a non-finite state), "" while healthy
        self._ax = np.zeros(cp.N_AX) if cfg.axial is None else \
            np.concatenate([np.zeros(cp.N_AX), cfg.axial.survey_block()])
        self.apply(cfg)
        self._ctl[C_SPEED] = cfg.values["drive.speed_setpoint"]
        self._ctl[C_TORQUE] = cfg.values["drive.torque"]
        self._wob = cfg.values["friction.wob"]
        self._set_friction()
        self._mode = 0
        self._regen = False
        self._hyd = None
        if cfg.axial is not None:
            self._modes = np.zeros(3 if hydraulic else 2, dtype=np.int64)
            self._reset_axial()
        if hydraulic:
            self._reset_hydraulics()
        if self._x[2 * n - 1] != 0.0:
            self._mode = 1 if self._x[2 * n - 1] > 0 else -1
        elif abs(self.bit_load()) > self._fr[0]:
            self._mode = 1 if self.bit_load() > 0 else -1
        if cfg.axial is not None:
            self._modes[cp.TORSION] = self._mode
        return self.outputs()

    def apply(self, config: RigConfig) -> None:
        """Take new non-structural parameters (friction, drive gains and limits) between
        steps, keeping the state. Structural changes raise ConfigError: use ``reset``."""
        if config is not self.config:
            changed = config.structural_differences(self.config)
            if changed:
                raise ConfigError(changed[0], "cannot change while running; needs a reset")
        nsub = config.substeps(self._wob) if hasattr(self, "_wob") else None  # checks first
        self.config = config
        self.fault = ""
        drive = config.drive
        self._drive = drive.code
        self._ctl[C_KP] = drive.kp
        self._ctl[C_KI] = drive.ki
        self._ctl[C_LIMIT] = drive.torque_limit
        chain = config.chain
        self._arrays = (chain.inertia, chain.stiffness, chain.damping, chain.ground_damping)
        if config.axial is not None:
            self._set_axial(config)
        if config.hydraulics is not None and self._hyd_ready():
            self._hyd[hy.H_RAMP] = config.hydraulics.ramp
        if nsub is not None:
            self._set_friction(nsub)

    def _set_axial(self, config: RigConfig) -> None:
        """The coupled kernel's arrays from ``config.axial`` (the bit law may change while
        running; the rest is structural)."""
        axial, f = config.axial, config.friction
        bit, well, ax = axial.bit, axial.well, self._ax
        ax[cp.A_LINE] = axial.line_stiffness
        ax[cp.A_MUW] = well.friction_coefficient
        ax[cp.A_VREG] = well.friction_regularization
        ax[cp.A_KC] = bit.contact_stiffness
        ax[cp.A_RADIUS] = bit.radius
        ax[cp.A_ENERGY] = bit.intrinsic_energy
        ax[cp.A_RATIO] = bit.cutting_ratio
        ax[cp.A_WF] = bit.contact_force
        ax[cp.A_MUG] = bit.friction_coefficient * bit.geometry_factor
        ax[cp.A_MODEL] = bit.code
        ax[cp.A_MUS_R] = f.static_coefficient * f.bit_radius
        ax[cp.A_MUC_R] = f.coulomb_coefficient * f.bit_radius
        gravity, normal = axial.forces
        # On a surveyed path the kernel writes the nodes' weight and contact into these at
        # every call: its own copies, so that the configuration's stay as they are.
        self._path = cp.N_AX if self._ax.shape[0] > cp.N_AX else None
        if self._path is not None:
            gravity, normal = gravity.copy(), normal.copy()
            ax[cp.A_RATE_T], ax[cp.A_RATE_A] = config.path_rates()
        chain = axial.chain
        self._axial_arrays = (chain.mass, chain.stiffness, chain.damping, gravity, normal,
                              chain.radius)

    def _hyd_ready(self) -> bool:
        """Whether the hydraulics vector exists (apply runs before it in reset)."""
        return getattr(self, "_hyd", None) is not None

    def _reset_axial(self) -> None:
        """Hanging at rest off bottom (or just touching it), block at 0, initial commands."""
        axial, n, x = self.config.axial, self._n, self._x
        u = hanging_state(axial.chain, axial.forces[0], axial.line_stiffness)
        x[2 * n + 1: 3 * n + 1] = u
        x[4 * n + 2] = axial.hole_depth
        self._ax[cp.A_OFFSET] = axial.hole_depth - axial.bit_off_bottom - u[-1]
        self._ax[cp.A_VBLOCK] = axial.block_speed
        self._modes[cp.CONTACT] = 1 if axial.bit_off_bottom == 0.0 else 0
        self._regen = axial.bit.regenerative
        if self._regen:  # a flat bottom at the hole depth, the frontier at the bit's angle
            bins = axial.bit.surface_bins
            self._surf = np.full(rg.ring_size(bins), axial.hole_depth)
            self._rg = np.zeros(rg.N_RG)
            width = 2.0 * math.pi / bins
            self._rg[rg.R_FRONT] = x[n - 1]
            self._rg[rg.R_LAST] = float(math.floor(x[n - 1] / width))
            self._rg[rg.R_WIDTH] = width
            self._rg[rg.R_BLADES] = float(axial.bit.blades)
        self._fr[0] = self._fr[1] = 0.0  # no WOB yet: nothing holds the bit
        self._fr[F_FLAT] = math.inf  # the WOB, hence the torques, change every step

    def _reset_hydraulics(self) -> None:
        """Pumps at their initial flow, circulating steadily off bottom: the standpipe
        pressure is the losses at that flow; the rotor turning, at angle 0."""
        cfg = self.config
        self._hyd = cfg.hydraulics.vector()
        if cfg.motor is not None:
            cfg.motor.fill(self._hyd)
            self._modes[cp.MOTOR] = 1
        self._x[4 * self._n + 4] = hy.loss_pressure(cfg.hydraulics.flow_rate, self._hyd)

    def _set_friction(self, nsub: int | None = None) -> None:
        """Friction torques at the current WOB and the substeps they need (validated)."""
        fp = self.config.friction
        self.nsub = self.config.substeps(self._wob) if nsub is None else nsub
        static, coulomb = fp.torques(self._wob)
        self._fr = np.array([static, coulomb, fp.stribeck_speed, fp.stribeck_exponent,
                             flat_ratio(static, coulomb)])

    # ----------------------------------------------------------------- commands
    def command(self, commands: Commands) -> None:
        """Set the commands for the following steps. Every value is checked first: an
        out-of-range one raises ConfigError and changes nothing."""
        drive, axial = self.config.drive, self.config.axial
        speed, torque, wob = commands.speed_setpoint, commands.torque, commands.wob
        block, flow = commands.block_speed, commands.flow_rate
        if flow is not None:
            if self.config.hydraulics is None:
                raise ConfigError("cmd_flow_rate", "needs hydraulics.enabled: true")
            self.config.hydraulics.check_flow("cmd_flow_rate", flow)
        if axial is not None:
            if wob is not None:
                raise ConfigError("cmd_wob", "the WOB comes from the hoist with "
                                             "axial.enabled: command cmd_block_speed")
            if block is not None:
                axial.check_block_speed("cmd_block_speed", block)
        elif block is not None:
            raise ConfigError("cmd_block_speed", "needs axial.enabled: true")
        if speed is not None:
            _finite("cmd_speed", speed)
            drive.check_speed("cmd_speed", speed)
        if torque is not None:
            _finite("cmd_torque", torque)
            drive.check_torque("cmd_torque", torque)
        nsub = None
        if wob is not None and wob != self._wob:
            _finite("cmd_wob", wob)
            if not 0.0 <= wob <= MAX_WOB:
                raise ConfigError("cmd_wob", f"must be in [0, {MAX_WOB:g}] N, got {wob:g}")
            nsub = self.config.substeps(wob, name="cmd_wob")
        if speed is not None:
            self._ctl[C_SPEED] = speed
        if torque is not None:
            self._ctl[C_TORQUE] = torque
        if nsub is not None:
            self._wob = wob
            self._set_friction(nsub)
        if block is not None:
            self._ax[cp.A_VBLOCK] = block
        if flow is not None:
            self._hyd[hy.H_QCMD] = flow

    @property
    def speed_setpoint(self) -> float:
        """Current top-drive speed setpoint, rad/s."""
        return float(self._ctl[C_SPEED])

    @property
    def torque_command(self) -> float:
        """Current motor torque command, N·m."""
        return float(self._ctl[C_TORQUE])

    @property
    def wob(self) -> float:
        """Current weight on bit, N (with axial dynamics: the bit-rock force)."""
        if self.config.axial is not None:
            return self.outputs().wob
        return self._wob

    @property
    def block_speed_command(self) -> float:
        """Current block speed command, m/s (0.0 without axial dynamics)."""
        return float(self._ax[cp.A_VBLOCK])

    @property
    def flow_rate_command(self) -> float:
        """Current flow rate command, m³/s (0.0 without hydraulics)."""
        return 0.0 if self._hyd is None else float(self._hyd[hy.H_QCMD])

    @property
    def motor_stalled(self) -> bool | None:
        """Whether the mud motor's rotor is stalled (None without a motor)."""
        if self.config.motor is None:
            return None
        return bool(self._modes[cp.MOTOR] == 0)

    @property
    def friction_torques(self) -> tuple[float, float]:
        """Current (Ma, M0), N·m."""
        return float(self._fr[0]), float(self._fr[1])

    # ----------------------------------------------------------------- stepping
    @property
    def time(self) -> float:
        """Simulated time, s (step_count · dt, no accumulated rounding)."""
        return self.step_count * self.dt

    def set_step_count(self, step: int) -> None:
        """Set the step number, hence the time (``step`` · dt), keeping the state: a clock
        set back (0) or kept across a reset of the state."""
        if step < 0:
            raise ValueError(f"step count must be >= 0, got {step}")
        self.step_count = int(step)

    def step(self, commands: Commands | None = None) -> Outputs | DrillingOutputs:
        """Advance one step of ``dt`` and return the outputs at its end."""
        if commands is not None:
            self.command(commands)
        self._advance(1, 1, self._row)
        return self._tuple(*self._row[0].tolist())

    def run(self, n_steps: int, every: int = 1, commands: Commands | None = None) -> np.ndarray:
        """Advance ``n_steps`` steps; rows (OUTPUT_FIELDS) after every step number that is a
        multiple of ``every`` (counted from t = 0), so blocks line up on one time grid."""
        if commands is not None:
            self.command(commands)
        first = self.step_count + 1
        count = (self.step_count + n_steps) // every - (first - 1) // every
        out = np.empty((count, self.width))
        self._advance(n_steps, every, out)
        return out

    def run_pair(self, other: RigModel, n_steps: int,
                 every: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """``run`` of this model and ``other`` together (``integrator.advance_pair``): the
        same rows and states as two ``run`` calls, in 0.65-0.9 of their time. Both
        need ``pairs_with``; if either state stops being finite, both models still end
        their steps (the faulty one at its last finite state) and StateError is raised."""
        if not self.pairs_with(other):
            raise ValueError("run_pair needs two models of two inertias without axial "
                             "dynamics, with the same drive, rate, substeps and step count")
        first = self.step_count + 1
        count = (self.step_count + n_steps) // every - (first - 1) // every
        outs = np.empty((count, self.width)), np.empty((count, other.width))
        befores = self._before_advance(), other._before_advance()
        modes = np.array([self._mode, other._mode])
        advance_pair(self._x, other._x, modes, self._arrays, other._arrays, self._fr,
                     other._fr, self._drive, self._ctl, other._ctl, self.dt, self.nsub,
                     n_steps, every, self.step_count, *outs, self._work, other._work)
        faults = (self._after_advance(befores[0], n_steps, outs[0], int(modes[0])),
                  other._after_advance(befores[1], n_steps, outs[1], int(modes[1])))
        for fault in faults:
            if fault is not None:
                raise StateError(fault)
        return outs

    def pairs_with(self, other: RigModel) -> bool:
        """Whether ``run_pair`` can advance this model and ``other`` together."""
        return (self.config.axial is None and other.config.axial is None
                and self._n == other._n == 2 and self._drive == other._drive
                and self.dt == other.dt and self.nsub == other.nsub
                and self.step_count == other.step_count)

    def _advance(self, n_steps: int, every: int, out: np.ndarray) -> None:
        """Integrate; a non-finite state or output is never handed out: the state goes back
        to the last finite one and StateError says when it happened."""
        before = self._before_advance()
        if self.config.axial is None:
            mode = advance(self._x, self._mode, *self._arrays, self._fr, self._drive,
                           self._ctl, self.dt, self.nsub, n_steps, every, self.step_count,
                           out, self._work)
        else:
            mode = self._modes.copy()
            cp.advance_coupled(self._x, mode, *self._arrays, self._fr, self._drive,
                               self._ctl, *self._axial_arrays, self._ax, self._surface(),
                               self._path, self._hyd, self.dt, self.nsub, n_steps, every,
                               self.step_count, out, self._work)
        fault = self._after_advance(before, n_steps, out, mode)
        if fault is not None:
            raise StateError(fault)

    def _surface(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The cut surface's arrays for the coupled loop, None without the delay."""
        return (self._surf, self._rg) if self._regen else None

    def _before_advance(self) -> np.ndarray:
        """The state before integrating (StateError if the model has a fault)."""
        if self.fault:
            raise StateError(self.fault)
        if self._regen:
            self._surface_before = self._surf.copy(), self._rg.copy()
        if self._hyd is not None:
            self._pump_before = float(self._hyd[hy.H_QPUMP])
        return self._x.copy()

    def _after_advance(self, before: np.ndarray, n_steps: int, out: np.ndarray,
                       mode: int | np.ndarray) -> str | None:
        """Take the mode(s) and the step count after ``n_steps``, or if the state or a row
        is not finite, go back to ``before`` and return the fault."""
        if not (np.isfinite(self._x).all() and np.isfinite(out).all()):
            self._x[:] = before
            if self._regen:
                self._surf[:], self._rg[:] = self._surface_before
            if self._hyd is not None:
                self._hyd[hy.H_QPUMP] = self._pump_before
            self.fault = (f"the state stopped being finite between t = {self.time:.6g} s and "
                          f"{(self.step_count + n_steps) * self.dt:.6g} s; stepping stopped "
                          f"(reset or change a parameter)")
            return self.fault
        if self.config.axial is None:
            self._mode = mode
        else:
            self._modes[:] = mode
            self._mode = int(mode[cp.TORSION])
        self.step_count += n_steps
        return None

    def kernel_inputs(self) -> KernelInputs:
        """The torsional step loop's inputs of this model (ValueError with axial dynamics,
        whose loop is ``coupled.advance_coupled``)."""
        if self.config.axial is not None:
            raise ValueError("kernel_inputs: the torsional model only (axial.enabled: false)")
        return KernelInputs(x=self._x.copy(), mode=int(self._mode), fr=self._fr.copy(),
                            ctl=self._ctl.copy(), nsub=int(self.nsub), step=self.step_count,
                            chain=self._arrays, drive=self._drive, dt=self.dt)

    def outputs(self) -> Outputs | DrillingOutputs:
        """Outputs at the current state without stepping."""
        row = np.zeros(self.width)
        if self.config.axial is None:
            write_outputs(self._x, self._mode, self.time, *self._arrays, self._fr,
                          self._drive, self._ctl, self.dt, row)
        else:
            cp.write_axial(self._x, self._modes, self.time, *self._arrays, self._fr.copy(),
                           self._drive, self._ctl, self.dt, self._ax, self._surface(),
                           self._hyd, row)
        return self._tuple(*row.tolist())

    def bit_load(self) -> float:
        """Torque the string applies to the bit if it were held still, N·m."""
        return float(bit_load(self._x, self.config.chain.stiffness, self.config.chain.damping,
                              self._n))

    @property
    def state(self) -> np.ndarray:
        """Copy of [angles (rad), speeds (rad/s), PI integral (rad)]."""
        return self._x.copy()

    @property
    def surface(self) -> np.ndarray | None:
        """With ``bit.regenerative``: copy of the cut surface's nodes (m, a ring of the last
        revolution of bit angle, node j at slot j mod its length), else None."""
        if not self._regen:
            return None
        return self._surf.copy()


def _finite(name: str, value: float) -> None:
    if not math.isfinite(value):
        raise ConfigError(name, f"must be finite, got {value}")
