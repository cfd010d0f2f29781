import math

import numpy as np
import pytest
from hypothesis import given, strategies as st
from std_msgs.msg import Float64MultiArray

from msg_adapters import AdapterError
from msg_adapters.diagnostics import ERROR, OK, WARN
from msg_adapters.hydraulics import (QUANTITIES, QUANTITY_UNITS, estop_requested, hydraulic_states_from_msg,
                                     hydraulic_states_msg, hydraulics_level, msg_from_valve_u,
                                     valve_u_from_msg)

POSTS = [f"post_{s}{i}" for s in "LR" for i in range(1, 7)]
finite = st.floats(-1e8, 1e8, allow_nan=False)
rows = st.lists(st.lists(finite, min_size=12, max_size=12), min_size=9, max_size=9)


@given(st.lists(st.floats(-5.0, 5.0, allow_nan=False), min_size=12, max_size=12))
def test_twelve_finite_valve_commands_round_trip_exactly(values):
    u = valve_u_from_msg(msg_from_valve_u(values))
    assert u.shape == (12,) and np.array_equal(u, np.array(values))


@given(st.lists(st.floats(-1.0, 1.0), max_size=30).filter(lambda v: len(v) != 12))
def test_valve_commands_of_any_other_length_are_wrong_length(values):
    with pytest.raises(AdapterError) as e:
        valve_u_from_msg(Float64MultiArray(data=values))
    assert e.value.reason == "wrong_length"


@given(st.lists(st.floats(-1.0, 1.0), min_size=12, max_size=12), st.integers(0, 11),
       st.sampled_from([math.nan, math.inf, -math.inf]))
def test_non_finite_valve_commands_are_rejected(values, i, bad):
    values[i] = bad
    with pytest.raises(AdapterError) as e:
        valve_u_from_msg(Float64MultiArray(data=values))
    assert e.value.reason == "non_finite"


@given(rows, st.floats(0.0, 1e6, allow_nan=False))
def test_feedback_array_round_trips_every_quantity_and_the_time(values, t):
    hyd = {q: np.array(values[k]) for k, q in enumerate(QUANTITIES)}
    msg = hydraulic_states_msg(t, POSTS, hyd)
    t2, names, got = hydraulic_states_from_msg(msg)
    assert t2 == t and names == POSTS and list(got) == list(QUANTITIES)
    for q in QUANTITIES:
        assert np.array_equal(got[q], hyd[q])


@given(rows)
def test_the_layout_alone_tells_a_reader_what_each_value_is(values):
    """What a rosbags script does without this package: offset, reshape, split the labels."""
    hyd = {q: np.array(values[k]) for k, q in enumerate(QUANTITIES)}
    msg = hydraulic_states_msg(1.5, POSTS, hyd)
    d = msg.layout.dim
    assert (d[0].size, d[0].stride, d[1].size, d[1].stride, msg.layout.data_offset) == (9, 108, 12, 12, 1)
    table = np.array(msg.data[msg.layout.data_offset:]).reshape(d[0].size, d[1].size)
    q, p = d[0].label.split(",").index("pressure_b"), d[1].label.split(",").index("post_R2")
    assert table[q, p] == hyd["pressure_b"][POSTS.index("post_R2")]
    assert msg.data[0] == 1.5


def test_a_hydsample_like_object_is_read_by_attribute():
    from collections import namedtuple
    H = namedtuple("H", QUANTITIES)
    h = H(*[np.full(12, float(k)) for k in range(len(QUANTITIES))])
    _, _, got = hydraulic_states_from_msg(hydraulic_states_msg(0.0, POSTS, h))
    assert all(np.all(got[q] == k) for k, q in enumerate(QUANTITIES))
    assert set(QUANTITY_UNITS) == set(QUANTITIES)


@pytest.mark.parametrize("mutate", [
    lambda m: m.layout.dim.pop(),
    lambda m: setattr(m.layout, "data_offset", 0),
    lambda m: m.data.pop(),
    lambda m: setattr(m.layout.dim[0], "label", "a,b"),
    lambda m: setattr(m.layout.dim[0], "stride", 100),
])
def test_inconsistent_layouts_are_refused(mutate):
    msg = hydraulic_states_msg(0.0, POSTS, {q: np.zeros(12) for q in QUANTITIES})
    msg.data = list(msg.data)
    mutate(msg)
    with pytest.raises(AdapterError) as e:
        hydraulic_states_from_msg(msg)
    assert e.value.reason == "wrong_length"


@pytest.mark.parametrize("state, level, words", [
    ({"state": "running", "reason": "", "post": ""}, OK, ["running"]),
    ({"state": "off", "reason": "stopped by ~/hydraulics", "post": ""}, WARN, ["off", "stopped"]),
    ({"state": "starting", "reason": "", "post": ""}, WARN, ["starting"]),
    ({"state": "stopping", "reason": "", "post": ""}, WARN, ["stopping"]),
    ({"state": "tripped", "reason": "displacement limit", "post": "post_L1"}, ERROR,
     ["tripped", "displacement limit", "post_L1"]),
    ({"state": "melting", "reason": "", "post": ""}, ERROR, ["melting"]),
])
def test_interlock_states_map_to_diagnostic_levels(state, level, words):
    lv, text = hydraulics_level(state)
    assert lv == level and all(w in text for w in words)


def test_estop_topic_true_means_stop():
    from std_msgs.msg import Bool
    assert estop_requested(Bool(data=True)) is True and estop_requested(Bool(data=False)) is False
