"""QoS dicts in rosbag2 metadata v9 form."""

from __future__ import annotations

import pytest
import yaml

from drill_sim_ros.bag import BagError, qos

INF = {"sec": 9223372036, "nsec": 854775807}


def test_publisher_profile_v9_form():
    p = qos.publisher_profile(7)
    assert p == {
        "history": "keep_last",
        "depth": 7,
        "reliability": "reliable",
        "durability": "volatile",
        "deadline": INF,
        "lifespan": INF,
        "liveliness": "automatic",
        "liveliness_lease_duration": INF,
        "avoid_ros_namespace_conventions": False,
    }
    assert list(p) == list(qos.KEYS)


def test_legacy_integers_and_foxy_infinity_normalized():
    p = qos.normalize_profile(
        {
            "history": 3,
            "depth": 0,
            "reliability": 2,
            "durability": 1,
            "deadline": {"sec": 2147483647, "nsec": 4294967295},
            "lifespan": {"sec": 0, "nsec": 0},
            "liveliness": 1,
            "liveliness_lease_duration": {"sec": 1, "nsec": 5},
            "avoid_ros_namespace_conventions": False,
        }
    )
    assert p["history"] == "unknown"
    assert p["reliability"] == "best_effort"
    assert p["durability"] == "transient_local"
    assert p["deadline"] == INF
    assert p["lifespan"] == {"sec": 0, "nsec": 0}
    assert qos.duration_ns(p["liveliness_lease_duration"]) == 1_000_000_005


def test_dump_parse_round_trip_without_aliases():
    profiles = [qos.publisher_profile(10), qos.discovered_profile("best_effort")]
    text = qos.dump_profiles(profiles)
    assert "&id" not in text and "*id" not in text
    assert text.startswith("- history: keep_last\n  depth: 10\n")
    assert qos.parse_profiles(text) == profiles
    assert yaml.safe_load(text)[1]["reliability"] == "best_effort"
    assert qos.dump_profiles([]) == ""
    assert qos.parse_profiles("") == []


@pytest.mark.parametrize(
    "bad",
    [{"reliability": "sometimes"}, {"history": 9}, {"depth": "x"}, {"nope": 1}, {"deadline": "1s"}],
)
def test_invalid_profiles_rejected(bad):
    with pytest.raises(BagError):
        qos.normalize_profile({**qos.publisher_profile(), **bad})


def test_adapt_request_to_offers_like_rosbag2():
    rel = qos.discovered_profile("reliable", "volatile")
    be = qos.discovered_profile("best_effort", "volatile")
    tl = qos.discovered_profile("reliable", "transient_local")
    assert qos.adapt_request_to_offers([rel])["reliability"] == "reliable"
    assert qos.adapt_request_to_offers([rel, be])["reliability"] == "best_effort"
    assert qos.adapt_request_to_offers([tl])["durability"] == "transient_local"
    assert qos.adapt_request_to_offers([tl, rel])["durability"] == "volatile"
    assert qos.adapt_request_to_offers([])["reliability"] == "reliable"


def test_adapt_offer_to_recorded_offers():
    tl = qos.discovered_profile("reliable", "transient_local")
    chosen = qos.adapt_offer_to_recorded_offers([tl, tl])
    assert chosen["durability"] == "transient_local"
    assert chosen["history"] == "keep_last" and chosen["depth"] == 10
    mixed = qos.adapt_offer_to_recorded_offers([tl, qos.discovered_profile("best_effort")])
    assert mixed == qos.publisher_profile(10)
