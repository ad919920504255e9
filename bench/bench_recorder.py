"""Recorder benchmark (a benchmark, not a test): prints one JSON object on stdout.

    python bench/bench_recorder.py [--quick] [--rates 20000 30000 ...] [--memory-minutes 1 10]

Run it inside the network namespace wrapper (``make bench`` does): ``tools/isolated``.

1. Float64 throughput from another process, reliable QoS: for each rate, a publisher process
   sends ``rate x seconds`` messages paced at that rate (as CDR bytes, ``bag.cdr``, so that
   rclpy's serialization does not limit the publisher); the installed ``recorder`` records
   them; zero loss means the bag holds every message. Reports, per compression (zstd, none),
   messages/s achieved, loss, the recorder's CPU % (of one core) while recording, bytes per
   message on disk, and the recorder's peak RSS.
2. The rig at ``publish_rate_hz: 1000`` (every output topic at 1 kHz, real time): the
   recorder's message counts per topic, /joint_states lost (published by the rig, from its
   diagnostics, and not in the bag), CPU %, and peak RSS after each of ``--memory-minutes``
   (default 1; a soak: 1 10; --quick: 0.25). Beside it, the floor: the CPU % of a process
   that subscribes to the same topics and does nothing with the messages.

Both run on each executor (the recorder's ``executor``), side by side in the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import psutil
from processes import stop  # bench/processes.py, beside this file

from drill_sim_ros.bag.reader import BagReader
from drill_sim_ros.nodes.start import pip_name

BIN = Path(sys.executable).parent


PUBLISHER = textwrap.dedent(
    """
    import sys, time
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float64
    from drill_sim_ros.bag.cdr import encode_float64
    count, rate = int(sys.argv[1]), float(sys.argv[2])
    rclpy.init()
    node = rclpy.create_node("bench_publisher")
    pub = node.create_publisher(
        Float64, "/bench", QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    deadline = time.monotonic() + 60
    while pub.get_subscription_count() == 0:
        if time.monotonic() > deadline:
            sys.exit("no subscriber")
        time.sleep(0.01)
    time.sleep(1.0)
    publish = pub.publish
    t0 = time.monotonic()
    for i in range(count):
        publish(encode_float64(float(i)))  # CDR bytes: no rclpy serialization in the loop
        if i % 50 == 0:
            wait = t0 + i / rate - time.monotonic()
            if wait > 0:
                time.sleep(wait)
    elapsed = time.monotonic() - t0
    pub.wait_for_all_acked(Duration(seconds=30))
    print(f"{count / elapsed:.1f}", flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    """
)


#: The least a recorder built on rclpy costs: a subscriber to every topic on the graph (raw
#: CDR bytes, reliable, the recorder's depth) whose callbacks do nothing. Prints the topics.
BARE_SUBSCRIBER = textwrap.dedent(
    """
    import sys, time
    from rclpy.node import Node
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from drill_sim_ros.nodes.main import run_node
    from drill_sim_ros.nodes.qos import import_message_type
    from drill_sim_ros.nodes.recorder import SUBSCRIPTION_DEPTH

    class BareSubscriber(Node):
        def __init__(self):
            super().__init__("bench_bare_subscriber")
            self.declare_parameter("executor", sys.argv[1])  # read by run_node
            time.sleep(2.0)  # a discovery round, as the recorder waits for one
            qos = QoSProfile(depth=SUBSCRIPTION_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
            names = []
            for name, types in self.get_topic_names_and_types():
                self.create_subscription(import_message_type(types[0]), name,
                                         lambda data: None, qos, raw=True)
                names.append(name)
            print(" ".join(names), flush=True)

    sys.exit(run_node("bench_bare_subscriber", BareSubscriber, []))
    """
)


EXECUTORS = ("events", "single_threaded")


def _start_recorder(out: Path, topics: list[str], compression: str, executor: str,
                    *extra: str):
    cmd = [
        str(BIN / pip_name("recorder")),
        "--ros-args",
        "--log-level",
        "warn",
        "-p",
        f"output:={out}",
        "-p",
        f"compression:={compression}",
        "-p",
        "topics:=[" + ", ".join(topics) + "]",
        "-p",
        f"executor:={executor}",
        *extra,
    ]
    return subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def _peak_rss_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) / 1024
    except OSError:
        pass
    return float("nan")


def _wait_subscribed(rec: psutil.Process, seconds: float = 3.0) -> None:
    time.sleep(seconds)  # the recorder needs a discovery round before the publisher starts


def bench_throughput(rate: int, seconds: float, compression: str, executor: str,
                     tmp: Path) -> dict:
    out = tmp / f"tp_{compression}_{rate}_{executor}"
    count = int(rate * seconds)
    rec = _start_recorder(out, ["/bench"], compression, executor)
    proc = psutil.Process(rec.pid)
    try:
        _wait_subscribed(proc, 1.0)
        pub = subprocess.Popen(
            [sys.executable, "-c", PUBLISHER, str(count), str(rate)],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        cpu0, t0 = proc.cpu_times(), time.monotonic()
        achieved_text, err = pub.communicate(timeout=seconds * 20 + 120)
        cpu1, t1 = proc.cpu_times(), time.monotonic()
        time.sleep(0.5)
        rss = _peak_rss_mb(rec.pid)
    finally:
        code = stop(rec, timeout=60.0)
    if pub.returncode != 0:
        return {"rate": rate, "error": (err.strip().splitlines() or ["publisher failed"])[-1]}
    reader = BagReader(out)
    got = reader.message_count
    size = sum(f.stat().st_size for f in reader.files)
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import Float64

    seen = {int(deserialize_message(m.data, Float64).data) for m in reader.messages()}
    missing = sorted(set(range(count)) - seen)
    busy = (cpu1.user + cpu1.system) - (cpu0.user + cpu0.system)
    return {
        "target_rate": rate,
        "published_rate": round(float(achieved_text.strip() or 0)),
        "published": count,
        "recorded": got,
        "lost": count - got,
        "zero_loss": got == count,
        "first_missing": missing[:5],
        "recorder_cpu_percent": round(100 * busy / max(t1 - t0, 1e-9), 1),
        "bytes_per_message": round(size / max(got, 1), 2),
        "recorder_peak_rss_mb": round(rss, 1),
        "recorder_exit": code,
    }


RIG_PARAMS = """\
rig:
  ros__parameters:
    publish_rate_hz: 1000.0
    publish_clock: true
"""


def _start_rig(tmp: Path) -> subprocess.Popen:
    """The rig with RIG_PARAMS, once it has compiled (or loaded) its physics and publishes."""
    params = tmp / "rig_1khz.yaml"
    params.write_text(RIG_PARAMS)
    rig = subprocess.Popen(
        [str(BIN / pip_name("rig")), "--ros-args", "--log-level", "warn", "--params-file",
         str(params)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )
    time.sleep(3.0)
    return rig


def bench_rig(minutes: list[float], executor: str, tmp: Path) -> dict:
    rig = _start_rig(tmp)
    out = tmp / f"rig_bag_{executor}"
    rec = _start_recorder(out, [], "zstd", executor)
    proc = psutil.Process(rec.pid)
    samples = []
    try:
        _wait_subscribed(proc)  # CPU while recording, not while starting up
        t_start = time.monotonic()
        cpu0 = proc.cpu_times()
        for mark in sorted(minutes):
            while time.monotonic() - t_start < mark * 60:
                if rig.poll() is not None or rec.poll() is not None:
                    raise RuntimeError("rig or recorder exited early")
                time.sleep(0.5)
            cpu = proc.cpu_times()
            samples.append(
                {
                    "after_minutes": mark,
                    "recorder_peak_rss_mb": round(_peak_rss_mb(rec.pid), 1),
                    "recorder_rss_mb": round(proc.memory_info().rss / 2**20, 1),
                    "recorder_cpu_percent": round(
                        100
                        * ((cpu.user + cpu.system) - (cpu0.user + cpu0.system))
                        / (time.monotonic() - t_start),
                        1,
                    ),
                }
            )
    finally:
        code = stop(rec, timeout=60.0)
        stop(rig, timeout=60.0)
    reader = BagReader(out)
    counts = {name: t.message_count for name, t in reader.topics.items()}
    published, recorded = _joint_states_between_diagnostics(reader)
    return {
        "publish_rate_hz": 1000,
        "recorded_per_topic": counts,
        "messages_per_second": round(reader.message_count / (max(minutes) * 60), 1),
        "joint_states_published": published,
        "joint_states_recorded": recorded,
        "joint_states_lost": published - recorded,
        "zero_loss": published == recorded,
        "samples": samples,
        "recorder_exit": code,
    }


def bench_rig_floor(seconds: float, executor: str, tmp: Path) -> dict:
    """The rig as in ``bench_rig``, received by BARE_SUBSCRIBER instead of the recorder: the
    CPU floor under the recorder's figure on the host."""
    rig = _start_rig(tmp)
    bare = subprocess.Popen([sys.executable, "-c", BARE_SUBSCRIBER, executor],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        topics = bare.stdout.readline().split()  # subscribed
        proc = psutil.Process(bare.pid)
        _wait_subscribed(proc)
        t0, cpu0 = time.monotonic(), sum(proc.cpu_times()[:2])
        time.sleep(seconds)
        cpu = sum(proc.cpu_times()[:2]) - cpu0
        wall = time.monotonic() - t0
    finally:
        stop(bare, timeout=60.0)
        stop(rig, timeout=60.0)
    return {"topics": topics, "seconds": seconds,
            "subscriber_cpu_percent": round(100 * cpu / wall, 1)}


def _joint_states_between_diagnostics(reader: BagReader) -> tuple[int, int]:
    """(published, recorded) /joint_states between two recorded /diagnostics, the first and
    the last within the recorded /joint_states: the rig's ``published`` count went from a to
    b while its sim time went from s0 to s1, and each of those rows has a stamp in (s0, s1].
    Rows the rig itself skipped (a late tick) are not counted as lost."""
    from diagnostic_msgs.msg import DiagnosticArray
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    def ns(stamp) -> int:
        return stamp.sec * 10**9 + stamp.nanosec

    stamps = [ns(deserialize_message(m.data, JointState).header.stamp)
              for m in reader.messages(["/joint_states"])]
    marks = []
    for m in reader.messages(["/diagnostics"]):
        d = deserialize_message(m.data, DiagnosticArray)
        values = {kv.key: kv.value for s in d.status for kv in s.values}
        if stamps[0] <= ns(d.header.stamp) <= stamps[-1]:
            marks.append((ns(d.header.stamp), int(float(values["published"]))))
    (s0, a), (s1, b) = marks[0], marks[-1]
    return b - a, sum(1 for t in stamps if s0 < t <= s1)


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--rates", type=int, nargs="*", default=None)
    parser.add_argument("--seconds", type=float, default=None)
    parser.add_argument("--memory-minutes", type=float, nargs="*", default=None)
    parser.add_argument("--skip-rig", action="store_true")
    args = parser.parse_args()
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    rates = args.rates or ([20000, 40000] if args.quick else [20000, 30000, 40000, 50000])
    seconds = args.seconds or (3.0 if args.quick else 5.0)
    minutes = args.memory_minutes or ([0.25] if args.quick else [1.0])  # soak: 1 10
    result: dict = {"throughput": {}, "rig_1khz": {}}
    with tempfile.TemporaryDirectory(prefix="bench_recorder_") as tmp_name:
        tmp = Path(tmp_name)
        for executor in EXECUTORS:  # side by side in the same run
            for compression in ("zstd", "none"):
                runs = []
                for rate in rates:
                    print(f"bench_recorder: {executor} {compression} {rate}/s", file=sys.stderr,
                          flush=True)
                    runs.append(bench_throughput(rate, seconds, compression, executor, tmp))
                ok = [r["published_rate"] for r in runs if r.get("zero_loss")]
                result["throughput"][f"{executor}/{compression}"] = {
                    "max_zero_loss_rate": max(ok) if ok else 0,
                    "runs": runs,
                }
        if not args.skip_rig:
            for executor in EXECUTORS:
                print(f"bench_recorder: {executor}, rig at 1 kHz for {max(minutes)} min",
                      file=sys.stderr)
                result["rig_1khz"][executor] = bench_rig(minutes, executor, tmp)
                result["rig_1khz"][executor]["floor_bare_subscriber"] = bench_rig_floor(
                    min(minutes) * 60, executor, tmp)
    print(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
