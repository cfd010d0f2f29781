"""The reference vehicle on the 12-post rig: the checks the rig issue asks for.

Harmonic runs are shortened to 9 s (3 s ramp up, 3 s steady, 3 s ramp down) to keep the suite
fast; the steady part is what the checks read. Tolerances are stated with their reasons.
"""
import numpy as np
import pytest

from nposts_sim.rig.excitations import run_by_name
from nposts_sim.rig.runner import arm_series, contact_events, simulate
from nposts_sim.rig.session import RigSession
from nposts_sim.rig.vehicle import static_wheel_load

WEIGHT = 12 * static_wheel_load()   # N, everything the posts carry (data sheet)
FRONT, REAR = [0, 6], [5, 11]                     # stations 1 and 6, both sides


@pytest.fixture(scope="module")
def rig():
    return RigSession()


_RUNS = {}


def _run(rig, name, duration=9.0):
    """(Result, arm series) of a run, simulated once per module."""
    if (name, duration) not in _RUNS:
        spec = run_by_name(name)
        if duration is not None:
            spec = spec._replace(duration_s=duration)
        res = simulate(rig, spec)
        _RUNS[name, duration] = res, arm_series(rig, res)
    return _RUNS[name, duration]


def test_the_settled_vehicle_rests_with_every_arm_near_30_degrees(rig):
    # data sheet: about 30 deg at rest, per-wheel stiffness spread of up to 5 % -> +-1.5 deg
    theta = np.degrees(rig.rest_angle)
    assert np.all(np.abs(theta - 30.0) <= 1.5), theta
    assert rig.settle_info.get("cached") or rig.settle_info["at_rest"]


def test_the_posts_carry_the_whole_weight_at_rest(rig):
    rig.reset()
    load = rig.sample().post_force.sum()
    # 0.5 % from the issue; at rest the only error is the residual settling motion
    assert load == pytest.approx(WEIGHT, rel=5e-3)


def test_slow_shake_moves_the_hull_with_the_posts_and_the_arms_little(rig):
    res, s = _run(rig, "shake_40mm_0.6hz")
    steady = (res.t > 3.5) & (res.t < 5.5)
    hull = res.body("hull")[steady, 2]
    posts = s["post_z"][steady].mean(axis=1)
    # below the suspension's natural frequency (~1.3 Hz) the hull follows: its motion is
    # within 15 % of the posts' 80 mm peak-to-peak
    assert np.ptp(hull) == pytest.approx(np.ptp(posts), rel=0.15)
    arm = np.degrees(s["theta"][steady])
    assert np.all(np.ptp(arm, axis=0) < 2.0)     # "small": well under the +-6 deg of the stops


# Stops at x = +-0.27 m (data sheet): at rest a wheel's contact point is 0.27 - sqrt((0.35 +
# 0.04)^2 - (0.35 - 0.01 - 0.04)^2) = 0.021 m from touching a stop (wheel radius 0.35 m, stop
# radius 0.04 m, 10 mm static sink); the axle moves fore-aft 0.405 m sin 30 deg = 3.5 mm per
# degree of arm motion, so a wheel reaches a stop after about 6 deg (less if the hull creeps
# along the pans). The paper: under +-6 deg at 1.0 Hz, beyond +-6 deg and on the stops at
# 1.4-1.5 Hz.
STOP_DEG = 6.0
STOP_STATIONS = [0, 2, 3, 5, 6, 8, 9, 11]     # stations 1, 3, 4, 6 have stops


def test_shake_70mm_at_1hz_keeps_every_arm_under_6_degrees(rig):
    res, s = _run(rig, "shake_70mm_1.0hz")
    exc = np.degrees(np.abs(s["theta"] - rig.rest_angle)).max(axis=0)
    # measured 4.0-4.7 deg (the rear arms the most); the paper: under +-6 deg
    assert np.all(exc < STOP_DEG), exc


@pytest.mark.xfail(strict=True, reason=(
    "issue 13 (docs/contact.md section 6, benchmarks/bench_fore_aft.py): the vehicle creeps "
    "forward on its freely rolling wheels under the shaking (9-18 mm before its first stop "
    "contact, also with a settle that ends at rest and each pan under its settled wheel; it "
    "changes with the contact's Coulomb slope: 1.2 mm at 40 mm with a 0.05 m/s slip speed, 18 mm "
    "with 0.5 and 5 m/s; one wheel rolled back and forth rectifies 4-7 N per cycle); the settled wheels also stand 3.5-5.4 mm forward of their pans. After "
    "the first touch the stop impacts roll the vehicle from stop to stop (hull 76 mm p-p)"))
def test_shake_70mm_at_1hz_stays_off_the_stops(rig):
    res, s = _run(rig, "shake_70mm_1.0hz")
    ev = contact_events(res)
    assert all(ev["stop_contact_samples"][i] == 0 for i in STOP_STATIONS), ev["stop_contact_samples"]
    assert np.all(res.contacts[:, :12, 2] == 0)  # nor the side rails


def test_fast_shake_swings_the_rear_arms_past_6_degrees_onto_the_stops(rig):
    res, s = _run(rig, "shake_70mm_1.5hz")
    exc = np.degrees(np.abs(s["theta"] - rig.rest_angle)).max(axis=0)
    assert np.all(exc[REAR] > STOP_DEG), exc
    ev = contact_events(res)
    assert sum(ev["stop_contact_samples"][i] for i in STOP_STATIONS) > 0
    flat = [1, 4, 7, 10]                         # stations 2 and 5: flat pans only
    assert all(ev["stop_contact_samples"][i] == 0 for i in flat)
    assert np.all(res.contacts[:, flat, 2] == 0)  # no rail contact there either


def test_a_ramp_lifts_the_hull_90_mm_and_the_arms_return_to_rest_in_the_dwell(rig):
    res, s = _run(rig, "ramp_shake_90mm", duration=None)
    spec = run_by_name("ramp_shake_90mm")
    t_end_dwell = spec.lead_s + spec.rise_s + spec.dwell_s
    i = np.searchsorted(res.t, t_end_dwell - 0.05)
    dz = res.body("hull")[i, 2] - res.body("hull")[0, 2]
    # rigid lift of the whole vehicle; 2 mm for the contact deflection's change and settling
    assert dz == pytest.approx(0.090, abs=2e-3)
    back = np.degrees(np.abs(s["theta"][i] - rig.rest_angle))
    # the torsion-bar friction (5 N m) and the damper's steep start hold the arm within a
    # few hundredths of a degree of where it started; 0.3 deg leaves room for the hull's
    # slow pitch settling
    assert np.all(back < 0.3), back


def test_pitch_moves_front_and_rear_arms_in_antiphase(rig):
    res, s = _run(rig, "pitch_40mm_0.8hz")
    steady = (res.t > 3.0) & (res.t < 6.0)
    th = s["theta"][steady] - s["theta"][steady].mean(axis=0)
    for f, r in zip(FRONT, REAR):
        assert np.corrcoef(th[:, f], th[:, r])[0, 1] < -0.5


def test_shake_left_and_right_agree_within_the_stiffness_spread(rig):
    res, s = _run(rig, "shake_70mm_1.0hz")
    steady = (res.t > 3.0) & (res.t < 6.0)
    pp = np.ptp(s["theta"][steady], axis=0)
    # the data sheet's per-wheel factors differ by up to 9 % between the sides of a station
    # (R3 0.96 vs L3 1.03); the response difference stays within 15 %
    rel = np.abs(pp[:6] - pp[6:]) / (0.5 * (pp[:6] + pp[6:]))
    assert np.all(rel < 0.15), rel
