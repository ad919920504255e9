"""Surface sensors, mud-pulse telemetry and the instruments against closed forms: the
filter's step response, the noise's standard deviation, quantisation, the delay, the
frame's bit budget and latency; readings independent of how the steps are grouped; bad
values named in one line."""

import math
import random

import numpy as np
import pytest

from drill_sim_ros.physics import COLUMN, ConfigError, RigConfig, RigModel
from drill_sim_ros.physics.instruments import Instruments
from drill_sim_ros.physics.sensors import ChannelParams, SurfaceChannel, quantize
from drill_sim_ros.physics.telemetry import MudPulse, TelemetryParams, decode, encode

PAPER_LENGTH = 2500.0 + 428.9  # m: string.length + string.collar_length (defaults)


def channel(noise=0.0, resolution=0.0, rate=100.0, delay=0.0, tau=0.0, seed=0):
    params = ChannelParams(name="hook_load", index=0, noise=noise, resolution=resolution,
                           rate_hz=rate, delay=delay, filter=tau, stride=round(1000 / rate),
                           delay_samples=math.floor(delay * rate + 0.5))
    return SurfaceChannel(params, seed)


def test_quantisation_rounds_to_the_nearest_step():
    assert quantize(0.26, 0.1) == pytest.approx(0.3)
    assert quantize(-0.26, 0.1) == pytest.approx(-0.3)
    assert quantize(0.24, 0.1) == pytest.approx(0.2)
    assert quantize(1234.5678, 0.0) == 1234.5678
    ch = channel(resolution=100.0)
    assert [ch.sample(x) for x in (149.0, 151.0, -49.0, 1e5 + 50.0)] == \
        [100.0, 200.0, 0.0, 100100.0]


def test_filter_step_response_is_the_first_order_closed_form():
    tau, rate = 0.1, 100.0
    ch = channel(tau=tau, rate=rate)
    assert ch.sample(0.0) == 0.0  # the first sample starts the filter
    got = [ch.sample(1.0) for _ in range(50)]
    want = [1.0 - math.exp(-j / rate / tau) for j in range(1, 51)]
    assert got == pytest.approx(want, abs=1e-12)


def test_noise_has_the_given_standard_deviation_and_no_bias():
    sigma, n = 2000.0, 40000
    ch = channel(noise=sigma, seed=7)
    x = np.array([ch.sample(5.0e5) for _ in range(n)])
    assert abs(x.std() / sigma - 1.0) < 0.03  # the estimate's own spread is 0.35 %
    assert abs(x.mean() - 5.0e5) < 4.0 * sigma / math.sqrt(n)
    other = channel(noise=sigma, seed=8)
    assert [other.sample(0.0) for _ in range(5)] != list(x[:5] - 5.0e5)


def test_delay_shifts_by_whole_sample_periods():
    ch = channel(delay=0.05, rate=100.0)  # 5 samples
    got = [ch.sample(float(j)) for j in range(20)]
    assert got[:5] == [None] * 5
    assert got[5:] == [float(j) for j in range(15)]
    ch = channel(delay=0.0149, rate=100.0)  # rounds to 1 sample
    assert [ch.sample(float(j)) for j in range(3)] == [None, 0.0, 1.0]


def test_encoding_step_range_and_clipping():
    assert encode(0.0, 150.0, 8) == 0
    assert encode(150.0, 150.0, 8) == 255
    assert encode(200.0, 150.0, 8) == 255 and encode(-3.0, 150.0, 8) == 0
    step = 150.0 / 255
    for v in (0.3, 49.99, 77.7, 149.0):
        d = decode(encode(v, 150.0, 8), 150.0, 8)
        assert abs(d - v) <= step / 2 + 1e-12
    assert decode(encode(1.0, 2.0, 6), 2.0, 6) == pytest.approx(round(1.0 / 2.0 * 63) * 2.0 / 63)


def telemetry(**values):
    v = {"telemetry.frame": "bit_speed_avg:8,bit_speed_min:8,bit_speed_max:8,wob:10,"
                            "torque:10,ssi:6",
         "telemetry.overhead_bits": 12, "telemetry.bit_rate": 2.0,
         "telemetry.sample_hz": 100.0, "telemetry.wave_speed": 1400.0,
         "telemetry.speed_max": 150.0, "telemetry.wob_max": 5e5, "telemetry.torque_max": 1e5,
         "telemetry.min_flow_rate": 1e-3, "rate_hz": 1000.0, "mud.density": 1200.0,
         "mud.bulk_modulus": 2.2e9, **values}
    return TelemetryParams.from_values(v, axial=True)


def run_pulse(params, seconds, speed, flow=lambda t: 1.0, depth=3000.0):
    pulse = MudPulse(params)
    frames = []
    for i in range(round(seconds * params.sample_hz)):
        t = i / params.sample_hz
        channels = {"bit_speed": speed(t), "wob": 6.0e4, "friction_torque": 1.5e4}
        frames += pulse.sample(t, channels, flow(t), depth)
    return pulse, frames


def test_frame_bit_budget_period_and_latency():
    p = telemetry()
    assert p.bits == 12 + 8 + 8 + 8 + 10 + 10 + 6
    assert p.transmission_time == pytest.approx(62 / 2.0)
    assert p.frame_period == pytest.approx(31.0)
    _, frames = run_pulse(p, 130.0, lambda t: 20.0)
    latency = 62 / 2.0 + 3000.0 / 1400.0  # B/R + depth/c
    assert [f.window_end for f in frames] == pytest.approx([31.0, 62.0, 93.0])
    for f in frames:
        assert latency <= f.age < latency + 1.0 / p.sample_hz + 1e-9
        assert f.values["wob"] == pytest.approx(decode(encode(6.0e4, 5e5, 10), 5e5, 10))
        assert f.values["bit_speed_avg"] == pytest.approx(decode(encode(20.0, 150.0, 8),
                                                                 150.0, 8))
    # odd numbers: the frame period is the transmission time rounded up to whole samples
    q = telemetry(**{"telemetry.bit_rate": 3.0, "telemetry.sample_hz": 10.0})
    assert q.frame_period == pytest.approx(math.ceil(62 / 3.0 * 10.0) / 10.0)


def test_wave_speed_from_the_mud_by_default():
    p = telemetry(**{"telemetry.wave_speed": 0.0})
    assert p.wave_speed == pytest.approx(math.sqrt(2.2e9 / 1200.0))


def test_frame_statistics_and_stick_slip_index_over_the_window():
    p = telemetry(**{"telemetry.frame": "bit_speed_min:12,bit_speed_max:12,ssi:12"})
    _, frames = run_pulse(p, 60.0, lambda t: 20.0 + 10.0 * math.sin(2 * math.pi * t / 2.0))
    f = frames[0]
    assert f.values["bit_speed_min"] == pytest.approx(10.0, abs=0.05)
    assert f.values["bit_speed_max"] == pytest.approx(30.0, abs=0.05)
    assert f.values["ssi"] == pytest.approx(10.0 / 20.0, abs=2e-3)


def test_pumps_off_no_frames():
    p = telemetry()
    pulse, frames = run_pulse(p, 200.0, lambda t: 20.0,
                              flow=lambda t: 0.0 if 40.0 < t < 100.0 else 0.03)
    ends = [f.window_end for f in frames]
    # frame 0 goes up during 31-62 s (pumps off from 40 s), frames 1 (62-93 s) too;
    # frame 2 from 93 s meets the pumps off up to 100 s; frames 3 (sent 124-155 s) and 4
    # (155-186 s, at the surface 188.1 s) arrive
    assert ends == pytest.approx([124.0, 155.0])
    assert pulse.lost == 3


def readings(config, chunks, every=10, seconds=40.0):
    """The exact rows at ``every`` steps and every reading, stepping in ``chunks``."""
    model = RigModel(config)
    instruments = Instruments(config)
    instruments.start(model.outputs())
    rows, left, rng = [], round(seconds * config.rate_hz), random.Random(3)
    while left:
        n = min(left, chunks(rng))
        rows.append(instruments.run(model, n, every))
        left -= n
    return np.concatenate(rows), instruments.take()


def test_readings_do_not_depend_on_the_step_grouping():
    cfg = RigConfig.from_params({"sensors.enabled": True, "sensors.seed": 11,
                                 "telemetry.bit_rate": 6.0})
    ref_rows, ref = readings(cfg, lambda rng: 1000)
    for chunks, every in ((lambda rng: 1, 10), (lambda rng: 10, 10),
                          (lambda rng: rng.randint(1, 777), 10), (lambda rng: 500, 50)):
        rows, got = readings(cfg, chunks, every)
        assert got == ref  # == on floats: the same readings, bit for bit
        if every == 10:
            assert np.array_equal(rows, ref_rows)
    # the exact rows are the model's own, with or without the instruments
    plain = RigModel(RigConfig.from_params()).run(40000, every=10)
    assert np.array_equal(plain, ref_rows)
    topics = {topic for _, topic, _ in ref}
    assert topics == set(cfg.sensors.topics())
    frames = [v for _, topic, v in ref if topic == "downhole/frame_age"]
    assert frames and all(a > PAPER_LENGTH / cfg.sensors.telemetry.wave_speed for a in frames)


def test_memory_holds_the_exact_bit_channels():
    cfg = RigConfig.from_params({"sensors.enabled": True, "downhole_memory.rate_hz": 50.0})
    rows, got = readings(cfg, lambda rng: 333, every=20, seconds=5.0)
    memory = [v for _, topic, v in got if topic == "downhole_memory/bit_speed"]
    assert memory[1:] == list(rows[:, COLUMN["bit_speed"]])
    torque = [v for _, topic, v in got if topic == "downhole_memory/torque"]
    assert torque[1:] == list(rows[:, COLUMN["friction_torque"]])
    none = RigConfig.from_params({"sensors.enabled": True, "downhole_memory.rate_hz": 0.0})
    assert not any(t.startswith("downhole_memory/") for t in none.sensors.topics())


def test_surface_readings_follow_the_exact_outputs():
    cfg = RigConfig.from_params({"sensors.enabled": True,
                                 "sensors.top_drive_speed.noise": 0.0,
                                 "sensors.top_drive_speed.filter": 0.0,
                                 "sensors.top_drive_speed.delay": 0.03,
                                 "sensors.top_drive_speed.rate_hz": 100.0,
                                 "sensors.top_drive_speed.resolution": 0.0})
    rows, got = readings(cfg, lambda rng: 250, every=10, seconds=5.0)
    speed = [v for _, topic, v in got if topic == "surface/top_drive_speed"]
    times = [t for t, topic, _ in got if topic == "surface/top_drive_speed"]
    exact = [RigModel(cfg).outputs()[COLUMN["top_drive_speed"]],
             *rows[:, COLUMN["top_drive_speed"]]]
    assert speed == exact[:-3]  # three samples late
    assert times[0] == pytest.approx(0.03)


def test_sensors_off_by_default():
    assert RigConfig.from_params().sensors is None
    with pytest.raises(ValueError, match=r"sensors\.enabled"):
        Instruments(RigConfig.from_params())


@pytest.mark.parametrize(("values", "name"), [
    ({"sensors.hook_load.rate_hz": 300.0, "axial.enabled": False}, None),
    ({"sensors.string_torque.rate_hz": 300.0}, "sensors.string_torque.rate_hz"),
    ({"sensors.string_torque.noise": -1.0}, "sensors.string_torque.noise"),
    ({"sensors.top_drive_speed.delay": math.nan}, "sensors.top_drive_speed.delay"),
    ({"telemetry.frame": "bit_speed:8"}, "telemetry.frame"),
    ({"telemetry.frame": "ssi:0"}, "telemetry.frame"),
    ({"telemetry.frame": "ssi:4,ssi:4"}, "telemetry.frame"),
    ({"telemetry.frame": "wob:8"}, "telemetry.frame"),  # no WOB without axial dynamics
    ({"telemetry.sample_hz": 3.0}, "telemetry.sample_hz"),
    ({"telemetry.bit_rate": 0.0}, "telemetry.bit_rate"),
    ({"downhole_memory.rate_hz": 7.0}, "downhole_memory.rate_hz"),
    ({"mud.density": 0.0}, "telemetry.wave_speed"),
    ({"sensors.seed": 1.5}, "sensors.seed"),
])
def test_bad_values_name_the_parameter(values, name):
    if name is None:  # a channel the rig does not have is not checked
        assert RigConfig.from_params({"sensors.enabled": True, **values}).sensors
        return
    with pytest.raises(ConfigError) as err:
        RigConfig.from_params({"sensors.enabled": True, **values})
    assert err.value.name == name
    assert "\n" not in str(err.value)


def test_a_rig_with_pumps_reads_every_channel_and_stops_telemetry_with_the_pumps():
    from pathlib import Path

    from drill_sim_ros.paramfile import load_param_file
    from drill_sim_ros.rig_parameters import RigSettings

    preset = load_param_file(Path(__file__).parents[2] / "config" / "drilling_motor.yaml")
    cfg = RigSettings.from_params({**preset, "sensors.enabled": True,
                                   "telemetry.bit_rate": 20.0}).config
    assert {"surface/hook_load", "surface/block_position", "surface/standpipe_pressure",
            "surface/flow_rate", "downhole/wob"} <= set(cfg.sensors.topics())
    _, one = readings(cfg, lambda rng: 1000, seconds=12.0)
    _, other = readings(cfg, lambda rng: rng.randint(1, 300), seconds=12.0)
    assert one == other
    assert any(topic == "downhole/wob" for _, topic, _ in one)
    off = RigSettings.from_params({**preset, "sensors.enabled": True,
                                   "telemetry.bit_rate": 20.0, "pumps.flow_rate": 0.0}).config
    _, quiet = readings(off, lambda rng: 1000, seconds=12.0)
    assert not any(topic.startswith("downhole/") for _, topic, _ in quiet)
    assert any(topic == "surface/flow_rate" for _, topic, _ in quiet)
