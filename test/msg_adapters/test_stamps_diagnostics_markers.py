import numpy as np
import pytest
from hypothesis import given, strategies as st

from msg_adapters.diagnostics import ERROR, OK, STALE, WARN, diagnostic_array, status_msg, status_values
from msg_adapters.markers import body_kind, marker_array
from msg_adapters.stamps import clock_msg, duration_msg, duration_s, time_msg, time_s


@given(st.floats(0.0, 4e9, allow_nan=False))
def test_time_round_trips_to_the_nanosecond(t):
    msg = time_msg(t)
    assert 0 <= msg.nanosec < 1_000_000_000
    assert abs(time_s(msg) - t) <= 0.5e-9 + 1e-16 * t * 10


@given(st.floats(-1e6, 1e6, allow_nan=False))
def test_negative_durations_keep_nanoseconds_in_range(d):
    msg = duration_msg(d)
    assert 0 <= msg.nanosec < 1_000_000_000 and abs(duration_s(msg) - d) < 1e-6


def test_negative_or_nan_times_are_refused():
    for bad in (-1e-3, float("nan"), float("inf")):
        with pytest.raises(ValueError):
            time_msg(bad)


def test_clock_message_carries_the_time():
    assert time_s(clock_msg(1.25).clock) == 1.25


def test_status_keeps_level_and_values_as_strings():
    for level in (OK, WARN, ERROR, STALE):
        s = status_msg("rig", "hw", level, "m", {"rtf": 0.5, "n": 3, "src": "x"})
        assert s.level == level and status_values(s) == {"rtf": "0.5", "n": "3", "src": "x"}
    arr = diagnostic_array(2.0, [status_msg("rig", "hw", 2, "m", {})])
    assert arr.status[0].level == ERROR and time_s(arr.header.stamp) == 2.0


@given(st.lists(st.sampled_from(["hull", "road_arm_L1", "wheel_R6", "pan_L3", "post_R2", "thing"]),
                unique=True, min_size=1))
def test_one_marker_per_body_with_stable_ids_and_unit_quaternions(names):
    poses = {n: (np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.0, np.sin(0.3), np.cos(0.3)])) for n in names}
    arr = marker_array(poses, 1.5, "world")
    assert [m.id for m in arr.markers] == list(range(len(names)))
    assert [m.text for m in arr.markers] == sorted(names)
    for m in arr.markers:
        q = m.pose.orientation
        assert abs(q.x**2 + q.y**2 + q.z**2 + q.w**2 - 1.0) < 1e-12
        assert m.header.frame_id == "world" and (m.pose.position.x, m.pose.position.z) == (1.0, 3.0)


def test_body_kinds_follow_names():
    assert [body_kind(n) for n in ("hull", "road_arm_L1", "wheel_L1", "pan_R2", "x")] == \
        ["hull", "arm", "wheel", "pan", "other"]
