"""A node told to stop exits within the watchdog's grace, whatever holds it.

Each case runs a small node through ``run_node`` in a subprocess, hangs it on purpose, sends
SIGINT or SIGTERM and checks that the process ends within ``STOP_GRACE`` plus a margin, with
status 1 and the hanging frame's name in the stack it prints; a node that stops cleanly
exits 0 and prints no stack. The watchdog object itself is checked in-process: closing it
restores the signal wake-up descriptor and leaves no countdown behind.
"""

import signal
import subprocess
import sys
import textwrap
import time

import pytest

from drill_sim_ros.nodes.watchdog import STOP_GRACE, StopWatchdog

MARGIN = 6.0  # s beyond the grace: interpreter start-up and rclpy's import under load

NODE = textwrap.dedent("""
    import ctypes, sys, time
    import rclpy.node
    from drill_sim_ros.nodes.main import run_node

    class Waiting(rclpy.node.Node):
        def __init__(self):
            super().__init__("waiting")
            print("ready", flush=True)

    def finish_in_python(node):  # the clean-up hangs in Python code after the signal
        time.sleep(600)

    def spin_in_c(executor, node):  # the main thread blocks in C and runs no signal handler:
        mutex = ctypes.create_string_buffer(64)  # zeros: glibc's PTHREAD_MUTEX_INITIALIZER
        libc = ctypes.CDLL(None)
        libc.pthread_mutex_lock(mutex)
        print("in C", flush=True)
        libc.pthread_mutex_lock(mutex)  # a second lock of a normal mutex never returns
        return 0

    case = sys.argv[1]
    kwargs = {"finish": finish_in_python} if case == "finish" else \\
        {"spin": spin_in_c} if case == "spin" else {}
    sys.exit(run_node("waiting", Waiting, [], **kwargs))
""")


def _stop(case, sig, tmp_path):
    script = tmp_path / "node.py"
    script.write_text(NODE)
    proc = subprocess.Popen([sys.executable, str(script), case], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    ready = "in C" if case == "spin" else "ready"
    lines = []
    for line in proc.stdout:  # wait until the node is up (and, for "spin", inside C)
        lines.append(line.strip())
        if line.strip() == ready:
            break
    else:
        pytest.fail(f"the node exited before '{ready}': {proc.communicate()}")
    time.sleep(0.2)
    proc.send_signal(sig)
    start = time.monotonic()
    try:
        _, err = proc.communicate(timeout=STOP_GRACE + MARGIN)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        pytest.fail(f"{case}: still running {STOP_GRACE + MARGIN} s after {sig.name}\n{err}")
    return proc.returncode, time.monotonic() - start, err


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("case, frame", [("finish", "finish_in_python"),
                                         ("spin", "spin_in_c")])
def test_a_hung_node_is_ended_with_its_stack(case, frame, sig, tmp_path):
    code, took, err = _stop(case, sig, tmp_path)
    assert code == 1, f"status {code}\n{err}"
    assert took >= STOP_GRACE - 0.5, f"ended after {took:.1f} s, before the grace"
    assert "Timeout" in err and frame in err, err


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_clean_stop_prints_no_stack(sig, tmp_path):
    code, took, err = _stop("clean", sig, tmp_path)
    assert code == 0, err
    assert took < STOP_GRACE and "Timeout" not in err, err


def test_closing_the_watchdog_restores_the_wakeup_fd_and_arms_nothing():
    before = signal.set_wakeup_fd(-1)
    signal.set_wakeup_fd(before)
    dog = StopWatchdog(grace=0.2)
    assert signal.set_wakeup_fd(dog._writer.fileno()) == dog._writer.fileno()
    dog.close()
    assert signal.set_wakeup_fd(before) == before  # close() put the old descriptor back
    signal.set_wakeup_fd(before)
    dog.arm()  # a closed watchdog arms nothing: this process must survive the grace
    time.sleep(0.5)
    assert not dog._thread.is_alive()
