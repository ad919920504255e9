"""StickSlip-v0: Gymnasium's checks, the vector environment's determinism over widths,
the physics against RigModel run directly, and the episode's bookkeeping."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from drill_sim_ros.envs import StickSlipEnv, StickSlipVectorEnv  # noqa: E402
from drill_sim_ros.envs.rigs import PAPER_WOB  # noqa: E402
from drill_sim_ros.physics import COLUMN, Commands, RigConfig, RigModel  # noqa: E402

ID = "drill_sim_ros/StickSlip-v0"


def _actions(n: int, seed: int = 7) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-25.0, 25.0, size=(n, 1)).astype(np.float32)


@pytest.mark.parametrize("kwargs", [{}, {"observe_bit": True, "history": 4},
                                    {"action_mode": "torque"}])
def test_check_env_passes(kwargs):
    env = gym.make(ID, render_mode="rgb_array", **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the checker's advice on unbounded boxes
        check_env(env.unwrapped)
    env.reset(seed=0)
    env.step(env.action_space.sample())
    frame = env.render()
    assert frame.ndim == 3 and frame.shape[2] == 3 and frame.dtype == np.uint8
    assert frame.std() > 0  # something is drawn


def test_make_and_make_vec_give_the_classes():
    assert isinstance(gym.make(ID).unwrapped, StickSlipEnv)
    vec = gym.make_vec(ID, num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(vec, StickSlipVectorEnv) and vec.num_envs == 3
    assert vec.max_episode_steps == 300
    obs, _ = vec.reset(seed=1)
    assert obs.shape == (3, vec.single_observation_space.shape[0]) and obs.dtype == np.float32


@pytest.mark.parametrize("width", [1, 3, 8])
def test_observations_are_bit_identical_whatever_the_vector_width(width):
    """Rig i of a vector env of any width sees the bits a single env reset with seed + i
    sees under the same actions."""
    steps, seed = 40, 11
    actions = np.stack([_actions(steps, seed=100 + i) for i in range(width)], axis=1)
    vec = gym.make_vec(ID, num_envs=width, vectorization_mode="vector_entry_point")
    obs, _ = vec.reset(seed=seed)
    vec_obs = [obs]
    for s in range(steps):
        obs, *_ = vec.step(actions[s])
        vec_obs.append(obs)
    vec_obs = np.stack(vec_obs, axis=1)  # (width, steps + 1, size)
    for i in range(width):
        env = gym.make(ID)
        obs, _ = env.reset(seed=seed + i)
        single = [obs]
        for s in range(steps):
            single.append(env.step(actions[s, i])[0])
        assert np.array_equal(np.stack(single).view(np.uint32), vec_obs[i].view(np.uint32))


def test_rigs_differ_by_seed():
    vec = gym.make_vec(ID, num_envs=2, vectorization_mode="vector_entry_point")
    _, info = vec.reset(seed=3)
    assert info["wob"][0] != info["wob"][1]
    _, info2 = vec.reset(seed=3)
    assert np.array_equal(info["wob"], info2["wob"])


def test_the_physics_is_the_rig_model_run_directly():
    """Without randomisation the env's torque and top-drive speed are RigModel's outputs
    for the same commands (the paper's case with friction from WOB, ideal speed drive)."""
    env = StickSlipEnv(randomize=False)
    obs, _ = env.reset(seed=0)
    model = RigModel(RigConfig.from_params({**PAPER_WOB, "drive.mode": "ideal_speed"}))
    actions = _actions(30)
    for a in actions:
        obs, *_ = env.step(a)
        out = model.run(100, every=100, commands=Commands(speed_setpoint=50.0 + float(a[0])))
        assert obs[9] == np.float32(out[-1, COLUMN["string_torque"]])
        assert obs[19] == np.float32(out[-1, COLUMN["top_drive_speed"]])
    assert np.array_equal(env.rigs.batch.x[0], model.state)


def test_constant_speed_sticks_and_slips_and_the_info_says_so():
    env = gym.make(ID, randomize=False)
    env.reset(seed=0)
    for _ in range(300):
        _, reward, term, trunc, info = env.step(np.zeros(1, dtype=np.float32))
    assert trunc and not term  # the registration's 300 steps
    assert info["stick_slip_index"] > 1.0 and info["stick_fraction"] > 0.1
    assert reward < -0.2
    assert info["time"] == pytest.approx(30.0)


def test_reset_options_fix_the_draws():
    env = gym.make(ID)
    _, info = env.reset(seed=5, options={"wob": 500e3, "setpoint": 45.0})
    assert info["wob"] == 500e3 and info["setpoint"] == 45.0
    obs, _ = env.reset(seed=5, options={"setpoint": 45.0})
    assert obs[-1] == np.float32(45.0)
    with pytest.raises(ValueError, match="unknown reset option 'depth'"):
        env.reset(options={"depth": 1.0})


def test_actions_are_clipped_to_their_bounds():
    env = StickSlipEnv(randomize=False)
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([1000.0], dtype=np.float32))
    assert info["command"] == 75.0


@pytest.mark.parametrize("mode", ["NextStep", "SameStep"])
def test_vector_autoreset(mode):
    vec = StickSlipVectorEnv(num_envs=2, max_episode_steps=3, autoreset_mode=mode)
    vec.reset(seed=0)
    zero = np.zeros((2, 1), dtype=np.float32)
    for _ in range(2):
        _, _, term, trunc, _ = vec.step(zero)
        assert not trunc.any()
    obs, _, term, trunc, info = vec.step(zero)
    assert trunc.all() and not term.any()
    if mode == "SameStep":
        assert info["final_obs"].shape == obs.shape
        assert (info["final_info"]["time"] == pytest.approx(0.3))
        assert (vec.rigs.time == 0.0).all()  # reset in the same step
    obs, reward, term, trunc, _ = vec.step(zero)
    if mode == "NextStep":  # the reset step
        assert (reward == 0.0).all() and (vec.rigs.time == 0.0).all()
    else:
        assert vec.rigs.time == pytest.approx(0.1)


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"action_mode": "wob"}, "action_mode must be one of speed, torque"),
    ({"control_dt": 0.0105}, "control_dt"),
    ({"history": 0}, "history must be an integer >= 1"),
    ({"rig": {"friction.bit_radius": 0.0}}, "friction.bit_radius"),
    ({"rig": {"axial.enabled": True}}, "axial.enabled"),
])
def test_bad_arguments_are_one_line_errors(kwargs, message):
    with pytest.raises(ValueError, match=message) as err:
        StickSlipEnv(**kwargs)
    assert "\n" not in str(err.value)


def test_the_info_metrics_are_those_of_the_bit_speed_trace():
    """SSI, stick fraction and mean bit speed over the last 10 s, against physics.metrics
    on the 100 Hz rows of the same periods."""
    from drill_sim_ros.physics.metrics import stick_fraction, stick_slip_index

    env = StickSlipEnv(randomize=False)
    env.reset(seed=0)
    rows = []
    for _ in range(150):
        _, _, _, _, info = env.step(np.zeros(1, dtype=np.float32))
        rows.append(env.rigs.rows[0].copy())
    window = np.concatenate(rows[-100:])
    bit = window[:, COLUMN["bit_speed"]]
    assert info["stick_slip_index"] == pytest.approx(stick_slip_index(bit), rel=1e-12)
    assert info["stick_fraction"] == pytest.approx(
        stick_fraction(window[:, COLUMN["stuck"]]), rel=1e-12)
    assert info["mean_bit_speed"] == pytest.approx(float(np.mean(bit)), rel=1e-12)


@pytest.mark.parametrize("name", ["StickSlipEnv", "StickSlipVectorEnv", "AutoDrillerEnv"])
def test_the_docstrings_hold_gymnasiums_sections(name):
    import drill_sim_ros.envs as envs

    doc = getattr(envs, name).__doc__
    for section in ("Description", "Action Space", "Observation Space", "Rewards",
                    "Starting State", "Episode End", "Arguments"):
        assert f"## {section}\n" in doc, f"{name} has no {section} section"
