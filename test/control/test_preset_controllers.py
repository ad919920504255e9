"""Every shipped preset accepts the commands of the controller started beside it as the
preset's comment says: the node's defaults with the preset's own ``controller`` section
(a preset whose drive.max_speed is below the defaults' speeds carries one)."""

import re
import shlex
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drill_sim_ros.control import Settings
from drill_sim_ros.control.tuning import load_rig_config
from drill_sim_ros.nodes.start import pip_name
from drill_sim_ros.paramfile import load_param_file, typed_scalar

CONFIG = Path(__file__).resolve().parents[2] / "config"
PRESETS = sorted(CONFIG.glob("*.yaml"))


def _controller_values(path: Path) -> dict:
    """The preset's ``controller`` section (empty if it has none)."""
    return load_param_file(path, "/controller", on_warning=lambda _: None)


@pytest.mark.parametrize("path", PRESETS, ids=lambda p: p.stem)
def test_the_rig_accepts_the_controllers_speeds(path):
    """Commands are clipped to [min_speed, max_speed]; the set-point and the profile's
    speeds lie in it: all within the rig's drive.max_speed, so none is rejected."""
    drive = load_rig_config(str(path)).drive
    s = Settings.from_values(_controller_values(path))
    for name in ("min_speed", "max_speed", "setpoint"):
        drive.check_speed(name, s[name])
    for speed in s["profile.speeds"]:
        drive.check_speed("profile.speeds", speed)


def _commented_command(path: Path) -> list[str] | None:
    """The controller command line in the preset's header comment, as words."""
    comment = " ".join(line.lstrip("#").strip() for line in path.read_text().splitlines()
                       if line.startswith("#"))
    found = re.search(r"`(ros2 run drill_sim_ros controller [^`]*)`", comment)
    return shlex.split(found[1]) if found else None


@pytest.mark.parametrize("path", [p for p in PRESETS if _controller_values(p)],
                         ids=lambda p: p.stem)
def test_a_preset_with_a_controller_section_says_to_start_the_controller_with_it(path):
    words = _commented_command(path)
    assert words is not None, f"{path.name}: no controller command in the comment"
    assert words[words.index("--params-file") + 1] == f"config/{path.name}"
    values = dict(_controller_values(path))
    for i, word in enumerate(words):
        if word == "-p":
            name, _, text = words[i + 1].partition(":=")
            values[name] = typed_scalar(text)
    s = Settings.from_values(values)  # the command's parameters are valid together
    assert s["setpoint"] == load_param_file(path)["drive.speed_setpoint"]  # the rig's speed


@pytest.mark.slow
@pytest.mark.parametrize("path", [p for p in PRESETS if _controller_values(p)][:1],
                         ids=lambda p: p.stem)
def test_the_controller_node_reads_the_presets_section(path, tmp_path):
    """rcl gives the node the preset's ``controller`` section (run under tools/isolated)."""
    pytest.importorskip("rclpy")
    exe = Path(sys.executable).parent / pip_name("controller")
    command = [str(exe)] if exe.exists() else [sys.executable, "-m",
                                               "drill_sim_ros.nodes.controller"]
    log = tmp_path / "controller.log"
    with log.open("w") as out:
        proc = subprocess.Popen([*command, "--ros-args", "--params-file", str(path)],
                                stdout=out, stderr=subprocess.STDOUT)
    try:
        expected = f"setpoint {load_param_file(path)['drive.speed_setpoint']:g} rad/s"
        deadline = time.monotonic() + 120
        while expected not in log.read_text() and proc.poll() is None \
                and time.monotonic() < deadline:
            time.sleep(0.1)
        assert expected in log.read_text(), log.read_text()
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=60) == 0, log.read_text()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
