"""The live ``rig`` node's timing, CPU, memory and throughput. One JSON object.

    python bench/bench_rig.py [--quick] [--realtime-seconds S] [--memory-seconds S]
                              [--fast-seconds S] [--lockstep-seconds S]

Run it inside ``tools/isolated`` (``make bench`` does). The rig runs as its own process
(``.venv/bin/drill-sim-rig``); this process is the observer or the controller, i.e. "another
process".

- ``real_time``: rate_hz 1000, publish_rate_hz 1000 for ``--memory-seconds`` (default: as
  long as ``--realtime-seconds``; 600 for a soak), with the timing figures over the first
  ``--realtime-seconds`` (default 60 s) and over the whole run. Sim-vs-wall error is given
  two ways: inside the rig (``worst_lateness``: how far a tick's sim time lagged the steady
  clock when it published, from the rig's diagnostics) and from this process (receive time
  of each /clock against its sim time, constant offset removed, so DDS latency is included).
  Tick jitter p99 is the rig's own measure (|tick interval - 1 ms|, p99 per 1-s diagnostics
  window; the worst and the median window are reported); the receive-side jitter is shown
  too. CPU is the rig process's user+system time over wall time, % of one core. RSS is
  sampled every 10 s.
- ``wake_floor``: for scale, a bare Python loop waking every 1 ms to absolute deadlines on
  the rig's scheduler (SCHED_FIFO at the rig's priority when the OS allows it, alone, as
  long as ``--realtime-seconds``): how late the host wakes a thread before any ROS or
  physics, against the rig's ``in_rig_worst_lateness_ms``.
- ``as_fast_as_possible``: real_time_factor 0 with 100 Hz output, with and without a /clock
  follower subscribed: x real time from the rig's sim time over wall time.
- ``lockstep``: lockstep rig (1 kHz steps, 100 Hz publish: 10 steps per control step); this
  process is a Python controller that answers each joint_states with a cmd_speed.
- ``controller_1khz_inputs``: the controller node's CPU with its three inputs at 1 kHz each.
- ``lockstep_floor``: ``lockstep`` against a process that answers each command with the
  rig's outputs of one period made in advance (6 Float64, /clock, joint_states): what the
  lockstep figure can reach on the host with these outputs, before any physics or bookkeeping.
- ``echo_floor``: for scale, round trips/s of one Float64 between this process and a bare
  echo process: what a lockstep round trip costs on the host before any physics or outputs.

The last four run on each executor (``lockstep`` and the floors: both processes';
``controller_1khz_inputs``: the controller's), three times each, interleaved; medians and
every run are reported.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import signal
import statistics
import subprocess
import sys
import time
from pathlib import Path

import psutil
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.qos import QoSProfile
from rosgraph_msgs.msg import Clock
from run_all import host  # bench/run_all.py: the script directory is on sys.path
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from drill_sim_ros.nodes.main import make_executor
from drill_sim_ros.nodes.start import pip_name
from drill_sim_ros.runtime.rig import RT_PRIORITY

os.environ.setdefault("AMENT_PREFIX_PATH", sys.prefix)
QOS = QoSProfile(depth=1000)


EXECUTORS = ("events", "single_threaded")


def node_command(name: str) -> list[str]:
    exe = Path(sys.executable).parent / pip_name(name)
    return [str(exe)] if exe.exists() else [sys.executable, "-m", f"drill_sim_ros.nodes.{name}"]


class Rig:
    """A node (the rig unless ``name`` says otherwise) as a separate process, or the
    process ``command`` starts."""

    def __init__(self, *params: str, name: str = "rig", command: list[str] | None = None
                 ) -> None:
        args = command or [*node_command(name), "--ros-args"]
        for p in params:
            args += ["-p", p]
        self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                     text=True)
        self.ps = psutil.Process(self.proc.pid)

    def cpu_seconds(self) -> float:
        t = self.ps.cpu_times()
        return t.user + t.system

    def rss_mb(self) -> float:
        return self.ps.memory_info().rss / 2**20

    def stop(self) -> str:
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            _, err = self.proc.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            _, err = self.proc.communicate()
        if self.proc.returncode != 0:
            raise RuntimeError(f"rig exited {self.proc.returncode}: {err.strip()[-500:]}")
        return err


class Observer:
    """rclpy side: a node in a fresh context with an executor."""

    def __init__(self, executor: str = "single_threaded") -> None:
        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("bench_observer", context=self.context)
        self.executor = make_executor(executor, self.context)
        self.executor.add_node(self.node)
        self.diags: list[tuple[float, dict[str, str]]] = []
        self.node.create_subscription(DiagnosticArray, "diagnostics", self._on_diag, QOS)

    def _on_diag(self, msg: DiagnosticArray) -> None:
        values = {kv.key: kv.value for s in msg.status for kv in s.values}
        self.diags.append((time.monotonic(), values))

    def spin_until(self, condition, timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
            if condition():
                return True
        return False

    def spin_for(self, seconds: float) -> None:
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _pct(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    ordered = sorted(values)
    return ordered[max(0, min(len(ordered) - 1, round(q / 100 * len(ordered)) - 1))]


def _ms(x: float) -> float:
    return round(x * 1e3, 4)


def bench_real_time(rt_seconds: float, mem_seconds: float) -> dict:
    obs = Observer()
    samples: list[tuple[float, int]] = []  # (receive monotonic, sim ns)
    obs.node.create_subscription(
        Clock, "/clock",
        lambda m: samples.append((time.monotonic(), m.clock.sec * 10**9 + m.clock.nanosec)),
        QOS)
    rig = Rig("rate_hz:=1000.0", "publish_rate_hz:=1000.0")
    try:
        if not obs.spin_until(lambda: len(samples) > 100 and obs.diags, 120.0):
            raise RuntimeError("rig did not start")
        obs.spin_for(2.0)  # warm-up: discovery, first windows
        samples.clear()
        obs.diags.clear()
        t0, cpu0 = time.monotonic(), rig.cpu_seconds()
        rss = [(0.0, rig.rss_mb())]
        marks = {}
        total = max(rt_seconds, mem_seconds)
        next_rss = 10.0
        while True:
            elapsed = time.monotonic() - t0
            if elapsed >= total:
                break
            if rt_seconds not in marks and elapsed >= rt_seconds:
                marks[rt_seconds] = (len(samples), len(obs.diags), time.monotonic(),
                                     rig.cpu_seconds())
            if elapsed >= next_rss:
                rss.append((elapsed, rig.rss_mb()))
                next_rss += 10.0
            obs.executor.spin_once(timeout_sec=0.05)
        t1, cpu1 = time.monotonic(), rig.cpu_seconds()
        rss.append((t1 - t0, rig.rss_mb()))
        marks.setdefault(rt_seconds, (len(samples), len(obs.diags), t1, cpu1))
    finally:
        rig.stop()
        obs.close()

    def timing(n_samples: int, n_diags: int, t_end: float, cpu_end: float) -> dict:
        s = samples[:n_samples]
        d = [v for _, v in obs.diags[:n_diags]]
        recv0, sim0 = s[0]
        err = [(r - recv0) - (ns - sim0) * 1e-9 for r, ns in s]
        base = min(err)
        lag = [e - base for e in err]  # receive delay beyond the least-delayed message
        first = statistics.median(lag[: min(len(lag), 5000)])
        last = statistics.median(lag[-min(len(lag), 5000):])
        intervals = [b[0] - a[0] for a, b in itertools.pairwise(s)]
        jit_windows = [float(v["tick_jitter_p99_s"]) for v in d
                       if v.get("tick_jitter_p99_s", "nan") != "nan"]
        wall = t_end - t0
        sim = (s[-1][1] - sim0) * 1e-9
        return {
            "duration_s": round(wall, 2),
            "in_rig_worst_lateness_ms": _ms(max(float(v["worst_lateness_s"]) for v in d)),
            "in_rig_lateness_p99_window_ms": _ms(_pct(
                [float(v["worst_lateness_s"]) for v in d], 99)),
            "observed_sim_vs_wall_drift_ms": _ms(last - first),
            "observed_receive_lag_p50_ms": _ms(_pct(lag, 50)),
            "observed_receive_lag_p99_ms": _ms(_pct(lag, 99)),
            "observed_receive_lag_max_ms": _ms(max(lag)),
            "sim_over_wall": round(sim / (s[-1][0] - recv0), 6),
            "tick_jitter_p99_ms_median_window": _ms(statistics.median(jit_windows)),
            "tick_jitter_p99_ms_worst_window": _ms(max(jit_windows)),
            "receive_jitter_p99_ms": _ms(_pct([abs(i - 1e-3) for i in intervals], 99)),
            "overruns": int(sum(float(v["overruns"]) for v in d)),
            "skipped_publications": int(sum(float(v["skipped_publications"]) for v in d)),
            "ticks": int(sum(float(v["ticks"]) for v in d)),
            "rig_cpu_percent_of_one_core": round(100 * (cpu_end - cpu0) / wall, 1),
            "clock_messages_received": len(s),
        }

    out = {"rate_hz": 1000, "publish_rate_hz": 1000,
           "first_window": timing(*marks[rt_seconds])}
    if mem_seconds > rt_seconds:
        out["whole_run"] = timing(len(samples), len(obs.diags), t1, cpu1)
    growth = (rss[-1][1] - rss[1][1]) if len(rss) > 2 else float("nan")
    out["memory"] = {
        "duration_s": round(rss[-1][0], 1),
        "rss_start_mb": round(rss[0][1], 1),
        "rss_after_10s_mb": round(rss[1][1], 1) if len(rss) > 2 else None,
        "rss_end_mb": round(rss[-1][1], 1),
        "rss_max_mb": round(max(r for _, r in rss), 1),
        "rss_growth_after_10s_mb": round(growth, 2),
        "samples": len(rss),
    }
    first = out["first_window"]
    out["targets"] = {
        "sim_within_2ms_of_wall": first["in_rig_worst_lateness_ms"] < 2.0,
        "tick_jitter_p99_under_0.5ms": first["tick_jitter_p99_ms_median_window"] < 0.5,
        "cpu_under_50_percent": first["rig_cpu_percent_of_one_core"] < 50.0,
    }
    return out


WAKE_FLOOR = """
import json, os, sys, time
seconds, priority = float(sys.argv[1]), int(sys.argv[2])
scheduler = "SCHED_OTHER"
if priority > 0:
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        scheduler = f"SCHED_FIFO {priority}"
    except (AttributeError, OSError):
        pass
n, t0, late = int(seconds * 1000), time.monotonic(), []
for i in range(1, n + 1):
    due = t0 + i * 1e-3
    wait = due - time.monotonic()
    if wait > 0:
        time.sleep(wait)
    late.append(time.monotonic() - due)
late.sort()
print(json.dumps({"scheduler": scheduler, "ticks": n, "worst_lateness_ms": late[-1] * 1e3,
                  "lateness_p99_ms": late[int(0.99 * n)] * 1e3,
                  "late_over_1ms": sum(x > 1e-3 for x in late),
                  "late_over_2ms": sum(x > 2e-3 for x in late)}))
"""


def bench_wake_floor(seconds: float) -> dict:
    """``WAKE_FLOOR`` in a process of its own at the rig's real-time priority."""
    out = subprocess.run([sys.executable, "-c", WAKE_FLOOR, str(seconds), str(RT_PRIORITY)],
                         capture_output=True, text=True, check=True, timeout=seconds + 60)
    return {k: round(v, 4) if isinstance(v, float) else v
            for k, v in json.loads(out.stdout).items()}


def bench_fast(seconds: float, follow_clock: bool) -> dict:
    obs = Observer()
    clock = [0]
    if follow_clock:
        obs.node.create_subscription(Clock, "/clock",
                                     lambda m: clock.__setitem__(0, clock[0] + 1), QOS)
    rig = Rig("real_time_factor:=0.0", "publish_rate_hz:=100.0")
    try:
        if not obs.spin_until(lambda: len(obs.diags) >= 2, 120.0):
            raise RuntimeError("rig did not start")
        cpu0 = rig.cpu_seconds()
        start = len(obs.diags)
        obs.spin_for(seconds)
        cpu1 = rig.cpu_seconds()
    finally:
        rig.stop()
        obs.close()
    (ta, a), (tb, b) = obs.diags[start - 1], obs.diags[-1]
    factor = (float(b["sim_time_s"]) - float(a["sim_time_s"])) / (tb - ta)
    return {"publish_rate_hz": 100, "x_real_time": round(factor, 1),
            "window_s": round(tb - ta, 2),
            "rig_cpu_percent_of_one_core": round(100 * (cpu1 - cpu0) / (tb - ta), 1),
            "clock_messages_received_per_s": round(clock[0] / seconds) if follow_clock
            else None,
            "target_50x": factor >= 50.0}


def bench_lockstep(seconds: float, executor: str, rig=None) -> dict:
    """A Python controller in another process (this one) driving a lockstep rig: one
    command per 10-step period; both sides spun by ``executor``. ``rig`` starts the process
    that plays the rig (default: the rig node)."""
    obs = Observer(executor)
    pub = obs.node.create_publisher(Float64, "cmd_speed", 100)
    cmd = Float64(data=50.0)
    state = {"last": -1, "steps": 0, "t_first": None, "t_last": None}

    def on_joints(msg: JointState) -> None:
        ns = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        if ns == state["last"]:
            return  # a re-offer of t = 0
        state["last"] = ns
        now = time.monotonic()
        if state["t_first"] is None:
            state["t_first"] = now
        else:
            state["steps"] += 1
        state["t_last"] = now
        pub.publish(cmd)

    rig = (rig or _lockstep_rig)(executor)
    try:
        obs.node.create_subscription(JointState, "joint_states", on_joints, QOS)
        if not obs.spin_until(lambda: state["steps"] > 10, 120.0):
            raise RuntimeError("lockstep rig did not answer")
        state["steps"], state["t_first"] = 0, time.monotonic()
        cpu0 = rig.cpu_seconds()
        obs.spin_for(seconds)
        cpu1 = rig.cpu_seconds()
        sim = state["last"] * 1e-9
    finally:
        rig.stop()
        obs.close()
    wall = state["t_last"] - state["t_first"]
    rate = state["steps"] / wall
    return {"steps_per_period": 10, "control_steps_per_s": round(rate, 1),
            "x_real_time": round(rate / 100, 2), "control_steps": state["steps"],
            "sim_time_reached_s": round(sim, 2),
            "rig_cpu_percent_of_one_core": round(100 * (cpu1 - cpu0) / wall, 1),
            "target_2000_per_s": rate >= 2000.0}


def _lockstep_rig(executor: str) -> Rig:
    return Rig("lockstep:=true", f"executor:={executor}")


#: Plays a lockstep rig without one: answers each cmd_speed with the rig's outputs of a period
#: (its six Float64 topics with bytes made once, /clock and joint_states encoded per period as
#: the rig does, the stamp advanced by 10 ms), with the rig's QoS and executor; re-offers them
#: every 0.1 s until the first command.
OUTPUTS_ECHO = """
import sys
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from drill_sim_ros import catalogue
from drill_sim_ros.bag import cdr
from drill_sim_ros.nodes.main import run_node
from drill_sim_ros.nodes.rig import CLOCK_QOS, LOCKSTEP_COMMAND_QOS, OUTPUT_QOS

class OutputsEcho(Node):
    def __init__(self):
        super().__init__("bench_outputs_echo")
        self.declare_parameter("executor", sys.argv[1])  # read by run_node
        self.floats = [self.create_publisher(Float64, t, OUTPUT_QOS)
                       for t in catalogue.SCALAR_TOPICS]
        self.clock = self.create_publisher(Clock, "/clock", CLOCK_QOS)
        self.joints = self.create_publisher(JointState, "joint_states", OUTPUT_QOS)
        self.value = cdr.encode_float64(1.0)
        self.period = 0
        self.create_subscription(Float64, "cmd_speed", self.on_command, LOCKSTEP_COMMAND_QOS)
        self.timer = self.create_timer(0.1, self.publish)

    def publish(self):
        self.period += 1
        sec, nanosec = cdr.split_ns(self.period * 10_000_000)
        for pub in self.floats:
            pub.publish(self.value)
        self.clock.publish(cdr.encode_clock(sec, nanosec))
        self.joints.publish(cdr.encode_joint_state(
            sec, nanosec, "", catalogue.JOINT_NAMES, (1.0, 2.0), (3.0, 4.0), (5.0, 6.0)))

    def on_command(self, msg):
        self.timer.cancel()
        self.publish()

sys.exit(run_node("bench_outputs_echo", OutputsEcho, []))
"""


def _outputs_echo(executor: str) -> Rig:
    """OUTPUTS_ECHO as a process, in place of the rig."""
    return Rig(command=[sys.executable, "-c", OUTPUTS_ECHO, executor])


def bench_lockstep_floor(seconds: float, executor: str) -> dict:
    """``lockstep`` with the rig's outputs but no rig: each command answered by a period's
    messages made in advance (no physics, no bookkeeping). The floor under the lockstep
    figure on the host, for any rig that publishes these outputs from rclpy."""
    return bench_lockstep(seconds, executor, _outputs_echo)


ECHO = """
import sys, rclpy
from rclpy.qos import QoSProfile
from std_msgs.msg import Float64
from drill_sim_ros.nodes.main import make_executor, spin_forever
rclpy.init()
node = rclpy.create_node("bench_echo")
pub = node.create_publisher(Float64, "pong", QoSProfile(depth=100))
node.create_subscription(Float64, "ping", pub.publish, QoSProfile(depth=100))
executor = make_executor(sys.argv[1])
executor.add_node(node)
try:
    spin_forever(executor)
except KeyboardInterrupt:
    pass
rclpy.try_shutdown()
"""


def bench_echo(seconds: float, executor: str) -> dict:
    """For scale: one Float64 going back and forth between this process and an echo process,
    both on ``executor``; the floor under any lockstep round trip (no physics, no outputs)."""
    obs = Observer(executor)
    qos = QoSProfile(depth=100)
    pub = obs.node.create_publisher(Float64, "ping", qos)
    count = [0]

    def on_pong(msg: Float64) -> None:
        count[0] += 1
        pub.publish(msg)

    obs.node.create_subscription(Float64, "pong", on_pong, qos)
    echo = subprocess.Popen([sys.executable, "-c", ECHO, executor], stderr=subprocess.PIPE,
                            text=True)
    try:
        if not obs.spin_until(lambda: pub.get_subscription_count() > 0, 60.0):
            raise RuntimeError("echo process did not subscribe")
        obs.spin_for(1.0)  # the answer path matches too
        pub.publish(Float64(data=1.0))  # one message in flight
        if not obs.spin_until(lambda: count[0] > 10, 60.0):
            raise RuntimeError("echo process did not answer")
        count[0], t0 = 0, time.monotonic()
        obs.spin_for(seconds)
        rate = count[0] / (time.monotonic() - t0)
    finally:
        echo.send_signal(signal.SIGINT)
        echo.communicate(timeout=30)
        obs.close()
    return {"round_trips_per_s": round(rate, 1)}


def bench_controller(seconds: float, executor: str) -> dict:
    """The controller node's CPU with its three inputs at 1 kHz each (from this process)."""
    obs = Observer("single_threaded")
    pubs = [obs.node.create_publisher(Float64, t, 100)
            for t in ("top_drive_speed", "string_torque", "motor_torque")]
    commands = []
    obs.node.create_subscription(Float64, "cmd_speed", commands.append, QOS)
    ctl = Rig(f"executor:={executor}", name="controller")
    try:
        if not obs.spin_until(lambda: all(p.get_subscription_count() for p in pubs), 60.0):
            raise RuntimeError("controller did not subscribe")
        msg = Float64(data=50.0)
        cpu0, t0 = ctl.cpu_seconds(), time.monotonic()
        k = 0
        while time.monotonic() - t0 < seconds:
            k += 1
            for p in pubs:
                p.publish(msg)
            obs.executor.spin_once(timeout_sec=0.0)
            delay = t0 + k * 1e-3 - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        wall = time.monotonic() - t0
        cpu1 = ctl.cpu_seconds()
        obs.spin_for(0.2)
    finally:
        ctl.stop()
        obs.close()
    return {"inputs_per_s": round(3 * k / wall), "cmd_speed_received": len(commands),
            "controller_cpu_percent_of_one_core": round(100 * (cpu1 - cpu0) / wall, 1)}


def guarded(fn, *args) -> dict:
    """``fn(*args)``, or the error it raised (the other sections still run)."""
    try:
        return fn(*args)
    except Exception as exc:
        return {"error": f"{type(exc).__name__}: {exc}"}


def side_by_side(fn, seconds: float, repeats: int, key: str) -> dict:
    """``fn(seconds, executor)`` ``repeats`` times per executor, interleaved so that load
    from elsewhere falls on both alike: the median of ``key`` per executor, and every run."""
    runs: dict[str, list[dict]] = {e: [] for e in EXECUTORS}
    for _ in range(repeats):
        for executor in EXECUTORS:
            runs[executor].append(guarded(fn, seconds, executor))
    out = {}
    for executor, done in runs.items():
        values = [r[key] for r in done if key in r]
        out[executor] = {f"median_{key}": statistics.median(values) if values else None,
                         "runs": done}
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short runs (about 1 minute)")
    parser.add_argument("--realtime-seconds", type=float)
    parser.add_argument("--memory-seconds", type=float)
    parser.add_argument("--fast-seconds", type=float)
    parser.add_argument("--lockstep-seconds", type=float)
    args = parser.parse_args()
    q = args.quick
    rt = args.realtime_seconds or (10.0 if q else 60.0)
    mem = args.memory_seconds or rt  # a soak: --memory-seconds 600
    fast = args.fast_seconds or (5.0 if q else 15.0)
    lock = args.lockstep_seconds or (5.0 if q else 10.0)
    ctl = 5.0 if q else 10.0
    repeats = 1 if q else 3
    started = time.monotonic()
    result = {
        "host": host(),
        "quick": q,
        "real_time": guarded(bench_real_time, rt, mem),
        "wake_floor": guarded(bench_wake_floor, rt),
        "as_fast_as_possible": {"no_subscribers": guarded(bench_fast, fast, False),
                                "with_clock_follower": guarded(bench_fast, fast, True)},
        # the two executors side by side in the same run
        "lockstep": side_by_side(bench_lockstep, lock, repeats, "control_steps_per_s"),
        "controller_1khz_inputs": side_by_side(bench_controller, ctl, repeats,
                                               "controller_cpu_percent_of_one_core"),
        "lockstep_floor": side_by_side(bench_lockstep_floor, lock, repeats,
                                       "control_steps_per_s"),
        "echo_floor": side_by_side(bench_echo, lock / 2, repeats, "round_trips_per_s"),
    }
    result["host"]["load_average_at_end"] = [round(x, 2) for x in os.getloadavg()]
    result["bench_wall_s"] = round(time.monotonic() - started, 1)
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
