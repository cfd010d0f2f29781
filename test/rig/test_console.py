"""RigConsole (rig/console.py) without ROS: admission and authority, coalescing, the realtime
command timeline under stalls and overload, the watchdog's neutral ramp, the counters.

The session is a stand-in with the RigSession interface the console uses (ideal posts that
follow the shaped command exactly), so these tests exercise the console's logic alone; the
node over DDS with the real session is tested in test/nodes/."""
import math

import numpy as np
import pytest

from nposts_sim.rig.console import ConsoleConfig, RigConsole, Setpoint
from nposts_sim.rig.envelope import Envelope

RATE = 205.0
T = 1.0 / RATE
A, G = b"A" * 16, b"B" * 16


class Clock:
    def __init__(self):
        self.now = 1000.0

    def __call__(self):
        return self.now


class Sample:
    def __init__(self, t, z):
        self.t, self.post_z = t, z


class FakeSession:
    post_names = [f"post_{s}{i}" for s in "LR" for i in range(1, 7)]
    arm_names = [f"road_arm_{s}{i}" for s in "LR" for i in range(1, 7)]
    hydraulic = False

    def __init__(self):
        self.envelope = Envelope(0.15, 1.0, 30.0)
        self.sample_period = T
        self.t = 0.0
        self.zs = []

    def advance(self, z, n=1):
        self.t += T
        self.zs.append(np.array(z))
        return Sample(self.t, np.array(z))

    def reset(self):
        self.t = 0.0

    def hydraulics_state(self):
        return {"state": "running", "reason": "", "post": "", "supply_pressure_pa": 0.0}


def console(**cfg):
    clock = Clock()
    c = RigConsole(FakeSession(), ConsoleConfig(**cfg), clock=clock)
    return c, clock


def z_of(v):
    return np.full(12, v)


# --- authority and admission ----------------------------------------------------------------
def test_first_publisher_holds_until_silent_then_handover_is_counted():
    c, clock = console(mode="fast", command_timeout_s=0.5)
    assert c.select([(A, clock.now)], "t") == [0]
    c.command_posts(A, "t", z_of(0.01), clock.now)
    clock.now += 0.4
    assert c.select([(G, clock.now)] * 3, "t") == []
    assert c.rejected["authority"] == 3
    assert c.counters()["handovers"] == 0
    clock.now += 0.6                       # A silent for 1.0 s > 0.5 s
    assert c.select([(G, clock.now)], "t") == [0]
    c.command_posts(G, "t", z_of(0.02), clock.now)
    v = c.counters()
    assert v["handovers"] == 1 and v["command_holder"] == G.hex() and A.hex() in v["last_handover"]


def test_a_stalled_node_does_not_read_its_own_delay_as_the_holders_silence():
    # the node stalls 1.5 s (timeout 0.5 s) while the holder keeps publishing at 25 Hz and a
    # flood at 1 kHz; the backlog arrives as one batch, the flood's messages first. Silence is
    # judged by publication times: the holder was never silent for 0.5 s, so no handover
    c, clock = console(mode="realtime", command_timeout_s=0.5)
    t0 = clock.now
    assert c.select([(A, t0)], "t") == [0]
    c.command_posts(A, "t", z_of(0.01), t0)
    clock.now = t0 + 1.5
    batch = [(G, t0 + 0.001 * j) for j in range(1, 1500)]
    batch += [(A, t0 + 0.04 * j) for j in range(1, 38)]
    keep = c.select(batch, "t")
    assert keep and all(batch[i][0] == A for i in keep)
    assert c.rejected["authority"] == 1499 and c.counters()["handovers"] == 0
    # and once the holder is really silent for longer than the timeout, the posts pass on
    clock.now += 1.0
    assert c.select([(G, clock.now)], "t") == [0]


def test_flood_from_a_non_holder_never_reaches_the_posts_and_costs_no_decoding():
    c, clock = console(mode="realtime")
    c.command_posts(A, "t", z_of(0.01), clock.now)
    for k in range(200):                   # 200 ticks, each with a batch of 50 flood messages
        clock.now += T                     # and the holder's command every 8th tick (25 Hz)
        batch = [(G, clock.now - j * 1e-4) for j in range(50)]
        if k % 8 == 0:
            batch.insert(25, (A, clock.now))
        keep = c.select(batch, "t")
        assert all(batch[i][0] == A for i in keep)
        for i in keep:
            c.command_posts(A, "t", z_of(0.01), batch[i][1])
        for _ in range(c.due()):
            c.advance()
    assert c.rejected["authority"] == 200 * 50
    assert c.authority.holder == A
    np.testing.assert_allclose(c.session.zs[-1], 0.01)


def test_holder_flood_is_coalesced_to_one_command_per_sample():
    c, clock = console(mode="realtime")
    c.due()
    batch = [(A, clock.now + j * 1e-4) for j in range(100)]   # 10 kHz for 10 ms = 2 samples
    keep = c.select(batch, "t")
    slots = {math.floor(c.command_time(batch[i][1]) / T) for i in keep}
    assert len(keep) == len(slots) <= 3
    assert keep[-1] == 99                  # the latest of the batch is among them
    assert c.coalesced == 100 - len(keep)


def test_lockstep_keeps_every_message_and_advances_once_per_command():
    c, clock = console(mode="lockstep")
    keep = c.select([(A, clock.now)] * 5, "t")
    assert keep == [0, 1, 2, 3, 4]
    for i in keep:
        c.command_posts(A, "t", z_of(0.001 * i), clock.now)
    assert c.samples == 5


def test_envelope_reject_and_clamp_are_counted():
    c, clock = console(mode="fast", envelope_policy="reject")
    c.command_posts(A, "t", z_of(0.2), clock.now)
    assert c.rejected["envelope"] == 1 and c.setpoint.source == "none"
    c, clock = console(mode="fast")
    c.command_posts(A, "t", z_of(0.2), clock.now)
    assert c.clamped == 1
    np.testing.assert_allclose(c.setpoint.at(c.session.t + T), 0.15)


# --- realtime: commands in simulation time ----------------------------------------------------
def _run_realtime(stall_every, stall_s, load, duration_s=4.0, amp=0.02, freq=1.0):
    """A client sends amp*sin(2 pi f t_wall) every sample period of wall time; the node's
    ticks come every period, except every `stall_every`-th which comes `stall_s` late; each
    sample costs load*period of wall time (load > 1: slower than realtime)."""
    c, clock = console(mode="realtime", max_lead_s=0.1)
    t0 = clock.now
    sent = []                              # commands not yet taken: (wall, z)
    next_cmd = t0
    tick = 0
    while clock.now - t0 < duration_s:
        tick += 1
        clock.now += T + (stall_s if stall_every and tick % stall_every == 0 else 0.0)
        while next_cmd <= clock.now:
            sent.append((next_cmd, z_of(amp * math.sin(2 * math.pi * freq * (next_cmd - t0)))))
            next_cmd += T
        n = c.due()
        for _ in range(n):
            batch, sent = sent, []
            for i in c.select([(A, w) for w, _ in batch], "t"):
                c.command_posts(A, "t", batch[i][1], batch[i][0])
            c.advance()
            clock.now += load * T
            while next_cmd <= clock.now:
                sent.append((next_cmd, z_of(amp * math.sin(2 * math.pi * freq * (next_cmd - t0)))))
                next_cmd += T
    return c, np.array([z[0] for z in c.session.zs])


def test_stalls_with_realtime_on_average_keep_the_drive_shape():
    # a 60 ms stall every 12 ticks (the node catches up in bursts; sim/wall stays about 1)
    c, z = _run_realtime(stall_every=12, stall_s=0.06, load=0.2)
    v = np.diff(z) / T
    a = np.diff(v) / T
    peak_v, peak_a = 2 * math.pi * 0.02, (2 * math.pi) ** 2 * 0.02   # 0.126 m/s, 0.79 m/s^2
    assert c.overruns == 0
    # held-then-jump commands (the old behaviour) give 1.0 m/s and 30 m/s^2 with motionless
    # samples; interpolated in simulation time the drive is the sine: bounds with 10 % for the
    # linear interpolation's corners at 205 Hz sampling of a 1 Hz wave
    assert np.max(np.abs(v)) < 1.1 * peak_v
    motionless = np.mean(np.abs(v[5:]) < 1e-6)
    assert motionless < 0.01
    # the acceleration of a piecewise-linear interpolation is impulsive only at the
    # corners, where it is the change of slope between two commands: (2 pi f)^2 A T * ...
    assert np.percentile(np.abs(a), 99) < 3.0


def test_overload_slows_the_simulation_evenly_and_is_measured():
    c, z = _run_realtime(stall_every=0, stall_s=0.0, load=1.4, duration_s=5.0)
    v = np.diff(z) / T
    assert c.overruns > 0 and c.lost_time_s > 0.0
    assert c.rtf_1s == pytest.approx(1 / 1.4, rel=0.05)
    assert c.slow_s() > 1.0
    # once the clock has run out of lead (about 0.35 s of wall time at this load; the tick
    # in which that happens places its commands unevenly, up to 2x) the drive runs 1.4x
    # faster in simulation time, evenly: no stop-and-go (10 %: corners of the linear
    # interpolation and the rate estimated over one tick)
    peak = 2 * math.pi * 0.02
    assert np.max(np.abs(v)) < 2.0 * 1.4 * peak
    assert np.max(np.abs(v[int(RATE):])) < 1.1 * 1.4 * peak
    assert np.mean(np.abs(v[50:]) < 1e-6) < 0.01


def test_setpoint_timeline_interpolates_and_coalesces_per_slot():
    sp = Setpoint(12, T)
    sp.add(10 * T, z_of(1.0), "t", now=0.0)
    np.testing.assert_allclose(sp.at(5 * T), 0.5)
    sp.add(10.3 * T, z_of(2.0), "t", now=5 * T)    # same sample slot: replaces the point
    assert sp.coalesced == 1 and len(sp.points) == 1
    np.testing.assert_allclose(sp.at(11 * T), 2.0)


# --- watchdog -----------------------------------------------------------------------------------
def test_watchdog_neutral_ramps_at_the_configured_speed():
    c, clock = console(mode="realtime", watchdog_action="neutral", neutral_speed_mps=0.02)
    c.command_posts(A, "t", z_of(0.1), clock.now)
    for _ in range(int(1.0 * RATE)):        # 1 s: the shaper reaches 0.1 m
        clock.now += T
        for _ in range(c.due()):
            c.advance()
    clock.now += 0.6
    c.check_watchdog()
    assert c.watchdog_tripped and c.setpoint.source == "watchdog (neutral)"
    z = []
    for _ in range(int(6.0 * RATE)):
        clock.now += T
        for _ in range(c.due()):
            z.append(c.advance().post_z[0])
    v = np.diff(z) / T
    assert np.max(np.abs(v)) == pytest.approx(0.02, rel=0.02)  # the shaper passes 20 mm/s unchanged
    assert z[-1] == pytest.approx(0.0, abs=1e-12)
    assert z[int(2.0 * RATE)] == pytest.approx(0.1 - 0.04, abs=0.003)


def test_watchdog_hold_and_resume():
    c, clock = console(mode="realtime")
    c.command_posts(A, "t", z_of(0.01), clock.now)
    clock.now += 0.6
    c.check_watchdog()
    assert c.watchdog_tripped and c.setpoint.source == "watchdog (hold)"
    c.command_posts(A, "t", z_of(0.02), clock.now)
    assert not c.watchdog_tripped


# --- counters -----------------------------------------------------------------------------------
def test_speed_and_accel_limiting_are_counted_separately():
    c, clock = console(mode="fast")
    c.command_posts(A, "t", z_of(0.1), clock.now)   # a step: accel-limited first, then speed
    for _ in range(100):
        c.advance()
    lim = c.limiting()
    # 1 m/s needs 1/30 s = 6.8 samples of 30 m/s^2; 0.1 m is reached in about 0.13 s
    assert 5 <= lim["accel_limited_samples"] <= 30
    assert lim["speed_limited_samples"] >= 1
    assert lim["limited_samples"] >= lim["accel_limited_samples"]
    c2, clock2 = console(mode="fast")
    c2.command_posts(A, "t", z_of(0.0001), clock2.now)  # 0.1 mm: reached without touching a limit?
    for _ in range(10):
        c2.advance()
    assert c2.limiting()["speed_limited_samples"] == 0


def test_step_needs_pause_and_runs_n_samples():
    c, _ = console(mode="fast")
    assert not c.step(3)[0]
    c.pause(True)
    ok, msg, samples = c.step(7)
    assert ok and len(samples) == 7 and c.session.t == pytest.approx(7 * T)


def test_ticks_take_the_commands_also_while_paused():
    # outside lockstep the node's command readers are not in the executor's wait set (a flood
    # would wake it per message): the ticks are the only takers, also while paused, so a
    # command sent while paused is admitted before ~/step runs (and the queue cannot fill up)
    for mode in ("fast", "realtime"):
        c, _ = console(mode=mode)
        c.pause(True)
        takes = []
        (c.tick_fast if mode == "fast" else c.tick_realtime)(lambda: takes.append(1), 0.01)
        assert takes and c.session.t == 0.0, mode


def test_bad_config_is_one_clear_error():
    with pytest.raises(ValueError, match="watchdog_action"):
        console(watchdog_action="drop")
    with pytest.raises(ValueError, match="valve"):
        console(command_level="valve")


def _holder_with_a_stall(c, clock, stall_at_s, stall_s=0.4, amp=0.005, freq=0.5, rate=25.0, duration_s=3.0,
                         catch_up_s=0.002):
    """A holder commanding amp*sin(2 pi f k/rate) at `rate` Hz (wall clock) that stalls for
    stall_s at stall_at_s and then sends the commands it missed one every catch_up_s, as a
    client thread catching up does on a loaded machine; the node ticks every sample period."""
    t0 = clock.now
    sends = []                             # (wall time sent, z)
    missed = 0
    for k in range(int(duration_s * rate)):
        due = k / rate
        if stall_at_s <= due < stall_at_s + stall_s:
            missed += 1
            w = stall_at_s + stall_s + missed * catch_up_s
        else:
            missed = 0
            w = due
        sends.append((t0 + w, z_of(amp * math.sin(2 * math.pi * freq * due))))
    sends.sort(key=lambda s: s[0])
    while clock.now - t0 < duration_s:
        clock.now += T
        batch = [s for s in sends if s[0] <= clock.now]
        sends = sends[len(batch):]
        for i in c.select([(A, w) for w, _ in batch], "t"):
            c.command_posts(A, "t", batch[i][1], batch[i][0])
        for _ in range(c.due()):
            c.advance()
    return np.array([z[0] for z in c.session.zs])


@pytest.mark.parametrize("stall_at_s", np.arange(0.1, 2.1, 0.1))
def test_realtime_posts_never_leave_the_envelope_of_the_commands_after_a_burst(stall_at_s):
    # a stalled holder's catch-up burst lands in a few samples of simulation time: the target
    # moves fast, then stops; the shaper's feed-forward used to carry the posts past it (7.0
    # mm on a 5 mm sine, 2 mm past the command). The timeline's points bound the shaper
    # (braking distance to the envelope of the commands in play), so the posts stay within
    # the commands given; 1e-12 m is the shaper's landing tolerance (rounding)
    c, clock = console(mode="realtime", max_lead_s=0.1)
    z = _holder_with_a_stall(c, clock, stall_at_s)
    assert np.max(np.abs(z)) <= 0.005 + 1e-12
    assert c.shaper.samples_limited["accel"] >= 0


# --- the command lease (rig/lease.py) -----------------------------------------------------------
def test_lease_is_refused_while_someone_holds_the_posts_then_granted_renewed_and_lapses():
    c, clock = console(mode="realtime", command_timeout_s=0.5, lease_s=2.0)
    c.command_posts(A, "t", z_of(0.01), clock.now)          # A holds on the shared topic
    ok, why = c.acquire()
    assert not ok and A.hex() in why
    clock.now += 0.6                                         # A silent beyond the timeout
    ok, token = c.acquire()
    assert ok and token == "lease_1" and c.authority.holder == b""
    assert not c.acquire()[0]                               # one lease at a time
    assert c.select([(G, clock.now)], "lease") == [0]       # its topic's first publisher holds
    c.command_posts(G, "lease", z_of(0.02), clock.now)
    clock.now += 1.9
    c.command_posts(G, "lease", z_of(0.02), clock.now)       # renews: lasts 2 s from here
    clock.now += 1.9
    assert c.lease_token() == "lease_1"
    clock.now += 0.2                                         # 2.1 s without a command: lapsed
    assert c.lease_token() == "" and c.authority.holder == b""
    v = c.counters()
    assert v["lease"] == "none" and v["leases"] == 1 and "lapsed" in v["last_lease_end"]


def test_lease_release_and_reset_end_it():
    c, clock = console(mode="fast", lease_s=2.0)
    assert c.release() == (False, "no lease")
    assert c.acquire()[0]
    ok, msg = c.release()
    assert ok and "released" in msg and c.lease_token() == ""
    assert c.acquire() == (True, "lease_2")
    c.reset()
    assert c.lease_token() == "" and "reset" in c.counters()["last_lease_end"]
    with pytest.raises(ValueError, match="lease_s"):
        ConsoleConfig(lease_s=0.0).check(False)
