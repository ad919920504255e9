"""control.policy: the observation window, the action map, loading a policy, the policy
node's parameters."""

import numpy as np
import pytest

from drill_sim_ros.control.policy import (
    ActionMap,
    ObservationSpec,
    ObservationWindow,
    PolicyError,
    act,
    load_policy,
    policy_settings,
)


def test_the_window_shifts_and_filters():
    spec = ObservationSpec(history=3, control_dt=0.1, filter_time=0.9)
    w = ObservationWindow(spec, rigs=2)
    w.reset(np.array([[10.0, 1.0, 0.0], [20.0, 2.0, 0.0]]), np.array([5.0, 6.0]))
    w.push(np.array([[11.0, 1.5, 0.0], [21.0, 2.5, 0.0]]))
    w.push(np.array([[12.0, 2.0, 0.0], [22.0, 3.0, 0.0]]))
    obs = w.observation()
    assert obs.dtype == np.float32 and obs.shape == (2, spec.size) == (2, 9)
    assert obs[0, :3].tolist() == [10.0, 11.0, 12.0]  # torque, oldest first
    assert obs[1, 3:6].tolist() == [2.0, 2.5, 3.0]  # top-drive speed
    gain = 0.1 / (0.9 + 0.1)
    m = 10.0
    for u in (11.0, 12.0):
        m += gain * (u - m)
    assert obs[0, 6] == np.float32(m)
    assert obs[:, 8].tolist() == [5.0, 6.0]
    assert len(spec.names()) == spec.size and spec.names()[2] == "string_torque[-1]"


def test_resetting_one_rig_leaves_the_others():
    w = ObservationWindow(ObservationSpec(history=2, observe_bit=True), rigs=2)
    w.reset(np.array([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]), np.array([1.0, 1.0]))
    before = w.observation()[1].copy()
    w.reset(np.array([[7.0, 8.0, 9.0]]), np.array([2.0]), slice(0, 1))
    assert np.array_equal(w.observation()[1], before)
    assert w.observation()[0, :6].tolist() == [7.0, 7.0, 8.0, 8.0, 9.0, 9.0]


def test_actions_become_clipped_commands():
    speed = ActionMap("speed", 25.0, 100.0)
    assert speed.command(np.array([[30.0], [-5.0]]), np.array([50.0, 90.0])).tolist() == \
        [75.0, 85.0]
    assert speed.command(np.array([20.0]), np.array([90.0])).tolist() == [100.0]
    torque = ActionMap("torque", 1000.0)
    assert torque.command(np.array([-3.0]), np.array([50.0])).tolist() == [0.0]
    with pytest.raises(ValueError, match="action_mode must be one of speed, torque"):
        ActionMap("wob")


def test_loading_a_policy():
    f = load_policy("numpy:negative")
    assert act(f, np.array([2.0])).tolist() == [-2.0]
    for spec, message in [("numpy", "module:function"), ("no_such_module_x:f", "cannot import"),
                          ("numpy:no_such_attr", "has no 'no_such_attr'"),
                          ("numpy:pi", "not callable")]:
        with pytest.raises(PolicyError, match=message) as err:
            load_policy(spec)
        assert "\n" not in str(err.value)
    with pytest.raises(PolicyError, match="one finite number"):
        act(lambda obs: [1.0, 2.0], np.zeros(3))
    with pytest.raises(PolicyError, match="one finite number"):
        act(lambda obs: np.nan, np.zeros(3))


def test_the_policy_parameters():
    s = policy_settings({"policy": "m:f", "history": 4})
    assert s["history"] == 4 and s["control_dt"] == 0.1 and s["action_mode"] == "speed"
    with pytest.raises(ValueError, match="module:function"):
        policy_settings({})
    with pytest.raises(ValueError, match="history"):
        policy_settings({"policy": "m:f", "history": 0})
    with pytest.raises(ValueError, match="unknown parameter"):
        policy_settings({"policy": "m:f", "gain": 1.0})


def test_the_nodes_page_lists_every_policy_parameter_with_its_default():
    from pathlib import Path

    from drill_sim_ros.control.policy import POLICY_PARAMETERS
    from drill_sim_ros.paramspec import markdown_table

    text = (Path(__file__).resolve().parents[2] / "docs" / "nodes.md").read_text()
    section = text.split("## `policy`", 1)[1].split("\n## ", 1)[0]
    assert markdown_table(POLICY_PARAMETERS) in section
    rows = [row for row in section.splitlines() if row.startswith("| `")]
    for spec in POLICY_PARAMETERS:
        assert any(row.startswith(f"| `{spec.name}` ") and f"| {spec.kind} |" in row
                   for row in rows), spec.name
