"""Envelope check and CommandShaper."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from nposts_sim.errors import EnvelopeError, InputError
from nposts_sim.rig.envelope import CommandShaper, Envelope
from nposts_sim.rig.excitations import harmonic_run, matrix_runs, post_motion, sample_times
from nposts_sim.rig.layout import rig_layout

ENV = Envelope.from_config()
NAMES = rig_layout().post_order
E1 = ENV.post(0)     # the reference rig: every post alike
DT = 1.0 / 205.0
# rounding: a = (v_new - v_old)/dt with v ~ 1 m/s, dt ~ 5e-3 s -> ~1e-13 m/s^2 absolute
A_TOL = 1e-9
V_TOL = 1e-12   # v is a clip of sums of O(1) m/s values -> last-bit rounding


def test_envelope_from_config():
    # config/rig.yaml: one envelope for all 12 posts, held per post
    for got, want in zip(ENV, (0.150, 1.0, 30.0)):
        assert got.shape == (12,) and np.all(got == want)
    assert ENV.uniform and ENV.post(3) == Envelope(0.150, 1.0, 30.0)
    assert ENV.describe() == "stroke 0.15 m, speed 1 m/s, accel 30 m/s^2"


@pytest.mark.parametrize("spec", matrix_runs(), ids=lambda r: r.name)
def test_every_matrix_run_inside_envelope(spec):
    for rate in (205.0, 2000.0):   # lab rate and a fine grid (catches peaks between samples)
        t = sample_times(spec, rate)
        rep = ENV.check(*post_motion(spec, t), t=t)
        assert rep.ok, rep.summary()


@pytest.mark.parametrize("spec", matrix_runs()[::5] + matrix_runs()[-2:], ids=lambda r: r.name)
def test_matrix_command_passes_shaper_unchanged(spec):
    t = sample_times(spec, 205.0)
    z, _, _ = post_motion(spec, t)
    sh = CommandShaper(ENV, DT)
    zs, _, _ = sh.shape(z)
    assert np.array_equal(zs, z) and sh.limited_count.sum() == 0 and sh.clamped_count.sum() == 0


def test_check_flags_oversized_command():
    spec = harmonic_run("shake", 0.200, 2.0)      # 200 mm at 2 Hz: 2.5 m/s, 31.6 m/s^2
    t = sample_times(spec, 205.0)
    rep = ENV.check(*post_motion(spec, t), t=t, names=NAMES)
    assert not rep.ok
    got = {(v.post, v.quantity) for v in rep.violations}
    assert got == {(p, q) for p in ("L1", "L2", "L3", "L4", "L5", "L6", "R1", "R2", "R3", "R4", "R5", "R6")
                   for q in ("stroke", "speed", "accel")}
    v = next(v for v in rep.violations if v.post == "L1" and v.quantity == "stroke")
    assert 3.0 <= v.worst_t <= 12.0 and v.first_t < v.worst_t
    assert v.excess == pytest.approx(0.05, abs=2e-4)   # 0.200 - 0.150; sample misses the crest by <0.2 mm
    with pytest.raises(EnvelopeError, match=r"post L1: stroke .* exceeds the limit 0.15 m"):
        rep.raise_if_violated()


def test_check_flags_only_the_offending_post_and_quantity():
    z = np.zeros((10, 12)); zd = np.zeros((10, 12)); zdd = np.zeros((10, 12))
    zd[4, 8] = -1.3
    rep = ENV.check(z, zd, zdd, sample_period=0.01, names=NAMES)
    assert [(v.post, v.quantity, v.first_index) for v in rep.violations] == [("R3", "speed", 4)]
    assert rep.violations[0].excess == pytest.approx(0.3) and rep.violations[0].worst_t == pytest.approx(0.04)
    with pytest.raises(InputError, match="shape"):
        ENV.check(z[:, :11], zd, zdd)


def _assert_within_limits(sh, v_prev):
    assert np.all(np.abs(sh.z) <= E1.stroke_m)
    assert np.all(np.abs(sh.v) <= E1.speed_mps * (1 + V_TOL))
    assert np.all(np.abs(sh.v - v_prev) <= E1.accel_mps2 * sh.dt * (1 + A_TOL))
    assert np.all(np.abs(sh.a) <= E1.accel_mps2 * (1 + A_TOL))


segments = st.lists(st.tuples(st.floats(-0.3, 0.3), st.integers(1, 40)), min_size=1, max_size=25)


@settings(max_examples=150, deadline=None)
@given(segs=segments, noise=st.lists(st.floats(-0.3, 0.3), min_size=0, max_size=60),
       dt=st.sampled_from([1 / 205.0, 1 / 1000.0, 0.02]), final=st.floats(-0.15, 0.15))
def test_shaper_never_exceeds_limits_and_reaches_target(segs, noise, dt, final):
    sh = CommandShaper(ENV, dt)
    rng = np.random.default_rng(len(segs))
    stream = [np.full(12, v) + rng.normal(0, 0.01, 12) for v, n in segs for _ in range(n)]
    stream += [np.full(12, v) for v in noise]                # sample-to-sample jumps
    for tgt in stream:
        v_prev = sh.v.copy()
        sh.step(tgt)
        _assert_within_limits(sh, v_prev)
    # a fixed reachable target: reached exactly, then held at rest. Worst case: stop from
    # 1 m/s (1/30 s), travel 0.3 m (< 0.4 s incl. accel/decel), come back: < 1 s.
    tgt = np.full(12, final)
    n = int(np.ceil(1.0 / dt)) + 5
    for _ in range(n):
        v_prev = sh.v.copy()
        sh.step(tgt)
        _assert_within_limits(sh, v_prev)
    assert np.all(sh.z == tgt) and np.all(np.abs(sh.v) <= 1e-12)


@settings(max_examples=100, deadline=None)
@given(start=st.floats(-0.15, 0.15), target=st.floats(-0.15, 0.15), dt=st.sampled_from([1 / 205.0, 1 / 1000.0]))
def test_shaper_from_rest_reaches_target_without_overshoot(start, target, dt):
    sh = CommandShaper(ENV, dt, z0=np.full(12, start))
    tgt = np.full(12, target)
    sign = np.sign(target - start)
    n_steps = 0
    while not np.all(sh.z == tgt):
        v_prev = sh.v.copy()
        sh.step(tgt)
        _assert_within_limits(sh, v_prev)
        assert np.all(sign * (tgt - sh.z) >= -1e-12)        # never past the target (rounding only)
        n_steps += 1
        # time-optimal bang-bang time 2 sqrt(d/a) (+ cruise at 1 m/s) plus discretisation steps
        assert n_steps * dt <= 2 * np.sqrt(abs(target - start) / E1.accel_mps2) + abs(target - start) + 10 * dt
    sh.step(tgt)
    assert np.all(sh.z == tgt) and np.all(sh.v == 0.0)


def test_shaper_counts_limited_and_clamped_samples():
    sh = CommandShaper(ENV, DT)
    tgt = np.zeros(12); tgt[0] = 0.5; tgt[1] = 0.01
    for _ in range(100):
        sh.step(tgt)
    assert sh.z[0] == E1.stroke_m and sh.clamped_count[0] == 100 and sh.limited_count[0] == 100
    assert 0 < sh.limited_count[1] < 20 and sh.z[1] == 0.01 and sh.clamped_count[1] == 0
    assert sh.limited_count[2] == 0 and sh.steps == 100
    sh.reset()
    assert np.all(sh.z == 0) and sh.limited_count.sum() == 0
    with pytest.raises(InputError):
        CommandShaper(ENV, 0.0)
