"""The WITS feed's frames, read back with the tests' own decoder (``wits0``): the format, the
values in every unit set against conversion factors written here, the date and time, the
surface WOB, the choice of surface or exact channels, and the parameter checks."""

import calendar
import math

import pytest

from drill_sim_ros.paramspec import ConfigError
from drill_sim_ros.surface_wob import ZERO_TIME
from drill_sim_ros.wits import UNIT_SETS, Feed
from drill_sim_ros.wits.feed import settings

from .wits0 import Decoder

#: SI value of one unit sent, per unit set and quantity (NIST SP 811 appendix B, written
#: here apart from the package), and the quantisation step the tests allow half of.
FT, LBF, GAL, PSI_PA = 0.3048, 4.4482216152605, 3.785411784e-3, 6894.757293168361
RPM = 2 * math.pi / 60
ONE_UNIT = {
    "metric": {"length": 1.0, "rop": 1 / 3600, "force": 1e3, "torque": 1e3, "speed": RPM,
               "pressure": 1e3, "flow": 1e-3 / 60},
    "imperial": {"length": FT, "rop": FT / 3600, "force": 1e3 * LBF, "torque": 1e3 * LBF * FT,
                 "speed": RPM, "pressure": PSI_PA, "flow": GAL / 60},
    "si": {"length": 1.0, "rop": 1.0, "force": 1.0, "torque": 1.0, "speed": 1.0,
           "pressure": 1.0, "flow": 1.0},
}
ONE_UNIT["metric_tonnes"] = {**ONE_UNIT["metric"], "force": 1000 * 9.80665}
ONE_UNIT["metric_kdan"] = {**ONE_UNIT["metric"], "force": 1e4}
#: code -> (channel, quantity)
CODES = {"0108": ("bit_depth", "length"), "0110": ("hole_depth", "length"),
         "0112": ("block_position", "length"), "0113": ("rop", "rop"),
         "0114": ("hook_load", "force"), "0116": ("wob", "force"),
         "0118": ("string_torque", "torque"), "0120": ("top_drive_speed", "speed"),
         "0121": ("standpipe_pressure", "pressure"), "0130": ("flow_rate", "flow")}
STATE = {"bit_depth": 2929.93, "hole_depth": 2929.9, "block_position": 1.03,
         "rop": 0.00423, "hook_load": 8.1234e5, "string_torque": 1.3456e4,
         "top_drive_speed": 12.0, "standpipe_pressure": 1.87654e7, "flow_rate": 0.0333}
OFF_BOTTOM_HOOK_LOAD = 9.0e5


def _decode(frame: bytes) -> dict[str, str]:
    decoder = Decoder()
    (got,) = decoder.feed(frame)
    assert decoder.pending == b"" and decoder.current is None
    return got


def _zero(feed: Feed, t0: float, hook_load: float) -> float:
    """Frames once a second at this hook load (N) from ``t0`` until the zero spans
    ZERO_TIME s (the first frame gives the block's speed only); the time after them."""
    frames = round(ZERO_TIME) + 2
    for k in range(frames):
        feed.take_exact("hook_load", hook_load)
        feed.frame(t0 + k)
    return t0 + frames


def _drilling_feed(units="metric", source="exact") -> Feed:
    feed = Feed(units, source)
    for name, value in STATE.items():
        feed.take_exact(name, value)
    feed.take_exact("bit_depth", 2929.0)  # off bottom, rotating, the block still: the zero
    _zero(feed, -20.0, OFF_BOTTOM_HOOK_LOAD)
    for name, value in STATE.items():
        feed.take_exact(name, value)
    return feed


def test_a_frame_is_ampersands_lines_of_code_and_value_and_bangs_with_crlf():
    frame = _drilling_feed().frame(0.0)
    lines = frame.split(b"\r\n")
    assert lines[0] == b"&&" and lines[-2] == b"!!" and lines[-1] == b""
    assert b"\n" not in frame.replace(b"\r\n", b"")
    got = _decode(frame)
    assert list(got) == ["0105", "0106", "0108", "0110", "0112", "0113", "0114", "0116",
                         "0118", "0120", "0121", "0130"]


@pytest.mark.parametrize("units", sorted(UNIT_SETS))
def test_values_match_the_state_in_every_unit_set_within_the_quantisation(units):
    got = _decode(_drilling_feed(units).frame(0.0))
    expected = {**STATE, "wob": OFF_BOTTOM_HOOK_LOAD - STATE["hook_load"]}
    for code, (channel, quantity) in CODES.items():
        text = got[code]
        decimals = len(text.partition(".")[2])
        sent = float(text)
        want = expected[channel] / ONE_UNIT[units][quantity]
        assert abs(sent - want) <= 0.5 * 10.0 ** -decimals * (1 + 1e-9), (code, text, want)
        assert abs(sent - want) <= 5e-4 * max(abs(want), 1.0), (code, text, want)


def test_metric_values_are_the_drilling_display_units():
    got = _decode(_drilling_feed().frame(0.0))
    assert got["0113"] == "15.23"  # m/h
    assert got["0114"] == "812.34"  # kN
    assert got["0116"] == "87.66"  # kN
    assert got["0118"] == "13.456"  # kN·m
    assert got["0120"] == "114.59"  # rpm
    assert got["0121"] == "18765.4"  # kPa
    assert got["0130"] == "1998.0"  # L/min


def test_date_and_time_are_the_clock_in_utc():
    t = calendar.timegm((2026, 12, 21, 20, 22, 31)) + 0.999
    got = _decode(_drilling_feed().frame(t))
    assert (got["0105"], got["0106"]) == ("261221", "202231")
    got = _decode(Feed().frame(3 * 3600 + 25 * 60 + 7.5))  # sim time from zero
    assert (got["0105"], got["0106"]) == ("700101", "032507")


def test_surface_wob_is_the_off_bottom_hook_load_minus_the_hook_load():
    feed = Feed("si", "exact")
    assert "0116" not in _decode(feed.frame(0.0))  # nothing known
    feed.take_exact("top_drive_speed", 12.0)
    feed.take_exact("block_position", 30.0)
    t = _zero(feed, 1.0, 9.0e5)
    assert "0116" not in _decode(feed.frame(t))  # depths unknown: no zero
    feed.take_exact("bit_depth", 100.0)
    feed.take_exact("hole_depth", 101.0)
    feed.take_exact("hook_load", 9.1e5)
    assert "0116" not in _decode(feed.frame(t + 1.0))  # off bottom: the zero is being taken
    t = _zero(feed, t + 2.0, 9.1e5)
    assert _decode(feed.frame(t))["0116"] == "0.0"
    feed.take_exact("bit_depth", 101.001)  # on bottom
    feed.take_exact("hook_load", 8.5e5)
    assert _decode(feed.frame(t + 1.0))["0116"] == "60000.0"
    feed.take_exact("hook_load", 8.0e5)
    assert _decode(feed.frame(t + 2.0))["0116"] == "110000.0"
    feed.take_exact("bit_depth", 100.5)  # picked up off bottom again: a new zero
    feed.take_exact("hook_load", 9.05e5)
    assert _decode(feed.frame(t + 3.0))["0116"] == "5000.0"  # the old zero until then
    for k in range(round(ZERO_TIME) + 1):  # the block moving: no new zero
        feed.take_exact("block_position", 30.0 + 0.02 * k)
        assert _decode(feed.frame(t + 4.0 + k))["0116"] == "5000.0"
    t = _zero(feed, t + 5.0 + ZERO_TIME, 9.05e5)
    assert _decode(feed.frame(t))["0116"] == "0.0"
    feed.take_exact("hook_load", 9.0e5)
    feed.request_zero()  # on request
    t = _zero(feed, t + 1.0, 9.0e5)
    assert _decode(feed.frame(t))["0116"] == "0.0"


def test_source_auto_takes_a_surface_channel_only_while_it_is_published():
    feed = _drilling_feed("si", "auto")
    feed.take_surface("top_drive_speed", 11.5)
    feed.take_surface("hook_load", 8.0e5)  # on bottom: no zero of its own yet
    assert _decode(feed.frame(0.0))["0120"] == "12.0000"  # not live: exact
    got = _decode(feed.frame(0.0, live={"top_drive_speed", "hook_load", "flow_rate"}))
    assert got["0120"] == "11.5000" and got["0114"] == "800000.0"
    assert "0116" not in got  # the surface hook load has no off-bottom zero yet
    assert got["0130"] == "0.0333000"  # live but no surface sample: exact
    assert got["0118"] == "13456.00"  # not live: exact


def test_source_surface_leaves_out_surface_channels_without_a_sample():
    feed = _drilling_feed("si", "surface")
    feed.take_surface("string_torque", 1.2e4)
    got = _decode(feed.frame(0.0))
    assert got["0118"] == "12000.00"
    for code in ("0112", "0114", "0116", "0120", "0121", "0130"):
        assert code not in got
    for code in ("0108", "0110", "0113"):  # the depths and ROP stay exact
        assert code in got


def test_source_exact_ignores_the_surface_channels():
    feed = _drilling_feed("si", "exact")
    feed.take_surface("top_drive_speed", 11.5)
    assert _decode(feed.frame(0.0, live={"top_drive_speed"}))["0120"] == "12.0000"


def test_non_finite_values_are_left_out_and_no_negative_zero_is_sent():
    feed = Feed("metric", "exact")
    feed.take_exact("rop", math.nan)
    feed.take_exact("string_torque", math.inf)
    feed.take_exact("top_drive_speed", -1e-9)
    got = _decode(feed.frame(0.0))
    assert "0113" not in got and "0118" not in got
    assert got["0120"] == "0.00"


@pytest.mark.parametrize("values, name", [
    ({"rate_hz": 0.0}, "rate_hz"), ({"rate_hz": 51.0}, "rate_hz"),
    ({"rate_hz": "fast"}, "rate_hz"), ({"port": 70000}, "port"), ({"port": 1.5}, "port"),
    ({"units": "feet"}, "units"), ({"source": "downhole"}, "source"),
    ({"host": "  "}, "host"), ({"max_clients": 0}, "max_clients"),
    ({"send_buffer_limit": 10}, "send_buffer_limit"), ({"bogus": 1}, "bogus"),
])
def test_bad_parameters_are_refused_naming_them(values, name):
    with pytest.raises(ConfigError) as err:
        settings(values)
    assert err.value.name == name
    assert str(err.value).startswith(f"{name}: ") and "\n" not in str(err.value)


def test_default_parameters():
    s = settings({})
    assert (s["host"], s["port"], s["rate_hz"], s["units"], s["source"]) == (
        "127.0.0.1", 12345, 1.0, "metric", "auto")
