"""`drill-sim` end to end: bags that rosbags opens, summaries, figures, and bad input."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from drill_sim_ros.cli import main

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "config" / "paper_table1.yaml"
TOPICS = {"/bit_speed", "/top_drive_speed", "/string_torque", "/friction_torque",
          "/bit_torque", "/motor_torque", "/joint_states"}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim")
    code = main(["simulate", str(PAPER), "--duration", "40", "--record-rate", "50",
                 "--out", str(out / "bag"), "--summary", str(out / "s.json"),
                 "--plot", str(out / "p.png")])
    assert code == 0
    return out


def test_bag_opens_with_rosbags_and_holds_every_topic(run):
    from rosbags.highlevel import AnyReader

    with AnyReader([run / "bag"]) as reader:
        assert {c.topic for c in reader.connections} == TOPICS
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types["/joint_states"] == "sensor_msgs/msg/JointState"
        assert types["/bit_speed"] == "std_msgs/msg/Float64"
        stamps, speeds, joint = [], [], []
        for conn, stamp, raw in reader.messages():
            msg = reader.deserialize(raw, conn.msgtype)
            if conn.topic == "/bit_speed":
                stamps.append(stamp)
                speeds.append(msg.data)
            elif conn.topic == "/joint_states":
                joint.append(msg)
    # 40 s at 50 Hz from t = 0: 2001 samples per topic, on the 20 ms grid.
    assert len(stamps) == 2001
    assert stamps[0] == 0 and np.all(np.diff(stamps) == 20_000_000)
    assert len(joint) == 2001
    assert list(joint[-1].name) == ["top_drive", "bit"]
    assert joint[-1].header.stamp.sec == 40
    assert joint[-1].velocity[1] == speeds[-1]
    assert min(speeds) == 0.0 and max(speeds) > 100.0


def test_bag_metadata_is_rosbag2_v9(run):
    meta = yaml.safe_load((run / "bag" / "metadata.yaml").read_text())
    info = meta["rosbag2_bagfile_information"]
    assert info["version"] == 9
    assert info["storage_identifier"] == "mcap"
    assert info["relative_file_paths"] == ["bag_0.mcap"]
    assert info["message_count"] == 7 * 2001


def test_summary_and_figure(run):
    summary = json.loads((run / "s.json").read_text())
    m = summary["metrics"]
    assert m["stick_fraction"] > 0.2
    assert m["peak_over_top_drive_speed"] > 2.0
    assert m["stick_slip_index"] > 1.0
    assert 6.0 < m["period_s"] < 7.0
    assert summary["model"]["stiffness"] == [432.0]
    png = (run / "p.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 50_000


def test_params_prints_the_lumped_model(capsys):
    assert main(["params", str(ROOT / "config" / "paper_geometry.yaml")]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["stiffness"] == pytest.approx([387.909], abs=1e-3)
    assert doc["inertia"][1] == pytest.approx(388.0, abs=0.01)
    assert doc["ground_damping"] == pytest.approx([18.0, 18.0])
    assert doc["static_torque"] == 57950.0


def test_params_accepts_the_rig_nodes_run_time_parameters(capsys):
    """A rig file for the node (lockstep, publish_clock) is a valid drill-sim file too."""
    assert main(["params", str(ROOT / "test" / "data" / "golden_rig.yaml")]) == 0
    assert json.loads(capsys.readouterr().out)["stiffness"] == [432.0]


def test_params_checks_the_rig_nodes_run_time_parameters(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("rig:\n  ros__parameters:\n    lockstep: 1\n")
    assert main(["params", str(bad)]) == 2
    assert "lockstep: expected true or false" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("body", "args", "message"),
    [
        ("    friction:\n      statik_torque: 1.0\n", [], "friction.statik_torque: unknown"),
        ("    friction:\n      static_torque: abc\n", [], "friction.static_torque: expected"),
        ("    friction:\n      static_torque: .nan\n", [], "friction.static_torque: must be"),
        ("    string:\n      inertia: [1.0, 0.0]\n", [], "string.inertia: value 1"),
        ("    string:\n      inertia: [1.0, 2.0, 3.0]\n", [], "string.stiffness: needs 2"),
        ("    rate_hz: 1000.0\n", ["--record-rate", "300"], "--record-rate: must divide"),
        ("    rate_hz: 1000.0\n", ["--duration", "-1"], "--duration: must be"),
    ],
)
@pytest.mark.slow
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, body, args, message):
    cfg = tmp_path / "bad.yaml"
    cfg.write_text("rig:\n  ros__parameters:\n" + body)
    argv = [sys.executable, "-m", "drill_sim_ros.cli", "simulate", str(cfg),
            "--duration", "1", "--out", str(tmp_path / "bag"), "--summary",
            str(tmp_path / "s.json"), *args]
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.yaml"]


def test_existing_bag_is_never_overwritten(tmp_path, capsys):
    (tmp_path / "bag").mkdir()
    code = main(["simulate", str(PAPER), "--duration", "1", "--out", str(tmp_path / "bag")])
    assert code == 2
    assert "already exists" in capsys.readouterr().err
    assert list((tmp_path / "bag").iterdir()) == []


@pytest.mark.slow
def test_missing_message_definitions_fail_before_the_bag_exists(tmp_path, monkeypatch, capsys):
    from drill_sim_ros.bag import UnknownMessageTypeError, msgdefs

    def missing(type_name):
        raise UnknownMessageTypeError(f"unknown message type {type_name}")

    monkeypatch.setattr(msgdefs, "message_definition", missing)
    assert main(["simulate", str(PAPER), "--duration", "1", "--out", str(tmp_path / "bag")]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "unknown message type" in lines[0], lines
    assert not (tmp_path / "bag").exists()


@pytest.mark.slow
def test_simulate_writes_the_carried_definitions_without_an_ament_prefix(tmp_path):
    from rosbags.highlevel import AnyReader

    empty = tmp_path / "prefix"
    empty.mkdir()
    env = {**os.environ, "AMENT_PREFIX_PATH": str(empty)}
    proc = subprocess.run([sys.executable, "-m", "drill_sim_ros.cli", "simulate", str(PAPER),
                           "--duration", "1", "--out", str(tmp_path / "bag")],
                          capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr
    with AnyReader([tmp_path / "bag"]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types["/joint_states"] == "sensor_msgs/msg/JointState"
        assert types["/bit_speed"] == "std_msgs/msg/Float64"
        assert sum(1 for _ in reader.messages()) > 0


def test_drilling_run_records_the_drilling_topics_and_figure(tmp_path, capsys):
    from rosbags.highlevel import AnyReader

    from drill_sim_ros.paramfile import load_param_file
    from drill_sim_ros.physics import AXIAL_COLUMN, Commands, RigConfig, RigModel

    preset = ROOT / "config" / "drilling_vertical.yaml"
    rig = yaml.safe_load(preset.read_text())
    rig["rig"]["ros__parameters"]["hoist"]["block_speed"] = 0.05  # tags bottom after 20 s
    config = tmp_path / "drill.yaml"
    config.write_text(yaml.safe_dump(rig))
    code = main(["simulate", str(config), "--duration", "60", "--record-rate", "10",
                 "--out", str(tmp_path / "bag"), "--plot", str(tmp_path / "p.png"),
                 "--summary", str(tmp_path / "s.json")])
    assert code == 0
    assert "rate of penetration" in capsys.readouterr().out
    assert (tmp_path / "p_drilling.png").stat().st_size > 10_000
    drilling = {"/hook_load", "/block_position", "/block_speed", "/bit_depth", "/hole_depth",
                "/wob", "/rop", "/depth_of_cut"}
    rop, joints = [], []
    with AnyReader([tmp_path / "bag"]) as reader:
        assert {c.topic for c in reader.connections} == TOPICS | drilling
        for conn, _, raw in reader.messages():
            if conn.topic == "/rop":
                rop.append(reader.deserialize(raw, conn.msgtype).data)
            elif conn.topic == "/joint_states":
                joints.append(reader.deserialize(raw, conn.msgtype))
    model = RigModel(RigConfig.from_params(load_param_file(config)))
    model.command(Commands(block_speed=0.05))
    rows = model.run(60_000, every=100)
    assert rop[1:] == rows[:, AXIAL_COLUMN["rop"]].tolist()
    assert max(rop) > 0.0  # it drilled
    assert list(joints[-1].name) == ["top_drive", "bit", "block", "bit_axial"]
    metrics = json.loads((tmp_path / "s.json").read_text())["metrics"]
    assert metrics["rop_m_h"] == pytest.approx(metrics["rop_m_s"] * 3600.0)
    assert 0.0 < metrics["on_bottom_fraction"] <= 1.0


def test_params_prints_the_axial_chain_and_buoyed_weight(capsys):
    assert main(["params", str(ROOT / "config" / "drilling_vertical.yaml")]) == 0
    doc = json.loads(capsys.readouterr().out)
    axial = doc["axial"]
    assert len(axial["mass"]) == 11 and len(axial["axial_stiffness"]) == 10
    pipe = 7800.0 * np.pi / 4 * (0.127**2 - 0.108**2) * 2500.0
    collar = 7800.0 * np.pi / 4 * (0.180**2 - 0.103**2) * 428.9
    assert axial["string_mass"] == pytest.approx(pipe + collar + 100.0, rel=1e-12)
    assert axial["buoyed_weight"] == pytest.approx(
        (pipe + collar + 100.0) * 9.80665 * (1 - 1200.0 / 7800.0), rel=1e-12)
    assert doc["units"]["axial"]["buoyed_weight"] == "N"


def test_params_prints_the_hydraulic_losses_and_the_motors_no_load_speed(capsys):
    assert main(["params", str(ROOT / "config" / "drilling_motor.yaml")]) == 0
    doc = json.loads(capsys.readouterr().out)
    losses = doc["hydraulics"]["losses"]
    nozzles = 1200.0 * 0.0333**2 / (2 * 0.95**2 * 3.87e-4**2)
    assert losses["nozzles"] == pytest.approx(nozzles, rel=1e-12)
    assert losses["total"] == pytest.approx(losses["string"] + losses["annulus"] + nozzles)
    assert 150e5 <= losses["total"] <= 250e5  # the preset's off-bottom SPP
    assert doc["motor"]["no_load_speed"] == pytest.approx(2 * np.pi * 0.0333 / 0.0189)
    assert doc["units"]["hydraulics"]["losses"] == "Pa"
    assert doc["units"]["motor"]["no_load_speed"] == "rad/s"


def test_a_motor_run_records_the_hydraulic_topics_and_pressure_panel(tmp_path, capsys):
    from rosbags.highlevel import AnyReader

    from drill_sim_ros.paramfile import load_param_file
    from drill_sim_ros.physics import HYDRAULIC_COLUMN, RigConfig, RigModel

    config = ROOT / "config" / "drilling_motor.yaml"
    code = main(["simulate", str(config), "--duration", "5", "--record-rate", "10",
                 "--out", str(tmp_path / "bag"), "--plot", str(tmp_path / "p.png")])
    assert code == 0
    assert (tmp_path / "p_drilling.png").stat().st_size > 10_000
    hydraulic = {"/flow_rate", "/standpipe_pressure", "/differential_pressure",
                 "/motor_speed"}
    spp, joints = [], []
    with AnyReader([tmp_path / "bag"]) as reader:
        assert hydraulic <= {c.topic for c in reader.connections}
        for conn, _, raw in reader.messages():
            if conn.topic == "/standpipe_pressure":
                spp.append(reader.deserialize(raw, conn.msgtype).data)
            elif conn.topic == "/joint_states":
                joints.append(reader.deserialize(raw, conn.msgtype))
    rows = RigModel(RigConfig.from_params(load_param_file(config))).run(5_000, every=100)
    assert spp[1:] == rows[:, HYDRAULIC_COLUMN["standpipe_pressure"]].tolist()
    assert list(joints[-1].name) == ["top_drive", "bit", "block", "bit_axial", "motor"]
    assert joints[-1].velocity[4] == rows[-1, HYDRAULIC_COLUMN["motor_speed"]]


GOLDEN = ROOT / "test" / "data" / "golden_lockstep"


@pytest.mark.slow
@pytest.mark.parametrize("command", [["params", str(PAPER)],
                                     ["bag", "info", str(GOLDEN)]],
                         ids=["params", "bag-info"])
def test_a_reader_that_stops_early_is_not_an_error(command):
    """``drill-sim ... | head -1``: the closed pipe ends the command quietly with status 0."""
    proc = subprocess.Popen([sys.executable, "-m", "drill_sim_ros.cli", *command],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before the first line is written
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0 and err == b"", err.decode()


def test_simulate_records_the_rigs_view_with_sensors_enabled(tmp_path):
    from rosbags.highlevel import AnyReader

    from drill_sim_ros.paramfile import load_param_file
    from drill_sim_ros.physics import RigConfig, RigModel
    from drill_sim_ros.physics.instruments import Instruments

    rig = yaml.safe_load(PAPER.read_text())
    rig["rig"]["ros__parameters"].update({"sensors.enabled": True, "sensors.seed": 3,
                                          "telemetry.bit_rate": 10.0})
    config = tmp_path / "instruments.yaml"
    config.write_text(yaml.safe_dump(rig))
    # a record rate (20 Hz) below the sensors' 50 Hz: the readings are all there anyway
    assert main(["simulate", str(config), "--duration", "20", "--record-rate", "20",
                 "--out", str(tmp_path / "bag")]) == 0
    cfg = RigConfig.from_params(load_param_file(config))
    model = RigModel(cfg)
    instruments = Instruments(cfg)
    instruments.start(model.outputs())
    instruments.run(model, 20_000, 1)
    want: dict[str, list[tuple[int, float]]] = {}
    for t, topic, value in instruments.take():
        want.setdefault("/" + topic, []).append((round(t * 1e9), value))
    got: dict[str, list[tuple[int, float]]] = {}
    with AnyReader([tmp_path / "bag"]) as reader:
        assert {c.topic for c in reader.connections} == TOPICS | {
            "/" + t for t in cfg.sensors.topics()}
        for conn, stamp, raw in reader.messages():
            if conn.topic in want:
                got.setdefault(conn.topic, []).append(
                    (stamp, reader.deserialize(raw, conn.msgtype).data))
    assert "/downhole/frame_age" in got and "/surface/top_drive_speed" in got
    assert got == want
