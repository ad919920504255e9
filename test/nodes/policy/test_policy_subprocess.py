"""The ``policy`` executable as a user starts it: one-line start-up errors (exit 2), exit 0
on SIGINT while it runs."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drill_sim_ros.nodes.start import pip_name

ROOT = Path(__file__).resolve().parents[3]
INSTALLED = Path(sys.executable).parent / pip_name("policy")
#: The console script where this tree is installed, else its entry point run the same way.
COMMAND = [str(INSTALLED)] if INSTALLED.exists() else [
    sys.executable, "-c", "import sys; from drill_sim_ros.nodes.start import policy; "
                          "sys.exit(policy())"]


def _start(*params: str) -> subprocess.Popen:
    args = [*COMMAND, "--ros-args"]
    for p in params:
        args += ["-p", p]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT), *filter(None, [os.environ.get("PYTHONPATH")])])}
    return subprocess.Popen(args, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


@pytest.mark.slow
@pytest.mark.parametrize(("params", "message"), [
    ((), "module:function"),
    (("policy:=test.nodes.policy.hand_policy:missing",), "has no 'missing'"),
    (("policy:=test.nodes.policy.hand_policy:damping", "history:=0"), "history"),
])
def test_bad_start_up_parameters_exit_2_with_one_line(params, message):
    proc = _start(*params)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0], err
    assert "Traceback" not in err


@pytest.mark.slow
def test_sigint_while_running_exits_0():
    proc = _start("policy:=test.nodes.policy.hand_policy:damping")
    try:
        deadline = time.monotonic() + 120
        seen = ""
        while "policy test.nodes.policy.hand_policy:damping" not in seen:
            assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
            seen += proc.stderr.readline()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0
        assert "Traceback" not in proc.stderr.read()
    finally:
        if proc.poll() is None:
            proc.kill()
