"""SIGINT or SIGTERM at any moment of a node's life gives exit status 0 and no traceback:
during the imports, rcl's start-up, node construction and spinning, on either executor.

The window covered starts when the interpreter runs the entry point; the first tens of
milliseconds after exec belong to CPython's own start-up, where a signal still has its
default action (up to about 0.1 s on an idle host, more under load). By default a sample
of moments from 0.2 s runs; ``pytest -m exhaustive`` sweeps every 50 ms from 0.1 s to 2 s."""

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drill_sim_ros.nodes.start import pip_name

BIN = Path(sys.executable).parent
EXECUTABLES = ("rig", "controller", "recorder")
SAMPLE = (0.2, 0.3, 0.4, 0.45, 0.6, 1.0, 1.6)  # after CPython start-up even under load
SWEEP = tuple(round(0.1 + 0.05 * k, 2) for k in range(39))


def _signal_at(exe, sig, at, tmp_path, executor):
    args = [str(BIN / pip_name(exe)), "--ros-args", "-p", f"executor:={executor}"]
    if exe == "recorder":
        args += ["-p", f"output:={tmp_path / 'bag'}"]
    proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path)
    time.sleep(at)
    proc.send_signal(sig)
    try:
        _, err = proc.communicate(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        _, err = proc.communicate()
        pytest.fail(f"{exe} did not stop within 60 s of {sig.name} at {at} s")
    assert proc.returncode == 0, f"{exe}, {sig.name} at {at} s: status {proc.returncode}\n{err}"
    assert "Traceback" not in err and "Exception ignored" not in err, err


def _check(exe, tmp_path):
    if not (BIN / pip_name(exe)).exists():
        pytest.skip(f"{pip_name(exe)} is not installed next to {sys.executable}")


@pytest.mark.parametrize("executor", ["events", "single_threaded"])
@pytest.mark.parametrize("exe", EXECUTABLES)
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("at", [*SAMPLE, *(pytest.param(t, marks=pytest.mark.exhaustive)
                                         for t in SWEEP)])
def test_a_signal_at_any_moment_exits_0_quietly(exe, sig, at, executor, tmp_path):
    _check(exe, tmp_path)
    _signal_at(exe, sig, at, tmp_path, executor)
