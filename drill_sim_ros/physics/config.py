"""The model's parameters: names, types, units, defaults and ranges, and their validation.

``PARAMETERS`` holds everything that shapes the simulated rig (string, axial dynamics, well,
bit, top drive, friction, step and output rates); :class:`RigConfig` checks a set of them as
a whole and derives the model. The ``rig`` node adds its run-time parameters to this table
(:mod:`drill_sim_ros.rig_parameters`: the one table of a rig parameter file). With no
values at all the defaults are the paper's case (Table 1 text values, top drive at 50 rad/s).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..catalogue import whole_steps
from ..paramspec import INF, ParamSpec, validate
from .axial import GRAVITY, AxialModel, Well, axial_from_geometry, axial_from_lumped
from .bitrock import BIT_MODELS, BitParams
from .chain import Chain, chain_from_geometry, chain_from_lumped
from .drive import DRIVE_MODES, DriveParams
from .errors import ConfigError
from .friction import FrictionParams
from .hydraulics import LOSS_MODES, HydraulicParams, geometry_losses, string_volume
from .instruments import SensorParams
from .integrator import MAX_H_LAMBDA, substeps
from .motor import MotorParams
from .sensors import SENSOR_PARAMETERS
from .survey import StringOnPath, Survey, WellPath
from .telemetry import TELEMETRY_PARAMETERS

__all__ = ["PARAMETERS", "SPECS", "ConfigError", "ParamSpec", "RigConfig", "validate_values"]


#: Upper bounds that keep every state finite for any accepted input (a large top drive has
#: about 1e5 N·m and 20 rad/s; a heavy string puts about 1e6 N on the bit).
MAX_TORQUE = 1.0e8  # N·m: torque limit, friction torques
MAX_SPEED = 1.0e4  # rad/s: speed setpoints
MAX_WOB = 1.0e8  # N: weight on bit
MAX_BLOCK_SPEED = 100.0  # m/s: block speed commands
#: Most RK4 substeps one physics step may need (the step's work is bounded by it).
MAX_SUBSTEPS = 10_000
#: kg/m³: the lightest fluid the hydraulics take (foams and aerated muds are hundreds of
#: kg/m³; below a few kg/m³ the losses vanish and the mud column has no meaning).
MIN_CIRCULATED_DENSITY = 10.0


def _p(*args: Any, **kw: Any) -> ParamSpec:
    return ParamSpec(*args, **kw)


def _geometry(name: str, default: float, unit: str, text: str, high: float) -> ParamSpec:
    """A ``string.model: geometry`` dimension: a structural double in [0, ``high``]."""
    return ParamSpec(f"string.{name}", "double", default, unit, f"geometry: {text}", 0.0, high,
                     structural=True)


PARAMETERS: tuple[ParamSpec, ...] = (
    _p("rate_hz", "double", 1000.0, "Hz", "physics step rate (step size 1/rate_hz)",
       1.0, 100000.0, structural=True),
    # Drill string (eqs (1)-(3) or explicit lumped elements).
    _p("string.model", "string", "lumped", "", "how the string is given: lumped or geometry",
       choices=("lumped", "geometry"), structural=True),
    _p("string.inertia", "double_array", [2900.0, 388.0], "kg*m^2",
       "lumped: N+1 inertias, top drive first, bit last", structural=True),
    _p("string.stiffness", "double_array", [432.0], "N*m/rad",
       "lumped: N torsional spring stiffnesses, top to bottom", structural=True),
    _p("string.damping", "double_array", [0.0], "N*m*s/rad",
       "lumped: N relative (spring-parallel) dampers", structural=True),
    _p("string.ground_damping", "double_array", [18.0, 18.0], "N*m*s/rad",
       "lumped: N+1 absolute dampers to ground (b of eq. (6))", structural=True),
    _geometry("length", 2500.0, "m", "drill-pipe length L1", 1e5),
    _geometry("pipe_outer_diameter", 0.127, "m", "pipe outer diameter", 10.0),
    _geometry("pipe_inner_diameter", 0.108, "m", "pipe inner diameter", 10.0),
    _geometry("collar_length", 428.9, "m", "drill-collar length L2", 1e5),
    _geometry("collar_outer_diameter", 0.180, "m", "collar outer diameter", 10.0),
    _geometry("collar_inner_diameter", 0.103, "m", "collar inner diameter", 10.0),
    _geometry("shear_modulus", 7.96e10, "Pa", "shear modulus G", 1e13),
    _geometry("density", 7800.0, "kg/m^3", "steel density rho", 1e5),
    _geometry("bit_inertia", 1.0, "kg*m^2", "bit inertia J_bit", 1e6),
    _geometry("damping_per_length", 0.0216, "N*m*s/rad/m",
              "viscous damping per metre b_f (eq. (2))", 1e6),
    _p("string.elements", "integer", 1, "", "geometry: number of pipe elements N",
       1, 2000, structural=True),
    # Axial dynamics, hoisting, the well and the bit-rock law (axial.enabled: true).
    _p("axial.enabled", "bool", False, "",
       "axial dynamics, hoisting and drilling; false = the torsional model alone",
       structural=True, read_only=True),
    _p("string.mass", "double_array", [45600.0, 80150.0], "kg",
       "lumped, axial: N+1 node masses, top first", structural=True),
    _p("string.axial_stiffness", "double_array", [294600.0], "N/m",
       "lumped, axial: N axial spring stiffnesses", structural=True),
    _p("string.axial_damping", "double_array", [6000.0], "N*s/m",
       "lumped, axial: N relative axial dampers", structural=True),
    _geometry("youngs_modulus", 2.1e11, "Pa", "axial: Young's modulus E", 1e13),
    _geometry("axial_damping_per_length", 1.5e7, "N*s/m",
              "axial: relative damper of one metre of pipe (Kelvin-Voigt)", 1e12),
    _geometry("bit_mass", 100.0, "kg", "axial: bit mass (at the last node with the collar)",
              1e6),
    _p("mud.density", "double", 1200.0, "kg/m^3",
       "axial: mud density (buoyancy factor 1 - rho_mud/rho_steel)", 0.0, 1e5,
       structural=True),
    _p("well.inclination", "double", 0.0, "deg", "axial: constant well inclination",
       0.0, 90.0, structural=True),
    _p("well.survey_md", "double_array", [0.0], "m",
       "axial: survey stations' measured depths, 0 first, increasing (one station: no "
       "survey, the constant well.inclination)", structural=True),
    _p("well.survey_inclination", "double_array", [0.0], "deg",
       "axial: survey inclination at each station, 0-180", structural=True),
    _p("well.survey_azimuth", "double_array", [0.0], "deg",
       "axial: survey azimuth at each station", structural=True),
    _p("well.friction_coefficient", "double", 0.0, "",
       "axial: soft-string friction coefficient along the string", 0.0, 2.0,
       structural=True),
    _p("well.friction_regularization", "double", 0.001, "m/s",
       "axial: speed below which the wall friction is viscous", 1e-6, 1.0, structural=True),
    _p("well.hole_depth", "double", 2929.9, "m", "axial: initial hole depth", 0.0, 1e5,
       structural=True),
    _p("well.bit_off_bottom", "double", 1.0, "m", "axial: bit height above bottom at t = 0",
       0.0, 1e4, structural=True),
    _p("hoist.line_stiffness", "double", 1.0e7, "N/m",
       "axial: drill-line stiffness (block to top node)", 1.0, 1e12, structural=True),
    _p("hoist.block_speed", "double", 0.0, "m/s",
       "axial: initial block speed, positive lowers (also the cmd_block_speed topic)",
       -INF, INF),
    _p("hoist.max_block_speed", "double", 1.0, "m/s",
       "axial: largest accepted |block speed| (larger ones are rejected)", 0.0,
       MAX_BLOCK_SPEED),
    _p("bit.model", "string", "stribeck", "",
       "bit-rock law: stribeck (eq. (5)) or detournay (drag bit)", choices=BIT_MODELS,
       structural=True),
    _p("bit.radius", "double", 0.108, "m", "axial: bit radius a", 0.0, 10.0),
    _p("bit.intrinsic_energy", "double", 2.0e8, "Pa",
       "axial: rock intrinsic specific energy epsilon", 0.0, 1e11),
    _p("bit.cutting_ratio", "double", 0.6, "", "axial: cutting force ratio zeta", 0.0, 10.0),
    _p("bit.contact_strength", "double", 6.0e7, "Pa", "axial: contact strength sigma",
       0.0, 1e11),
    _p("bit.wearflat_length", "double", 0.0012, "m", "axial: wear-flat length l", 0.0, 1.0),
    _p("bit.friction_coefficient", "double", 0.6, "",
       "axial: bit-rock friction coefficient mu", 0.0, 10.0),
    _p("bit.geometry_factor", "double", 1.0, "", "axial: bit geometry factor gamma",
       0.0, 10.0),
    _p("bit.contact_stiffness", "double", 1.0e8, "N/m",
       "axial: bit-rock contact stiffness (the law's regularisation)", 0.0, 1e12),
    _p("bit.regenerative", "bool", False, "",
       "axial, detournay: depth of cut from the surface the blades leave (the delay)",
       structural=True),
    _p("bit.blades", "integer", 4, "", "axial, regenerative: number of blades n",
       1, 100, structural=True),
    _p("bit.surface_bins", "integer", 720, "",
       "axial, regenerative: surface nodes per revolution (angle resolution)", 8, 100000,
       structural=True),
    # Pumps, standpipe pressure and the mud motor (hydraulics.enabled: true).
    _p("hydraulics.enabled", "bool", False, "",
       "axial: mud pumps and the standpipe pressure of a compressible mud column",
       structural=True, read_only=True),
    _p("hydraulics.losses", "string", "geometry", "",
       "hydraulics: bore and annulus losses from the geometry (Blasius) or the coefficients",
       choices=LOSS_MODES, structural=True),
    _p("hydraulics.string_loss", "double", 2.4e9, "Pa*s^1.75/m^5.25",
       "hydraulics, coefficients: bore loss c_s of dP = c_s Q^1.75", 0.0, 1e15,
       structural=True),
    _p("hydraulics.annulus_loss", "double", 1.8e9, "Pa*s^1.75/m^5.25",
       "hydraulics, coefficients: annulus loss c_a of dP = c_a Q^1.75", 0.0, 1e15,
       structural=True),
    _p("mud.bulk_modulus", "double", 2.2e9, "Pa", "hydraulics: mud bulk modulus K",
       1e6, 1e11, structural=True),
    _p("mud.viscosity", "double", 0.03, "Pa*s",
       "hydraulics, geometry losses: mud plastic viscosity", 1e-4, 10.0, structural=True),
    _p("bit.nozzle_area", "double", 3.87e-4, "m^2",
       "hydraulics: total flow area of the bit nozzles (Cd 0.95)", 1e-6, 1.0,
       structural=True),
    _p("pumps.flow_rate", "double", 0.0333, "m^3/s",
       "hydraulics: initial pump flow rate (also the cmd_flow_rate topic)", 0.0, INF),
    _p("pumps.max_flow_rate", "double", 0.07, "m^3/s",
       "hydraulics: largest accepted flow rate (larger commands are rejected)", 0.0, 10.0),
    _p("pumps.ramp", "double", 0.005, "m^3/s^2",
       "hydraulics: largest rate of change of the pumps' flow", 1e-9, INF),
    _p("motor.enabled", "bool", False, "",
       "hydraulics: a positive-displacement mud motor between the last node and the bit",
       structural=True, read_only=True),
    _p("motor.displacement", "double", 0.0189, "m^3/rev",
       "motor: volume per rotor revolution D", 1e-6, 10.0, structural=True),
    _p("motor.efficiency", "double", 0.8, "", "motor: torque efficiency eff",
       0.01, 1.0, structural=True),
    _p("motor.leakage", "double", 1.6e-9, "m^3/s/Pa",
       "motor: leakage past the seal lines per Pa of differential pressure L", 1e-15, 1e-3,
       structural=True),
    _p("motor.max_differential_pressure", "double", 6.2e6, "Pa",
       "motor: largest differential pressure; more torque stalls the rotor", 1e3, 1e9,
       structural=True),
    _p("motor.restart_fraction", "double", 0.5, "",
       "motor: a stalled rotor turns again below this fraction of its stall torque",
       0.0, 1.0, structural=True),
    # Top drive.
    _p("drive.mode", "string", "ideal_speed", "",
       "top drive: ideal_speed, pi_speed or torque", choices=DRIVE_MODES, structural=True),
    _p("drive.inertia", "double", 2900.0, "kg*m^2", "geometry: top-drive inertia J1",
       0.0, 1e6, structural=True),
    _p("drive.speed_setpoint", "double", 50.0, "rad/s", "initial top-drive speed setpoint",
       -INF, INF),
    _p("drive.torque", "double", 0.0, "N*m", "initial motor torque command (torque mode)",
       -INF, INF),
    _p("drive.kp", "double", 38000.0, "N*m*s/rad", "pi_speed: proportional gain", 0.0, 1e9),
    _p("drive.ki", "double", 100000.0, "N*m/rad", "pi_speed: integral gain", 0.0, 1e10),
    _p("drive.torque_limit", "double", 100000.0, "N*m",
       "motor torque limit |M|; larger torque commands are rejected", 0.0, MAX_TORQUE),
    _p("drive.max_speed", "double", 100.0, "rad/s",
       "largest accepted |speed setpoint| (larger ones are rejected)", 0.0, MAX_SPEED),
    # Bit friction, eqs (4)-(5).
    _p("friction.static_torque", "double", 57950.0, "N*m", "Ma: static friction torque",
       0.0, MAX_TORQUE),
    _p("friction.coulomb_torque", "double", 37000.0, "N*m",
       "M0: Coulomb friction torque (<= Ma)", 0.0, MAX_TORQUE),
    _p("friction.stribeck_speed", "double", 1.0, "rad/s", "ws: Stribeck speed (> 0)",
       0.0, INF),
    _p("friction.stribeck_exponent", "double", 1.0, "", "sigma: Stribeck exponent (eq. (5))",
       0.1, 4.0),
    _p("friction.bit_radius", "double", 0.0, "m",
       "R > 0: friction from WOB, Ma = mu_s*R*WOB, M0 = mu_c*R*WOB", 0.0, 10.0),
    _p("friction.static_coefficient", "double", 0.8, "", "mu_s (with bit_radius > 0)",
       0.0, 10.0),
    _p("friction.coulomb_coefficient", "double", 0.5, "", "mu_c (with bit_radius > 0; <= mu_s)",
       0.0, 10.0),
    _p("friction.wob", "double", 100000.0, "N",
       "weight on bit (with bit_radius > 0; also the cmd_wob topic)", 0.0, MAX_WOB),
    # The output rate stays with the model: output rows sample the model's steps, one every
    # rate_hz/publish_rate_hz steps, so it must divide rate_hz, a check between two values
    # that sits with the model's other cross-checks. Scope "node": the rig node publishes
    # at this rate; the dynamics do not depend on it.
    _p("publish_rate_hz", "double", 100.0, "Hz",
       "output publish rate; must divide rate_hz into whole steps",
       0.0, 100000.0, scope="node"),
    # The rig's instruments (sensors.enabled: true): surface sensors, telemetry, memory.
    *SENSOR_PARAMETERS,
    *TELEMETRY_PARAMETERS,
)

SPECS: dict[str, ParamSpec] = {spec.name: spec for spec in PARAMETERS}
_AXIAL_GEOMETRY = ("string.youngs_modulus", "string.axial_damping_per_length",
                   "string.bit_mass")
_AXIAL_SHARED = ("string.length", "string.pipe_outer_diameter", "string.pipe_inner_diameter",
                 "string.collar_length", "string.collar_outer_diameter",
                 "string.collar_inner_diameter", "string.density", "string.elements")
_GEOMETRY = [s.name for s in PARAMETERS if s.name.startswith("string.") and s.kind != "double_array"
             and s.name != "string.model" and s.name not in _AXIAL_GEOMETRY]


#: Parameters behind each term of the substep count, the likeliest culprit first.
_FRICTION_TERM = ("friction.stribeck_speed", "friction.static_torque", "friction.coulomb_torque",
                  "friction.stribeck_exponent", "friction.wob", "friction.bit_radius",
                  "friction.static_coefficient", "friction.coulomb_coefficient",
                  "string.inertia", "string.bit_inertia", "rate_hz")
_CHAIN_TERM = ("string.stiffness", "string.inertia", "string.damping", "string.ground_damping",
               "string.elements", "string.length", "string.shear_modulus", "string.density",
               "string.pipe_outer_diameter", "string.pipe_inner_diameter",
               "string.collar_length", "string.collar_outer_diameter",
               "string.collar_inner_diameter", "string.bit_inertia",
               "string.damping_per_length", "drive.inertia", "rate_hz")
_PI_TERM = ("drive.kp", "drive.ki")
_AXIAL_TERM = ("bit.contact_stiffness", "hoist.line_stiffness", "string.axial_stiffness",
               "string.axial_damping", "string.mass", "string.axial_damping_per_length",
               "string.youngs_modulus", "well.friction_regularization",
               "well.friction_coefficient", "string.elements", "rate_hz")


def validate_values(values: Mapping[str, Any]) -> dict[str, Any]:
    """Type- and range-check named values; unknown names are errors. Returns coerced copies."""
    return validate(SPECS, values)


@dataclass(frozen=True)
class RigConfig:
    """A validated rig configuration: the full parameter map and the model derived from it."""

    values: dict[str, Any]
    chain: Chain = field(repr=False)
    friction: FrictionParams
    drive: DriveParams
    axial: AxialModel | None = None  # axial dynamics and drilling, None when disabled
    hydraulics: HydraulicParams | None = None  # pumps and pressure, None when disabled
    motor: MotorParams | None = None  # the mud motor, None without one
    sensors: SensorParams | None = None  # the rig's instruments, None with sensors.enabled false

    @property
    def rate_hz(self) -> float:
        """Physics step rate, Hz."""
        return self.values["rate_hz"]

    @classmethod
    def from_params(cls, params: Mapping[str, Any] | None = None) -> RigConfig:
        """Defaults overridden by ``params`` (flat ROS names of this table); raises
        ConfigError. A whole rig parameter file, with the node's run-time names too, goes
        through :class:`drill_sim_ros.rig_parameters.RigSettings`."""
        values = {spec.name: spec.default for spec in PARAMETERS}
        given = validate_values(params or {})
        values.update(given)
        return cls._build(values, given)

    def with_updates(self, params: Mapping[str, Any]) -> RigConfig:
        """A copy with some values changed, re-validated as a whole."""
        values = dict(self.values)
        given = validate_values(params)
        values.update(given)
        same_chain = all(values[s.name] == self.values[s.name] for s in PARAMETERS
                         if s.structural and s.name.startswith(("string.", "drive.inertia")))
        return self._build(values, given, self.chain if same_chain else None)

    def substeps(self, wob: float | None = None, name: str | None = None,
                 changed: Iterable[str] = ()) -> int:
        """RK4 substeps per step at weight on bit ``wob`` (N; default ``friction.wob``):
        enough for the fastest linear mode (chain and PI loop) and the Stribeck slope of
        eq. (5) at the bit. More than MAX_SUBSTEPS (or a rate that is not finite) is a
        ConfigError naming ``name``, else the changed parameter or the dominant term's."""
        axial = self.axial
        pi = self.drive.mode == "pi_speed"
        linear, static, slope = self._torsional_rates(wob)
        if axial is None:
            extra = 0.0
        else:
            rate_axial, rate_wall = axial.rates(self.chain.inertia, self.drive.max_speed)
            linear += rate_wall
            extra = max(0.0, rate_axial - linear)
        need = (linear + slope + extra) / self.rate_hz / MAX_H_LAMBDA
        if math.isfinite(static) and math.isfinite(need) and need <= MAX_SUBSTEPS:
            return substeps(1.0 / self.rate_hz, linear + slope + extra)
        if extra > 0.0 and not extra <= slope:
            raise ConfigError(name or next((n for n in changed if n in _AXIAL_TERM), None)
                              or _AXIAL_TERM[0],
                              f"needs {need:.3g} RK4 substeps per {1e3 / self.rate_hz:g} ms "
                              f"step (limit {MAX_SUBSTEPS}): the axial chain is "
                              f"{extra:.3g} 1/s")
        term, group = (("the Stribeck slope (Ma - M0)/(ws J_bit)", _FRICTION_TERM)
                       if not slope <= linear else
                       ("the stiffest torsional mode", _CHAIN_TERM) if not pi
                       else ("the chain with the PI loop", _PI_TERM + _CHAIN_TERM))
        culprit = name or next((n for n in changed if n in group), None) or group[0]
        if self.values["string.model"] == "geometry" and culprit == "string.stiffness":
            culprit = "string.elements"
        rate = max(linear, slope)
        raise ConfigError(culprit, f"needs {need:.3g} RK4 substeps per {1e3 / self.rate_hz:g} "
                                   f"ms step (limit {MAX_SUBSTEPS}): {term} is {rate:.3g} 1/s")

    def _torsional_rates(self, wob: float | None = None) -> tuple[float, float, float]:
        """(the fastest linear mode (chain and PI loop), 1/s; the bit's static torque, N·m;
        the Stribeck slope of eq. (5) at the bit, 1/s) at weight on bit ``wob`` (N; default
        ``friction.wob``; with axial dynamics twice the string's weight on the bit)."""
        f = self.friction
        axial = self.axial
        pi = self.drive.mode == "pi_speed"
        linear = self.chain.linear_rate(self.drive.kp, self.drive.ki) if pi else \
            self.chain.linear_rate()
        inertia = self.chain.inertia[-1]
        if axial is None:
            static, coulomb = f.torques(self.values["friction.wob"] if wob is None else wob)
        else:  # the Stribeck slope at twice the string's weight on the bit
            load = 2.0 * axial.buoyed_weight
            static, coulomb = (load * f.static_coefficient * f.bit_radius,
                               load * f.coulomb_coefficient * f.bit_radius)
            if axial.bit.model == "detournay":
                static = coulomb = 0.0
        slope = (static - coulomb) * max(1.0, f.stribeck_exponent) / f.stribeck_speed / inertia
        return linear, static, slope

    def path_rates(self) -> tuple[float, float]:
        """With axial dynamics, the parts of the substep count's rate that do not come from
        the wall friction, 1/s: (torsional: the fastest linear mode and the Stribeck slope;
        axial: the axial chain on its springs, the indentation's settling, and the same
        slope). On a surveyed well the kernel adds the wall friction's rates at each step's
        state to these (``coupled.path_substeps``)."""
        linear, _, slope = self._torsional_rates()
        rate_axial, _ = self.axial.rates(self.chain.inertia, self.drive.max_speed,
                                         wall=False)
        return linear + slope, rate_axial + slope

    def structural_differences(self, other: RigConfig) -> list[str]:
        """Names of structural parameters whose values differ from ``other``'s."""
        return [s.name for s in PARAMETERS
                if s.structural and self.values[s.name] != other.values[s.name]]

    @classmethod
    def _build(cls, v: dict[str, Any], given: Iterable[str] = (),
               chain: Chain | None = None) -> RigConfig:
        """Derive the model from the values ``v``; ``given`` names the values the caller
        set (errors name them first); ``chain`` is reused when its parameters are unchanged
        (it caches its eigenvalues)."""
        if chain is None and v["string.model"] == "lumped":
            chain = chain_from_lumped(v["string.inertia"], v["string.stiffness"],
                                      v["string.damping"], v["string.ground_damping"])
        elif chain is None:
            chain = chain_from_geometry(**{n.split(".", 1)[1]: v[n] for n in _GEOMETRY},
                                        drive_inertia=v["drive.inertia"])
        friction = FrictionParams(
            static_torque=v["friction.static_torque"],
            coulomb_torque=v["friction.coulomb_torque"],
            stribeck_speed=v["friction.stribeck_speed"],
            stribeck_exponent=v["friction.stribeck_exponent"],
            bit_radius=v["friction.bit_radius"],
            static_coefficient=v["friction.static_coefficient"],
            coulomb_coefficient=v["friction.coulomb_coefficient"],
            wob=v["friction.wob"],
        )
        friction.check()
        drive = DriveParams(
            mode=v["drive.mode"], kp=v["drive.kp"], ki=v["drive.ki"],
            torque_limit=v["drive.torque_limit"], max_speed=v["drive.max_speed"],
        )
        drive.check_speed("drive.speed_setpoint", v["drive.speed_setpoint"])
        drive.check_torque("drive.torque", v["drive.torque"])
        publish, rate = v["publish_rate_hz"], v["rate_hz"]
        if publish <= 0.0 or publish > rate:
            raise ConfigError("publish_rate_hz", f"must be in (0, rate_hz = {rate:g}], "
                                                 f"got {publish:g}")
        whole_steps("publish_rate_hz", publish, rate)
        axial = _axial_model(v, chain, friction) if v["axial.enabled"] else None
        hydraulics = _hydraulics(v) if v["hydraulics.enabled"] else None
        motor = _motor(v, chain) if v["motor.enabled"] else None
        sensors = SensorParams.from_values(v) if v["sensors.enabled"] else None
        config = cls(values=v, chain=chain, friction=friction, drive=drive, axial=axial,
                     hydraulics=hydraulics, motor=motor, sensors=sensors)
        config.substeps(changed=given)  # the work per step stays bounded
        return config


def _check_surface_step(rate: float, max_speed: float, blades: int, bins: int) -> None:
    """Regenerative cutting reads the rock 2 pi/n behind the blades from the surface's nodes
    set by the end of the last step: a step that turns the bit more than 2 pi/n - Delta (at
    drive.max_speed) would read the newest node instead of the rock ahead."""
    reach = 2.0 * math.pi / blades - 2.0 * math.pi / bins
    if max_speed / rate > reach:
        raise ConfigError("rate_hz", f"must be >= {max_speed / reach:.6g} Hz with "
                                     f"bit.regenerative: a step at drive.max_speed "
                                     f"({max_speed:g} rad/s) turns the bit "
                                     f"{max_speed / rate:.3g} rad, more than 2 pi/bit.blades "
                                     f"- 2 pi/bit.surface_bins = {reach:.3g} rad "
                                     f"({blades} blades, {bins} bins), got {rate:g}")


def _axial_model(v: dict[str, Any], chain: Chain, friction: FrictionParams) -> AxialModel:
    """The axial chain, well, bit and hoist of ``axial.enabled: true`` (validated)."""
    n = len(chain.inertia)
    if v["string.model"] == "lumped":
        axial_chain = axial_from_lumped(v["string.mass"], v["string.axial_stiffness"],
                                        v["string.axial_damping"], n,
                                        v["string.pipe_outer_diameter"] / 2.0)
    else:
        axial_chain = axial_from_geometry(
            **{k.split(".", 1)[1]: v[k] for k in _AXIAL_SHARED},
            youngs_modulus=v["string.youngs_modulus"], bit_mass=v["string.bit_mass"],
            damping_per_length=v["string.axial_damping_per_length"])
    if v["mud.density"] >= v["string.density"]:
        raise ConfigError("mud.density", f"must be below string.density "
                                         f"({v['string.density']:g} kg/m^3: the string would "
                                         f"float), got {v['mud.density']:g}")
    bit = BitParams(model=v["bit.model"], radius=v["bit.radius"],
                    intrinsic_energy=v["bit.intrinsic_energy"],
                    cutting_ratio=v["bit.cutting_ratio"],
                    contact_strength=v["bit.contact_strength"],
                    wearflat_length=v["bit.wearflat_length"],
                    friction_coefficient=v["bit.friction_coefficient"],
                    geometry_factor=v["bit.geometry_factor"],
                    contact_stiffness=v["bit.contact_stiffness"],
                    regenerative=v["bit.regenerative"], blades=v["bit.blades"],
                    surface_bins=v["bit.surface_bins"])
    bit.check()
    if bit.regenerative:
        _check_surface_step(v["rate_hz"], v["drive.max_speed"], bit.blades, bit.surface_bins)
    if bit.model == "stribeck" and friction.bit_radius <= 0.0:
        raise ConfigError("friction.bit_radius", "must be > 0 with axial.enabled and "
                                                 "bit.model stribeck (the torque comes from "
                                                 "the WOB)")
    survey = Survey.from_lists(v["well.survey_md"], v["well.survey_inclination"],
                               v["well.survey_azimuth"])
    layout = None
    if survey is not None:
        if v["string.model"] != "geometry":
            raise ConfigError("well.survey_md", "needs string.model: geometry (the nodes' "
                                                "places along the path)")
        buoyed = axial_chain.mass * GRAVITY * (1.0 - v["mud.density"] / v["string.density"])
        layout = StringOnPath.build(WellPath(survey), buoyed, v["string.length"],
                                    v["string.collar_length"])
        axial_chain = layout.contact_radii(axial_chain, v["string.pipe_outer_diameter"] / 2.0)
    well = Well(inclination=v["well.inclination"],
                friction_coefficient=v["well.friction_coefficient"],
                friction_regularization=v["well.friction_regularization"],
                mud_density=v["mud.density"], steel_density=v["string.density"])
    model = AxialModel(chain=axial_chain, well=well, bit=bit,
                       line_stiffness=v["hoist.line_stiffness"],
                       block_speed=v["hoist.block_speed"],
                       max_block_speed=v["hoist.max_block_speed"],
                       hole_depth=v["well.hole_depth"], bit_off_bottom=v["well.bit_off_bottom"],
                       layout=layout)
    model.check_block_speed("hoist.block_speed", v["hoist.block_speed"])
    if v["well.bit_off_bottom"] > v["well.hole_depth"]:
        raise ConfigError("well.bit_off_bottom", f"must not exceed well.hole_depth "
                                                 f"({v['well.hole_depth']:g} m)")
    return model


def _hydraulics(v: dict[str, Any]) -> HydraulicParams:
    """The pumps and the mud column of ``hydraulics.enabled: true`` (validated)."""
    if not v["axial.enabled"]:
        raise ConfigError("hydraulics.enabled", "needs axial.enabled: true")
    if not v["mud.density"] >= MIN_CIRCULATED_DENSITY:
        raise ConfigError("mud.density", f"must be at least {MIN_CIRCULATED_DENSITY:g} kg/m^3 "
                                         f"with hydraulics.enabled (the mud's losses), got "
                                         f"{v['mud.density']:g}")
    geometry = dict(length=v["string.length"], pipe_outer=v["string.pipe_outer_diameter"],
                    pipe_inner=v["string.pipe_inner_diameter"],
                    collar_length=v["string.collar_length"],
                    collar_outer=v["string.collar_outer_diameter"],
                    collar_inner=v["string.collar_inner_diameter"])
    if v["hydraulics.losses"] == "geometry":
        string, annulus = geometry_losses(**geometry, hole_diameter=2.0 * v["bit.radius"],
                                          density=v["mud.density"],
                                          viscosity=v["mud.viscosity"])
    else:
        string, annulus = v["hydraulics.string_loss"], v["hydraulics.annulus_loss"]
    volume = string_volume(geometry["length"], geometry["pipe_inner"],
                           geometry["collar_length"], geometry["collar_inner"])
    if volume <= 0.0:
        raise ConfigError("string.pipe_inner_diameter", "the string's bore volume must be "
                                                        "> 0 with hydraulics.enabled")
    params = HydraulicParams(flow_rate=v["pumps.flow_rate"],
                             max_flow_rate=v["pumps.max_flow_rate"], ramp=v["pumps.ramp"],
                             bulk_modulus=v["mud.bulk_modulus"], volume=volume,
                             string_loss=string, annulus_loss=annulus,
                             nozzle_area=v["bit.nozzle_area"], density=v["mud.density"])
    params.check_flow("pumps.flow_rate", v["pumps.flow_rate"])
    return params


def _motor(v: dict[str, Any], chain: Chain) -> MotorParams:
    """The mud motor of ``motor.enabled: true`` (validated)."""
    if not v["hydraulics.enabled"]:
        raise ConfigError("motor.enabled", "needs hydraulics.enabled: true")
    if chain.elements < 2:
        raise ConfigError("motor.enabled", "needs at least 2 string elements (the motor's "
                                           "housing is the node above the bit)")
    if chain.damping[-1] != 0.0:
        raise ConfigError("string.damping", "the last relative damper must be 0 with "
                                            "motor.enabled (the rotor drives that element)")
    motor = MotorParams(displacement=v["motor.displacement"], efficiency=v["motor.efficiency"],
                        leakage=v["motor.leakage"],
                        max_differential_pressure=v["motor.max_differential_pressure"],
                        restart_fraction=v["motor.restart_fraction"])
    motor.check()
    return motor
