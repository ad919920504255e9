"""The ``wits`` node in process with a lockstep rig (motor preset: every record 01 item has a
channel): its frames, read over TCP with the tests' own decoder (``test/wits/wits0.py``),
carry the rig's topics at the same instants within the unit conversion and the quantisation,
the surface WOB of the hook load, the sim clock as date and time, and the surface channels
while they are published; bad parameters stop it with a reason."""

import calendar
import functools
import math
from pathlib import Path

import pytest
from rclpy.parameter import Parameter
from std_msgs.msg import Float64

from drill_sim_ros.nodes.wits import WitsNode
from drill_sim_ros.paramfile import load_param_file
from drill_sim_ros.paramspec import ConfigError
from drill_sim_ros.surface_wob import ZERO_TIME

from ...wits.wits0 import Client
from ..lockstep_rig import QOS, LockstepRig
from ..ros_graph import RosGraph

PRESET = load_param_file(Path(__file__).parents[3] / "config" / "drilling_motor.yaml")
EXACT = ("bit_depth", "hole_depth", "block_position", "rop", "hook_load", "string_torque",
         "top_drive_speed", "standpipe_pressure", "flow_rate")
SURFACE = ("hook_load", "string_torque", "top_drive_speed", "block_position",
           "standpipe_pressure", "flow_rate")
#: code -> (channel, SI value of one metric unit sent), written here apart from the package:
#: m, m/h, kN, kN·m, rpm, kPa, L/min.
METRIC = {"0108": ("bit_depth", 1.0), "0110": ("hole_depth", 1.0),
          "0112": ("block_position", 1.0), "0113": ("rop", 1 / 3600),
          "0114": ("hook_load", 1e3), "0116": ("wob", 1e3), "0118": ("string_torque", 1e3),
          "0120": ("top_drive_speed", 2 * math.pi / 60),
          "0121": ("standpipe_pressure", 1e3), "0130": ("flow_rate", 1e-3 / 60)}
PERIODS = 50  # lockstep periods (0.01 s each) between two frames
BLOCK_SPEED = 0.02  # m/s: the bit, 5 cm off bottom, tags it after about 2.5 s


class WitsRig(LockstepRig):
    """A lockstep rig, the wits node on its sim clock (frames only when the test asks) and a
    WITS client; ``surface`` adds publishers of ``surface/<channel>``."""

    def __init__(self, surface=False, **wits):
        super().__init__(PRESET, EXACT, ("cmd_block_speed",), **{"well.bit_off_bottom": 0.05})
        params = {"port": 0, "rate_hz": 0.01, **wits}
        self.wits = self.add(WitsNode(
            context=self.context, use_global_arguments=False,
            parameter_overrides=[Parameter("use_sim_time", value=True)]
            + [Parameter(k, value=v) for k, v in params.items()]))
        self.surface = {ch: self.probe.create_publisher(Float64, f"/surface/{ch}", QOS)
                        for ch in (SURFACE if surface else ())}
        self.client = Client(self.wits.server.port)
        self.off_bottom_hook_load = math.nan  # the test's own zero of the surface WOB

    def zero(self, source="exact"):
        """Frames with the block still off bottom until the feed has taken the surface WOB's
        zero; the test's zero is the mean hook load of those frames but the first (which
        only gives the block's speed)."""
        loads = []
        for _ in range(round(ZERO_TIME / (PERIODS * 0.01)) + 2):
            self.steps("cmd_block_speed", 0.0, PERIODS)
            _, exact, surface, _ = self.frame()
            loads.append((surface if source == "surface" else exact)["hook_load"])
        zero = self.wits.feed.hook_zero[source].zero
        assert zero == pytest.approx(sum(loads[1:]) / len(loads[1:]), rel=1e-12)
        self.off_bottom_hook_load = zero

    def connected(self):
        """The rig hears the commands, the probe and the wits node hear every output, and
        the wits node sees the surface publishers."""
        sampler = self.wits._sampler
        return super().connected() and all(
            self.rig.count_subscribers(f"/{t}") >= 2 for t in EXACT) and all(
            sampler.count_publishers(f"/surface/{ch}") > 0 for ch in self.surface)

    def surface_values(self):
        """What the test's 'sensors' publish: the exact values, changed a little."""
        return {ch: self.values[ch][-1] * 1.01 + 1.0 for ch in self.surface}

    def frame(self):
        """After the latest step: wait until the wits node holds the newest samples and the
        sim time, send a frame, read it; (frame, the topics' values, sim time)."""
        exact = {t: self.values[t][-1] for t in EXACT}
        surface = self.surface_values()
        for ch, value in surface.items():
            self.surface[ch].publish(Float64(data=value))
        stamp = self.joints[-1].header.stamp
        t = stamp.sec + stamp.nanosec * 1e-9
        feed = self.wits.feed

        def delivered():
            self.wits.sample()
            return (all(feed.exact.get(k) == v for k, v in exact.items())
                    and all(feed.surface.get(k) == v for k, v in surface.items())
                    and self.wits.get_clock().now().nanoseconds >= stamp.sec * 10**9
                    + stamp.nanosec)

        assert self.spin_until(delivered)
        self.wits.send_frame()
        (got,) = self.client.next_frames(1)
        return got, exact, surface, t

    def close(self):
        self.client.close()
        super().close()


@pytest.fixture
def wits_rig(node_factory):
    return functools.partial(node_factory, WitsRig)


def _check(got, values, wob):
    """Every metric item matches its SI value within half a quantisation step."""
    for code, (channel, unit) in METRIC.items():
        want = (wob if channel == "wob" else values[channel]) / unit
        text = got[code]
        step = 10.0 ** -len(text.partition(".")[2])
        assert abs(float(text) - want) <= 0.5 * step * (1 + 1e-9), (code, text, want)


def _hhmmss(t):
    s = int(t)
    return f"{s // 3600:02d}{s // 60 % 60:02d}{s % 60:02d}"


def test_frames_carry_the_rigs_topics_at_the_same_instants(wits_rig):
    h = wits_rig(source="exact")
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)
    h.zero()
    on_bottom = off_bottom = 0
    for _ in range(12):
        h.steps("cmd_block_speed", BLOCK_SPEED, PERIODS)
        got, values, _, t = h.frame()
        if values["bit_depth"] < values["hole_depth"]:
            off_bottom += 1
        else:
            on_bottom += 1
        wob = h.off_bottom_hook_load - values["hook_load"]
        _check(got, values, wob)
        assert got["0105"] == "700101" and got["0106"] == _hhmmss(t)
    assert off_bottom >= 2 and on_bottom >= 2  # the run tags bottom in the middle
    assert float(got["0116"]) > 1.0  # kN on the bit at the end
    assert float(got["0121"]) > 1000.0 and float(got["0130"]) > 1000.0  # kPa, L/min
    assert h.wits.feed.frames == 12 + round(ZERO_TIME / (PERIODS * 0.01)) + 2


def test_auto_takes_the_surface_channels_while_they_are_published(wits_rig):
    h = wits_rig(surface=True)
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)
    h.zero("surface")  # zeroed on the surface hook load
    for _ in range(8):
        h.steps("cmd_block_speed", BLOCK_SPEED, PERIODS)
        got, exact, surface, _ = h.frame()
        values = {**exact, **surface}
        _check(got, values, h.off_bottom_hook_load - surface["hook_load"])
        assert float(got["0114"]) != pytest.approx(exact["hook_load"] / 1e3, abs=0.01)


def test_auto_falls_back_to_the_exact_channels_without_surface_publishers(wits_rig):
    h = wits_rig()
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)
    h.zero()
    h.steps("cmd_block_speed", BLOCK_SPEED, PERIODS)
    got, exact, _, _ = h.frame()
    _check(got, exact, h.off_bottom_hook_load - exact["hook_load"])


def test_imperial_units(wits_rig):
    h = wits_rig(units="imperial", source="exact")
    assert h.spin_until(h.connected)
    assert h.spin_until(lambda: len(h.joints) >= 1)
    h.steps("cmd_block_speed", BLOCK_SPEED, PERIODS)
    got, values, _, _ = h.frame()
    assert float(got["0110"]) == pytest.approx(values["hole_depth"] / 0.3048, abs=0.005)
    assert float(got["0114"]) == pytest.approx(values["hook_load"] / 4448.2216152605,
                                               abs=0.005)
    assert float(got["0121"]) == pytest.approx(values["standpipe_pressure"]
                                               / 6894.757293168361, abs=0.05)
    assert float(got["0130"]) == pytest.approx(values["flow_rate"] * 60 / 3.785411784e-3,
                                               abs=0.05)


@pytest.mark.parametrize("name, value", [("rate_hz", 0.0), ("units", "furlongs"),
                                         ("source", "downhole"), ("port", -1),
                                         ("send_buffer_limit", 1), ("bogus", 3)])
def test_bad_parameters_are_refused_with_a_reason(node_factory, name, value):
    graph = node_factory(RosGraph)
    with pytest.raises(ConfigError) as err:
        WitsNode(context=graph.context, use_global_arguments=False,
                 parameter_overrides=[Parameter(name, value=value)])
    assert str(err.value).startswith(f"{name}: ")


def test_the_parameters_are_declared_with_descriptors(node_factory):
    graph = node_factory(RosGraph)
    node = graph.add(WitsNode(context=graph.context, use_global_arguments=False,
                              parameter_overrides=[Parameter("port", value=0)]))
    desc = node.describe_parameter("units")
    assert desc.read_only and "metric" in desc.additional_constraints
    assert node.describe_parameter("port").integer_range[0].to_value == 65535
    assert node.get_parameter("rate_hz").value == 1.0
    assert node.server.port > 0


def test_date_of_a_wall_clock_frame_is_today(node_factory):
    graph = node_factory(RosGraph)
    node = graph.add(WitsNode(context=graph.context, use_global_arguments=False,
                              parameter_overrides=[Parameter("port", value=0)]))
    client = Client(node.server.port)
    try:
        assert graph.spin_until(lambda: node.server.clients == 1)
        node.send_frame()
        (got,) = client.next_frames(1)
        now = node.get_clock().now().nanoseconds * 1e-9
        then = calendar.timegm((2000 + int(got["0105"][:2]), int(got["0105"][2:4]),
                                int(got["0105"][4:]), int(got["0106"][:2]),
                                int(got["0106"][2:4]), int(got["0106"][4:])))
        assert 0 <= now - then < 5
        assert set(got) == {"0105", "0106"}  # no rig: nothing else is known
    finally:
        client.close()
