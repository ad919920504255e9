"""The catalogue (drill_sim_ros.catalogue) is where the rig's topics and channels come from:
a fake surface channel added to it reaches the surface sensors, the WITS feed, the
controller's measurements, the Foxglove layout and the docs' topic table; the tables agree
with the WITS record; the docs' tables are current; one rate rule."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from drill_sim_ros import catalogue
from drill_sim_ros.paramspec import ConfigError
from drill_sim_ros.wits.record import ITEMS

ROOT = Path(__file__).resolve().parents[1]

#: Run in a fresh interpreter: the fake channel (the motor torque, which has no surface
#: sensor) goes into the catalogue before any consumer is imported.
FAKE = r'''
import json, sys
from drill_sim_ros import catalogue
fake = catalogue.Channel("motor_torque", "N*m", "", 50.0, 1.0, 50.0, 0.0, 0.0, "0199",
                         "motor_torque")
catalogue.SURFACE_CHANNELS = (*catalogue.SURFACE_CHANNELS, fake)
from drill_sim_ros.control.measurements import SURFACE_TOPICS, SurfaceEstimator, topics_for
from drill_sim_ros.layout import PLANNED_TOPICS, text
from drill_sim_ros.physics import RigConfig, RigModel
from drill_sim_ros.physics.instruments import Instruments
from drill_sim_ros.physics.sensors import SENSOR_PARAMETERS
from drill_sim_ros.wits.feed import SURFACE_CHANNELS, Feed
sys.path.insert(0, sys.argv[1])
from topic_table import markdown_table

config = RigConfig.from_params({"sensors.enabled": True})
model = RigModel(config)
instruments = Instruments(config)
instruments.start(model.outputs())
instruments.run(model, 100, 100)
feed = Feed("si", "surface")
feed.take_surface("motor_torque", 1.0)
estimator = SurfaceEstimator()
estimator.on_message("surface/motor_torque", 0.0, 123.0)
print(json.dumps({
    "parameters": [p.name for p in SENSOR_PARAMETERS if p.name.startswith("sensors.motor")],
    "instrument topics": list(instruments.topics),
    "readings": sorted({topic for _, topic, _ in instruments.take()}),
    "wits channels": list(SURFACE_CHANNELS),
    "wits uses surface": feed.uses_surface("motor_torque"),
    "measurement topic": SURFACE_TOPICS.get("motor_torque"),
    "topics for": topics_for(("motor_torque",), "surface"),
    "estimated": estimator.measurements().motor_torque,
    "layout": "/surface/motor_torque.data" in text(),
    "planned": "/surface/motor_torque" in PLANNED_TOPICS,
    "docs": "`surface/motor_torque`" in markdown_table(catalogue.instrument_topic_specs()),
}))
'''


def test_a_channel_added_to_the_catalogue_reaches_every_consumer():
    run = subprocess.run([sys.executable, "-c", FAKE, str(ROOT / "tools")], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    got = json.loads(run.stdout)
    assert got["parameters"] == [f"sensors.motor_torque.{p}" for p in
                                 ("noise", "resolution", "rate_hz", "delay", "filter")]
    assert "surface/motor_torque" in got["instrument topics"]
    assert "surface/motor_torque" in got["readings"]  # the sensors sample it
    assert "motor_torque" in got["wits channels"] and got["wits uses surface"]
    assert got["measurement topic"] == "surface/motor_torque"
    assert got["topics for"] == {"surface/motor_torque": "motor_torque"}
    assert got["estimated"] == 123.0
    assert got["layout"] and got["planned"] and got["docs"]


def test_without_the_fake_no_consumer_has_it():
    from drill_sim_ros.control.measurements import SURFACE_TOPICS
    from drill_sim_ros.layout import text
    from drill_sim_ros.wits.feed import SURFACE_CHANNELS

    assert "motor_torque" not in SURFACE_TOPICS and "motor_torque" not in SURFACE_CHANNELS
    assert "/surface/motor_torque" not in text()


def test_each_channels_wits_item_is_the_record_item_of_that_channel():
    channel_of = {item.code: item.channel for item in ITEMS}
    for c in catalogue.SURFACE_CHANNELS:
        assert channel_of[c.wits] == c.name, c


def test_the_docs_topic_tables_are_the_catalogues():
    run = subprocess.run([sys.executable, str(ROOT / "tools" / "topic_table.py"), "--check"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr


def test_the_outputs_and_joints_by_feature():
    assert list(catalogue.scalar_topics(axial=False)) == [
        "bit_speed", "top_drive_speed", "string_torque", "friction_torque", "bit_torque",
        "motor_torque"]
    full = catalogue.scalar_topics(axial=True, hydraulics=True, motor=True)
    assert list(full)[-4:] == ["flow_rate", "standpipe_pressure", "differential_pressure",
                               "motor_speed"]
    assert catalogue.joints(False, motor=True)[0] == ("top_drive", "bit")
    assert catalogue.joints(True, motor=True)[0] == ("top_drive", "bit", "block",
                                                     "bit_axial", "motor")
    assert catalogue.COMMAND_TOPICS == ("cmd_speed", "cmd_torque", "cmd_wob",
                                        "cmd_block_speed", "cmd_flow_rate")


@pytest.mark.parametrize("rate, steps", [(100.0, 10), (1000.0, 1), (0.5, 2000)])
def test_a_rate_that_divides_rate_hz_gives_whole_steps(rate, steps):
    assert catalogue.whole_steps("x.rate_hz", rate, 1000.0) == steps


@pytest.mark.parametrize("rate", [300.0, 2000.0, 0.0])
def test_a_rate_that_does_not_divide_rate_hz_is_refused_by_name(rate):
    with pytest.raises(ConfigError, match=r"^x\.rate_hz: must divide rate_hz = 1000 Hz"):
        catalogue.whole_steps("x.rate_hz", rate, 1000.0)
