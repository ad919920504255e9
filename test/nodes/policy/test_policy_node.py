"""The policy node: the same actions over topics, in lockstep with the rig, as offline in
StickSlip-v0; one-line start-up errors."""

import numpy as np
import pytest
from rclpy.parameter import Parameter

from drill_sim_ros.envs.rigs import PAPER_WOB
from drill_sim_ros.nodes.policy import PolicyNode
from drill_sim_ros.nodes.rig import RigNode

from ..ros_graph import RosGraph
from . import hand_policy

gym = pytest.importorskip("gymnasium")
POLICY = "test.nodes.policy.hand_policy:damping"
PERIODS = 60  # 6 s: into the first stick-slip cycle


class PolicyLoop(RosGraph):
    """A lockstep rig at 10 Hz periods (control_dt 0.1 s) on the paper's case with friction
    from WOB, and the policy node in lockstep against it."""

    def __init__(self, **policy):
        super().__init__()
        rig = {**PAPER_WOB, "drive.mode": "ideal_speed", "drive.speed_setpoint": 50.0,
               "lockstep": True, "publish_rate_hz": 10.0}
        self.rig = self.add(RigNode(context=self.context, use_global_arguments=False,
                                    parameter_overrides=[Parameter(k, value=v)
                                                         for k, v in rig.items()]))
        values = {"policy": POLICY, "lockstep": True, **policy}
        self.policy = self.add(PolicyNode(context=self.context, use_global_arguments=False,
                                          parameter_overrides=[Parameter(k, value=v)
                                                               for k, v in values.items()]))


def test_the_actions_over_topics_are_the_environments(node_factory):
    loop = node_factory(PolicyLoop)
    assert loop.spin_until(lambda: len(loop.policy.taken) >= PERIODS, timeout=120.0)
    taken = list(loop.policy.taken)[:PERIODS]

    env = gym.make("drill_sim_ros/StickSlip-v0", randomize=False)
    obs, _ = env.reset(seed=0, options={"setpoint": 50.0})
    for i, (node_obs, node_action) in enumerate(taken):
        assert np.array_equal(node_obs, obs), f"observation {i} differs"
        action = hand_policy.damping(obs)
        assert float(action[0]) == node_action, f"action {i} differs"
        obs, *_ = env.step(action)
    actions = [a for _, a in taken]
    assert max(actions) - min(actions) > 1.0  # the policy acts, not a constant


def test_a_policy_that_cannot_be_loaded_is_a_one_line_error(node_factory):
    graph = node_factory(RosGraph)
    with pytest.raises(ValueError, match="no 'missing'") as err:
        missing = Parameter("policy", value="test.nodes.policy.hand_policy:missing")
        PolicyNode(context=graph.context, use_global_arguments=False,
                   parameter_overrides=[missing])
    assert "\n" not in str(err.value)
    with pytest.raises(ValueError, match="module:function"):
        PolicyNode(context=graph.context, use_global_arguments=False)


def test_an_unusable_action_publishes_nothing(node_factory):
    loop = node_factory(PolicyLoop, policy="test.nodes.policy.hand_policy:broken")
    loop.spin_for(1.5)
    assert loop.policy.published == 0 and loop.rig.runtime.model.step_count == 0
