"""Property tests: whatever parameters and commands are given, the model either refuses them
with a ConfigError naming what is wrong (and changes nothing) or steps with bounded work and a
finite state."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from drill_sim_ros.physics import Commands, ConfigError, RigConfig, RigModel
from drill_sim_ros.physics.config import MAX_SUBSTEPS, SPECS

#: any double, the extremes included
ANY = st.floats(allow_nan=True, allow_infinity=True) | st.sampled_from(
    [0.0, -0.0, 1e-300, 1e-7, 1e300, 1e308, -1e308, 5e-324])
DOUBLES = [n for n, s in SPECS.items() if s.kind == "double" and s.scope == "physics"
           and not n.startswith("string.")]  # geometry dimensions only act with that model
LUMPED = ["string.inertia", "string.stiffness", "string.damping", "string.ground_damping"]


def _steps_finitely(config: RigConfig, model: RigModel, steps: int = 20) -> None:
    assert 1 <= model.nsub <= MAX_SUBSTEPS
    rows = model.run(steps)
    assert np.isfinite(rows).all() and np.isfinite(model.state).all()
    assert model.fault == ""


@settings(max_examples=150, deadline=None)
@given(st.dictionaries(st.sampled_from(DOUBLES), ANY, max_size=4),
       st.sampled_from(["ideal_speed", "pi_speed", "torque"]))
def test_any_parameters_are_refused_or_step_finitely(values, mode):
    values = dict(values)
    values["drive.mode"] = mode
    try:
        config = RigConfig.from_params(values)
    except ConfigError as exc:
        assert exc.name in SPECS and "\n" not in str(exc)
        return
    _steps_finitely(config, RigModel(config))


@settings(max_examples=80, deadline=None)
@given(st.sampled_from(LUMPED), st.lists(ANY, min_size=1, max_size=3))
def test_any_element_lists_are_refused_or_step_finitely(name, values):
    try:
        config = RigConfig.from_params({name: values})
    except ConfigError as exc:
        assert exc.name.startswith("string.") and "\n" not in str(exc)
        return
    _steps_finitely(config, RigModel(config))


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(st.sampled_from(["speed_setpoint", "torque", "wob"]), ANY),
                min_size=1, max_size=6),
       st.sampled_from(["ideal_speed", "pi_speed", "torque"]),
       st.sampled_from([0.0, 0.1, 10.0]))
def test_any_commands_are_refused_unchanged_or_step_finitely(commands, mode, radius):
    config = RigConfig.from_params({"drive.mode": mode, "friction.bit_radius": radius,
                                    "drive.torque_limit": 1e8, "drive.max_speed": 1e4})
    model = RigModel(config)
    for field, value in commands:
        before = (model.speed_setpoint, model.torque_command, model.wob, model.nsub,
                  model.friction_torques)
        try:
            model.command(Commands(**{field: value}))
        except ConfigError as exc:
            assert exc.name.startswith("cmd_") and "\n" not in str(exc)
            assert (model.speed_setpoint, model.torque_command, model.wob, model.nsub,
                    model.friction_torques) == before
            continue
        assert math.isfinite(value)
        _steps_finitely(config, model, steps=50)
