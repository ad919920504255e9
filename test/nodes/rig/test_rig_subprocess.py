"""The ``rig`` executable as a user runs it: built with colcon into a temporary directory,
found through the ament index exactly as ``ros2 run drill_sim_ros rig`` does, started as a
process and talked to over DDS from this test process. No timing assertions: every check
polls for a condition with a generous timeout."""

import itertools
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger

from drill_sim_ros.paramfile import load_param_file
from drill_sim_ros.physics import ConfigError, RigConfig

from ..ros_graph import RosGraph

ROOT = Path(__file__).resolve().parents[3]
PACKAGE = "drill_sim_ros"
TIMEOUT = 60.0
FLOATS = ("bit_speed", "top_drive_speed", "string_torque", "friction_torque", "bit_torque",
          "motor_torque")
QOS = QoSProfile(depth=1000)


# ---------------------------------------------------------------------- build and lookup
def sourced_env(install: Path) -> dict[str, str]:
    """The environment after ``. install/setup.sh`` (as a user's shell would have it)."""
    out = subprocess.run(["sh", "-c", f'. "{install}/setup.sh" && env -0'], check=True,
                         capture_output=True, env=dict(os.environ)).stdout
    env = dict(item.split("=", 1) for item in out.decode().split("\0") if "=" in item)
    # The ROS "underlay" is the venv with the rclpy wheels (/opt/ros/jazzy on a ROS install).
    env["AMENT_PREFIX_PATH"] = env["AMENT_PREFIX_PATH"] + os.pathsep + sys.prefix
    env.pop("DRILL_SIM_NO_PROGRESS", None)
    return env


def ros2_run_lookup(package: str, executable: str, ament_prefix_path: str) -> Path:
    """What ``ros2 run`` does: the first prefix on AMENT_PREFIX_PATH that has the package's
    marker in the ament resource index, then the executable under ``<prefix>/lib/<pkg>/``."""
    for prefix in ament_prefix_path.split(os.pathsep):
        if not prefix:
            continue
        marker = Path(prefix, "share", "ament_index", "resource_index", "packages", package)
        if marker.is_file():
            candidate = Path(prefix, "lib", package, executable)
            if candidate.is_file() and os.access(candidate, os.X_OK):
                return candidate
            raise FileNotFoundError(f"no executable {executable!r} in {prefix}/lib/{package}")
    raise FileNotFoundError(f"package {package!r} not found on {ament_prefix_path}")


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """colcon build the package once into a temporary workspace."""
    ws = tmp_path_factory.mktemp("ws")
    proc = subprocess.run(
        [sys.executable, "-m", "colcon", "--log-base", str(ws / "log"), "build",
         "--paths", str(ROOT), "--build-base", str(ws / "build"),
         "--install-base", str(ws / "install")],
        cwd=ws, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    env = sourced_env(ws / "install")
    exe = ros2_run_lookup(PACKAGE, "rig", env["AMENT_PREFIX_PATH"])
    return {"ws": ws, "env": env, "rig": exe,
            "share": ws / "install" / PACKAGE / "share" / PACKAGE,
            "lib": exe.parent}


class RigProcess:
    """A running ``rig`` process; stderr/stdout go to files."""

    def __init__(self, installed, *args, name="rig"):
        self.log = installed["ws"] / f"{name}-{time.monotonic_ns()}.log"
        self._file = open(self.log, "w")  # noqa: SIM115
        self.proc = subprocess.Popen([str(installed["rig"]), *args], env=installed["env"],
                                     stdout=self._file, stderr=subprocess.STDOUT,
                                     cwd=installed["ws"])

    def stop(self, sig=signal.SIGINT, timeout=30.0):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            rc = self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            rc = self.proc.wait()
        self._file.close()
        return rc, self.log.read_text()

    def kill(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self._file.close()


@pytest.fixture
def start(installed):
    procs = []

    def make(*args, name="rig"):
        p = RigProcess(installed, *args, name=name)
        procs.append(p)
        return p

    yield make
    for p in procs:
        p.kill()


class Probe(RosGraph):
    """The test side of the graph: subscribers of a rig's outputs, command publishers,
    service and parameter clients."""

    def __init__(self, ns=""):
        super().__init__("probe", timeout=TIMEOUT)
        self.rigs = {}
        self.clock = []
        self.node.create_subscription(Clock, "/clock", self.clock.append, QOS)

    def watch(self, ns=""):
        data = {"joints": [], "diags": [], **{t: [] for t in FLOATS}}
        n = self.node
        n.create_subscription(JointState, f"{ns}/joint_states", data["joints"].append, QOS)
        n.create_subscription(DiagnosticArray, f"{ns}/diagnostics", data["diags"].append, QOS)
        for t in FLOATS:
            n.create_subscription(Float64, f"{ns}/{t}", lambda m, t=t: data[t].append(m.data),
                                  QOS)
        data["cmd"] = {t: n.create_publisher(Float64, f"{ns}/{t}", 100)
                       for t in ("cmd_speed", "cmd_torque", "cmd_wob")}
        data["pause"] = n.create_client(SetBool, f"{ns}/rig/pause")
        data["reset"] = n.create_client(Trigger, f"{ns}/rig/reset")
        data["params"] = n.create_client(SetParameters, f"{ns}/rig/set_parameters")
        self.rigs[ns] = data
        return data

    def set_param(self, data, name, value):
        req = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
        return self.call(data["params"], req).results[0]

@pytest.fixture
def probe():
    p = Probe()
    yield p
    p.close()


def stamp(msg):
    return msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9


def stamp_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def diag_values(msg):
    return {kv.key: kv.value for status in msg.status for kv in status.values}


def assert_clean(rc, log):
    assert rc == 0, log
    assert "Traceback" not in log, log


# ---------------------------------------------------------------------- tests
def test_package_xml_is_valid_for_catkin_pkg():
    from catkin_pkg.package import parse_package

    pkg = parse_package(str(ROOT / "package.xml"))
    pkg.validate()
    assert pkg.name == PACKAGE
    assert pkg.get_build_type() == "ament_python"
    depends = {d.name for d in pkg.exec_depends}
    assert {"rclpy", "std_msgs", "sensor_msgs", "std_srvs", "rosgraph_msgs",
            "diagnostic_msgs"} <= depends


def test_colcon_install_is_found_like_ros2_run(installed):
    exe = installed["rig"]
    prefix = installed["ws"] / "install" / PACKAGE
    assert exe == prefix / "lib" / PACKAGE / "rig"  # the colcon prefix comes first
    shebang = exe.read_text().splitlines()[0]
    assert shebang.startswith("#!") and "python" in shebang
    assert (installed["share"] / "config" / "paper_table1.yaml").is_file()
    assert (installed["share"] / "package.xml").is_file()
    assert str(prefix / "lib") in installed["env"]["PYTHONPATH"]


def test_runs_the_paper_file_with_topics_pause_reset_params_and_bad_commands(start, probe,
                                                                            installed):
    params = installed["share"] / "config" / "paper_table1.yaml"
    rig = start("--ros-args", "--params-file", str(params))
    d = probe.watch()
    # Topics: every output, the clock, diagnostics.
    assert probe.spin_until(lambda: len(d["joints"]) > 20 and len(probe.clock) > 20
                            and all(len(d[t]) > 20 for t in FLOATS) and d["diags"]), \
        rig.stop()[1]
    js = d["joints"][-1]
    assert list(js.name) == ["top_drive", "bit"] and js.velocity[0] == 50.0
    stamps = [stamp_ns(m) for m in d["joints"]]
    # The 100-Hz publish grid (a late tick may skip publications, never shift the grid).
    assert all(s % 10_000_000 == 0 for s in stamps)
    assert all(b > a for a, b in itertools.pairwise(stamps))
    values = diag_values(d["diags"][-1])
    assert values["mode"] == "real_time" and values["publish_rate_hz"] == "100.0"

    # Pause: sim time and outputs freeze; resume: they go on.
    assert probe.call(d["pause"], SetBool.Request(data=True)).success
    probe.spin_for(0.3)
    frozen = len(d["joints"])
    probe.spin_for(0.5)
    assert len(d["joints"]) == frozen
    assert probe.call(d["pause"], SetBool.Request(data=False)).success
    assert probe.spin_until(lambda: len(d["joints"]) > frozen + 5)

    # Reset: back to t = 0.
    mark = len(d["joints"])
    response = probe.call(d["reset"], Trigger.Request())
    assert response.success
    assert probe.spin_until(lambda: any(stamp_ns(m) == 0 for m in d["joints"][mark:]))

    # Parameters: rejected with a reason naming the parameter; good ones applied.
    result = probe.set_param(d, "friction.coulomb_torque", 90000.0)
    assert not result.successful and "friction.coulomb_torque" in result.reason
    result = probe.set_param(d, "publish_rate_hz", 2000.0)
    assert not result.successful and "publish_rate_hz" in result.reason
    result = probe.set_param(d, "string.elements", 0)
    assert not result.successful
    result = probe.set_param(d, "friction.static_torque", 65000.0)
    assert result.successful
    result = probe.set_param(d, "publish_rate_hz", 50.0)
    assert result.successful
    mark = len(d["joints"])
    assert probe.spin_until(lambda: len(d["joints"]) > mark + 10)
    assert all(stamp_ns(m) % 20_000_000 == 0 for m in d["joints"][mark + 2:])

    # Bad commands: rejected, counted, never NaN out, node alive.
    for topic, value in [("cmd_speed", math.nan), ("cmd_speed", 1e6), ("cmd_wob", -5.0),
                         ("cmd_torque", math.inf)]:
        d["cmd"][topic].publish(Float64(data=value))
    assert probe.spin_until(lambda: d["diags"] and
                            diag_values(d["diags"][-1])["rejected_commands_total"] == "4")
    values = diag_values(d["diags"][-1])
    assert values["rejected_cmd_speed"] == "2" and values["rejected_cmd_wob"] == "1"
    d["cmd"]["cmd_speed"].publish(Float64(data=30.0))
    assert probe.spin_until(lambda: d["joints"][-1].velocity[0] == 30.0)
    mark = len(d["joints"])
    assert probe.spin_until(lambda: len(d["joints"]) > mark + 10)
    assert all(math.isfinite(x) for m in d["joints"] for x in (*m.position, *m.velocity,
                                                                *m.effort))
    assert rig.proc.poll() is None

    rc, log = rig.stop(signal.SIGTERM)
    assert_clean(rc, log)
    assert "rejected cmd_speed" in log  # the (throttled) warning


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_shuts_down_cleanly_while_busy(start, probe, sig):
    rig = start("--ros-args", "-p", "real_time_factor:=6.0")
    d = probe.watch()
    assert probe.spin_until(lambda: len(d["joints"]) > 5), rig.stop()[1]
    # Keep its executor busy with commands while the signal lands.
    for _ in range(200):
        d["cmd"]["cmd_speed"].publish(Float64(data=40.0))
        probe.spin_for(0.002)
    rig.proc.send_signal(sig)
    for _ in range(200):
        d["cmd"]["cmd_speed"].publish(Float64(data=45.0))
    rc, log = rig.stop(sig)
    assert_clean(rc, log)


@pytest.mark.parametrize(("body", "name"), [
    ("friction.static_torque: heavy", "friction.static_torque"),
    ("friction:\n      coulomb_torque: 90000.0", "friction.coulomb_torque"),
    ("no_such_parameter: 1.0", "no_such_parameter"),
    ("string:\n      stiffness: [432.0, 1.0]", "string"),
    ("drive:\n      mode: turbo", "drive.mode"),
    ("rate_hz: 1000.0\n    publish_rate_hz: 5000.0", "publish_rate_hz"),
    ("friction:\n      stribeck_speed: .nan", "friction.stribeck_speed"),
])
def test_bad_parameter_file_exits_2_naming_the_parameter(installed, start, tmp_path, body, name):
    path = tmp_path / "bad.yaml"
    path.write_text(f"rig:\n  ros__parameters:\n    {body}\n")
    # drill-sim rejects the same file for the same parameter.
    with pytest.raises(ConfigError) as info:
        RigConfig.from_params(load_param_file(path))
    assert name in str(info.value)
    rig = start("--ros-args", "--params-file", str(path))
    rc = rig.proc.wait(timeout=TIMEOUT)
    _, log = rig.stop()
    assert rc == 2, log
    lines = [line for line in log.splitlines() if line.strip()]
    assert len(lines) == 1 and name in lines[0] and lines[0].startswith("rig: error:"), log


def test_integer_values_in_a_file_are_accepted(installed, start, probe, tmp_path):
    path = tmp_path / "ints.yaml"
    path.write_text("rig:\n  ros__parameters:\n    friction:\n      static_torque: 57950\n"
                    "      coulomb_torque: 37000\n    string:\n      inertia: [2900, 388]\n"
                    "    drive:\n      speed_setpoint: 40\n")
    RigConfig.from_params(load_param_file(path))  # drill-sim accepts it
    rig = start("--ros-args", "--params-file", str(path))
    d = probe.watch()
    assert probe.spin_until(lambda: d["joints"] and d["joints"][-1].velocity[0] == 40.0), \
        rig.stop()[1]
    assert_clean(*rig.stop())


def test_second_rig_in_a_namespace(start, probe):
    one = start("--ros-args", "-p", "publish_clock:=false", name="one")
    two = start("--ros-args", "-r", "__ns:=/rig2", "-p", "publish_clock:=false",
                "-p", "drive.speed_setpoint:=20.0", name="two")
    a, b = probe.watch(), probe.watch("/rig2")
    assert probe.spin_until(lambda: len(a["joints"]) > 5 and len(b["joints"]) > 5)
    assert a["joints"][-1].velocity[0] == 50.0 and b["joints"][-1].velocity[0] == 20.0
    assert probe.call(b["pause"], SetBool.Request(data=True)).success
    assert probe.clock == []
    assert_clean(*one.stop())
    assert_clean(*two.stop(signal.SIGTERM))


class LockstepController:
    """A controller in this process: on each new joint_states stamp (with every Float64
    topic caught up) it records the outputs and sends the next command."""

    def __init__(self, probe, data, command):
        self.probe, self.d, self.command = probe, data, command
        self.rows = {}

    def run(self, until_ns):
        d = self.d
        # Topics match one by one; once every topic has had an offer of t = 0, drop what came
        # so far and take the next re-offer, which then reaches all of them alike.
        assert self.probe.spin_until(lambda: all(d[t] for t in ("joints", *FLOATS)))
        for t in ("joints", *FLOATS):
            d[t].clear()
        while True:
            def ready():
                n = len(d["joints"])
                return n and all(len(d[t]) >= n for t in FLOATS) and \
                    stamp_ns(d["joints"][-1]) not in self.rows

            assert self.probe.spin_until(ready), "lockstep rig stopped answering"
            i = len(d["joints"]) - 1
            js = d["joints"][i]
            t = stamp_ns(js)
            self.rows[t] = (tuple(js.position), tuple(js.velocity), tuple(js.effort),
                            tuple(d[f][i] for f in FLOATS))
            if t >= until_ns:
                return
            d["cmd"]["cmd_speed"].publish(Float64(data=self.command))


def read_bag(path):
    from rclpy.serialization import deserialize_message

    from drill_sim_ros.bag.reader import BagReader

    joints, floats = {}, {f: {} for f in FLOATS}
    for topic, _type, data, log_ns, _pub in BagReader(path).messages():
        name = topic.lstrip("/")
        if name == "joint_states":
            m = deserialize_message(data, JointState)
            joints[stamp_ns(m)] = (tuple(m.position), tuple(m.velocity), tuple(m.effort))
        elif name in floats:
            floats[name][log_ns] = deserialize_message(data, Float64).data
    return {t: (*v, tuple(floats[f][t] for f in FLOATS)) for t, v in joints.items()}


def test_lockstep_is_bit_identical_to_drill_sim_simulate_under_load(installed, start, probe,
                                                                   tmp_path):
    params = installed["share"] / "config" / "paper_table1.yaml"
    duration = 10.0
    bag = tmp_path / "offline"
    sim = subprocess.run([str(installed["lib"] / "drill-sim"), "simulate", str(params),
                          "--duration", str(duration), "--record-rate", "100",
                          "--out", str(bag)], env=installed["env"], capture_output=True,
                         text=True, timeout=300)
    assert sim.returncode == 0, sim.stdout + sim.stderr
    offline = read_bag(bag)
    assert len(offline) == round(duration * 100) + 1

    # Whatever the CPU load: a busy process competes with the rig and the controller.
    burner = subprocess.Popen([sys.executable, "-c", "while True: pass"])
    try:
        rig = start("--ros-args", "--params-file", str(params), "-p", "lockstep:=true")
        d = probe.watch()
        ctl = LockstepController(probe, d, command=50.0)  # the file's setpoint
        ctl.run(until_ns=round(duration * 1e9))
    finally:
        burner.kill()
        burner.wait()
    assert sorted(ctl.rows) == sorted(offline)
    mismatched = [t for t in offline if ctl.rows[t] != offline[t]]
    assert not mismatched, (mismatched[:3], [(ctl.rows[t], offline[t]) for t in mismatched[:1]])
    # The run has stick-slip in it (the bit stops), so the event logic is exercised.
    assert any(v[1][1] == 0.0 for t, v in offline.items() if t > 2e9)
    assert_clean(*rig.stop())
