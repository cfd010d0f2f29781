import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st
from trajectory_msgs.msg import JointTrajectory

from msg_adapters import AdapterError
from msg_adapters.joint_trajectory import msg_from_trajectory, sample_trajectory, trajectory_from_msg

POSTS = [f"post_{s}{i}" for s in "LR" for i in range(1, 7)]
pos = st.floats(-0.15, 0.15, allow_nan=False)


@st.composite
def trajectories(draw, with_vel=False, with_acc=False):
    k = draw(st.integers(1, 5))
    steps = draw(st.lists(st.floats(0.01, 2.0), min_size=k, max_size=k))
    times = np.cumsum(steps)
    P = np.array(draw(st.lists(st.lists(pos, min_size=12, max_size=12), min_size=k, max_size=k)))
    V = np.array(draw(st.lists(st.lists(pos, min_size=12, max_size=12), min_size=k, max_size=k))) if with_vel else None
    A = np.array(draw(st.lists(st.lists(pos, min_size=12, max_size=12), min_size=k, max_size=k))) if with_acc else None
    return times, P, V, A


@settings(max_examples=50)
@given(trajectories(), st.permutations(range(12)), st.floats(0.0, 100.0))
def test_joint_order_in_the_message_does_not_matter(tr, perm, now):
    times, P, V, A = tr
    msg = msg_from_trajectory([POSTS[i] for i in perm], times, P[:, perm])
    traj = trajectory_from_msg(msg, POSTS, now)
    assert np.array_equal(traj.positions, P) and traj.start_s == now and traj.velocities is None


@settings(max_examples=50)
@given(trajectories(), trajectories(with_vel=True), trajectories(with_vel=True, with_acc=True))
def test_every_point_is_reached_at_its_time_for_each_interpolation(a, b, c):
    q0 = np.full(12, 0.01)
    for times, P, V, A in (a, b, c):
        traj = trajectory_from_msg(msg_from_trajectory(POSTS, times, P, V, A), POSTS, 0.0)
        for k, t in enumerate(traj.times):  # the message's times (whole nanoseconds)
            q, v = sample_trajectory(traj, float(t), q0)
            assert np.allclose(q, P[k], atol=1e-9)
            if V is not None and k < len(times) - 1:
                assert np.allclose(v, V[k], atol=1e-7)


@given(trajectories(), st.floats(0.0, 10.0))
def test_after_the_last_point_the_last_point_holds(tr, extra):
    times, P, _, _ = tr
    traj = trajectory_from_msg(msg_from_trajectory(POSTS, times, P), POSTS, 5.0)
    q, v = sample_trajectory(traj, traj.end_s + extra, np.zeros(12))
    assert np.array_equal(q, P[-1]) and not v.any()


@given(trajectories(), st.floats(0.001, 5.0))
def test_before_the_start_time_the_current_state_holds(tr, early):
    times, P, _, _ = tr
    traj = trajectory_from_msg(msg_from_trajectory(POSTS, times, P, start_s=10.0), POSTS, 0.0)
    assert traj.start_s == 10.0  # header.stamp, not "now"
    q, _ = sample_trajectory(traj, 10.0 - early, np.full(12, 0.02))
    assert np.array_equal(q, np.full(12, 0.02))


@given(trajectories(), st.floats(0.0, 1.0))
def test_positions_only_interpolate_linearly_between_points(tr, frac):
    times, P, _, _ = tr
    assume(len(times) >= 2)
    traj = trajectory_from_msg(msg_from_trajectory(POSTS, times, P), POSTS, 0.0)
    t0, t1 = traj.times[:2]
    frac = min(frac, 1.0 - 1e-9)  # t1 itself starts the next segment
    q, v = sample_trajectory(traj, t0 + frac * (t1 - t0), np.zeros(12))
    assert np.allclose(q, P[0] + frac * (P[1] - P[0]), atol=1e-12)
    assert np.allclose(v, (P[1] - P[0]) / (t1 - t0))


def test_the_first_segment_starts_from_the_current_posts():
    traj = trajectory_from_msg(msg_from_trajectory(POSTS, [1.0], np.full((1, 12), 0.1)), POSTS, 0.0)
    q, _ = sample_trajectory(traj, 0.5, np.zeros(12))
    assert np.allclose(q, 0.05)


def test_cubic_segment_matches_the_hermite_closed_form():
    # q(0)=0, v(0)=0, q(1)=1, v(1)=0  ->  q(s) = 3 s^2 - 2 s^3
    traj = trajectory_from_msg(msg_from_trajectory(POSTS, [0.5, 1.5], np.array([[0.0] * 12, [1.0] * 12]),
                                                   np.zeros((2, 12))), POSTS, 0.0)
    for s in (0.1, 0.37, 0.8):
        q, v = sample_trajectory(traj, 0.5 + s, np.zeros(12))
        assert np.allclose(q, 3 * s**2 - 2 * s**3) and np.allclose(v, 6 * s - 6 * s**2)


def test_quintic_segment_matches_the_minimum_jerk_closed_form():
    # rest to rest with zero accelerations: q(s) = 10 s^3 - 15 s^4 + 6 s^5
    z = np.zeros((2, 12))
    traj = trajectory_from_msg(msg_from_trajectory(POSTS, [1.0, 2.0], np.array([[0.0] * 12, [1.0] * 12]), z, z),
                               POSTS, 0.0)
    for s in (0.2, 0.5, 0.9):
        q, _ = sample_trajectory(traj, 1.0 + s, np.zeros(12))
        assert np.allclose(q, 10 * s**3 - 15 * s**4 + 6 * s**5)


def _msg(**kw):
    m = msg_from_trajectory(POSTS, [0.5, 1.0], np.zeros((2, 12)))
    for k, v in kw.items():
        setattr(m, k, v)
    return m


@pytest.mark.parametrize("make, reason", [
    (lambda: _msg(joint_names=POSTS[:11]), "wrong_length"),
    (lambda: _msg(joint_names=POSTS[:11] + ["post_X9"]), "unknown_joint"),
    (lambda: _msg(joint_names=POSTS[:11] + ["post_L1"]), "duplicate_joint"),
    (lambda: _msg(points=[]), "wrong_length"),
    (lambda: msg_from_trajectory(POSTS, [1.0, 1.0], np.zeros((2, 12))), "bad_time"),
    (lambda: msg_from_trajectory(POSTS, [1.0, 0.5], np.zeros((2, 12))), "bad_time"),
    (lambda: msg_from_trajectory(POSTS, [1.0], np.full((1, 12), math.nan)), "non_finite"),
    (lambda: msg_from_trajectory(POSTS, [1.0], np.zeros((1, 12)), None, np.zeros((1, 12))), "wrong_length"),
])
def test_malformed_trajectories_are_rejected_with_a_reason(make, reason):
    with pytest.raises(AdapterError) as e:
        trajectory_from_msg(make(), POSTS, 0.0)
    assert e.value.reason == reason


@given(st.integers(0, 1), st.integers(0, 11), st.integers(0, 20).filter(lambda n: n != 12))
def test_points_with_the_wrong_number_of_values_are_rejected(k, _j, n):
    m = msg_from_trajectory(POSTS, [0.5, 1.0], np.zeros((2, 12)))
    m.points[k].positions = [0.0] * n
    with pytest.raises(AdapterError) as e:
        trajectory_from_msg(m, POSTS, 0.0)
    assert e.value.reason == "wrong_length"


def test_an_empty_message_is_rejected():
    with pytest.raises(AdapterError):
        trajectory_from_msg(JointTrajectory(), POSTS, 0.0)
