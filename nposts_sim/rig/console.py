"""RigConsole: the rig's controller console without ROS (rig_node is its thin ROS shell).

What a rig's operator console does between the command inputs and the simulated rig
(RigSession), in the order a command meets it:

1. **Admission** (`admit`), per publisher and before a message is even decoded: solver fault,
   hydraulic level and state, then the **control authority** - the first publisher (gid)
   whose command is accepted holds the posts until it is silent for `command_timeout_s`
   (wall clock) or `reset()`; every other publisher is rejected (`authority`). A change of
   holder is a **handover**, counted with its time and the two gids.
2. **Coalescing** (`select`): of a batch of messages taken together, only the holder's
   latest per sample slot is decoded (a flood costs a take and a compare per message);
   lockstep keeps every message (one sample per command).
3. **Setpoint** (`Setpoint`): a held target, a trajectory being played
   (rig.trajectory, as joint_trajectory_controller), or - realtime - a timeline of commands
   in simulation time: each command is placed at the simulation time of its arrival on the
   realtime clock (below) and the posts' target is interpolated linearly between consecutive
   commands, so a burst of samples after a stall replays the commands as they were sent, not
   as the latest one held.
4. **Envelope**: stroke clamp or reject (`envelope_policy`), then the `CommandShaper` (speed,
   acceleration; counted per limit).
5. **Watchdog** (realtime): no command from the holder for `command_timeout_s` (wall): hold,
   or `neutral` = a ramp to mid-stroke at `neutral_speed_mps` (default 20 mm/s); valve level:
   valves centred.
6. **Hydraulics** (servo-hydraulic scenes): after every sample and service the interlock state
   is read; a trip or a stop drops the command (setpoint and shaper follow the measured
   posts, valves centred) so a restart is bumpless.

**Realtime clock.** `R` is the simulation time the rig should have reached: it advances with
the wall clock but never more than `max_lead_s` ahead of the simulation; what it would have
run further ahead is dropped (`lost_time_s`, `overruns`). Samples are due while
`t + period <= R`. A machine too slow for realtime therefore runs the simulation slower than
the wall clock, evenly, and commands keep their spacing in simulation time up to `max_lead_s`;
`slow_s` measures for how long sim/wall has been below 1 (the node warns after 1 s).

Everything here is plain Python on a RigSession; `log(level, text)`, `notify()` (state
changed: publish diagnostics now) and `on_sample(sample)` (publish it) are the only callbacks
to the shell.
"""
from __future__ import annotations

import math
import time
from collections import deque
from typing import Callable, NamedTuple

import numpy as np

from .envelope import CommandShaper, Envelope
from .trajectory import Trajectory, sample_trajectory

MODES = ("realtime", "fast", "lockstep")
COMMAND_LEVELS = ("displacement", "valve")
REJECT_REASONS = ("non_finite", "wrong_length", "unknown_joint", "duplicate_joint", "bad_time",
                  "stale_stamp", "envelope", "authority", "faulted")
# hydraulic scenes only: input of the other command level, hydraulics off/stopping, tripped
HYDRAULIC_REJECT_REASONS = ("wrong_level", "hydraulics_off", "tripped")
ACCEPTING = ("running", "starting")  # hydraulics states in which commands are taken
SLOW_RTF = 0.98   # sim/wall below this over 1 s counts as slow: pacing jitter of one
                  # sample in a 1 s window at 205 samples/s is 0.5 %, so 2 % is a real deficit


class ConsoleConfig(NamedTuple):
    mode: str = "realtime"
    command_timeout_s: float = 0.5
    envelope_policy: str = "clamp"
    watchdog_action: str = "hold"
    neutral_speed_mps: float = 0.02
    max_command_age_s: float = 0.5
    command_level: str = "displacement"
    max_lead_s: float = 0.1

    def check(self, hydraulic: bool) -> None:
        """ValueError naming the bad setting."""
        choices = {"mode": MODES, "envelope_policy": ("clamp", "reject"),
                   "watchdog_action": ("hold", "neutral"), "command_level": COMMAND_LEVELS}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {allowed}, got {getattr(self, name)!r}")
        for name in ("command_timeout_s", "neutral_speed_mps", "max_lead_s"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)!r}")
        if self.command_level == "valve" and not hydraulic:
            raise ValueError("command_level valve needs a scene with servo-hydraulic posts; "
                             "this scene has ideal posts")


class Setpoint:
    """What the posts are asked to do: a held target, a trajectory, or a timeline of timed
    commands interpolated linearly (realtime)."""

    def __init__(self, n: int, period: float):
        self.period = period
        self.target = np.zeros(n)        # in force (reached) value
        self.target_t = 0.0              # its time
        self.points = deque()            # (t, z) still ahead, strictly increasing t
        self.trajectory = None           # Trajectory | None
        self.traj_start_q = np.zeros(n)
        self.traj_start_v = np.zeros(n)
        self.source = "none"
        self.coalesced = 0               # timeline points replaced by a later one of their slot

    def hold(self, z, source: str, t: float = 0.0) -> None:
        self.target = np.array(z, dtype=float)
        self.target_t = t
        self.points.clear()
        self.trajectory = None
        self.source = source

    def add(self, t: float, z, source: str, now: float) -> None:
        """A command to be reached at simulation time t (>= the previous one); `now` is the
        simulation time of the last sample (the interpolation starts there)."""
        z = np.array(z, dtype=float)
        if self.trajectory is not None:
            self.hold(self.at(now), self.source, now)
        if not self.points:
            self.target_t = max(self.target_t, now)
        last_t = self.points[-1][0] if self.points else self.target_t
        t = max(t, last_t)
        if self.points and math.floor(t / self.period) == math.floor(last_t / self.period):
            self.points.pop()            # latest command per sample slot wins
            self.coalesced += 1
        self.points.append((t, z))
        self.source = source

    def ramp(self, z_from, z_to, speed: float, now: float, source: str) -> None:
        """From z_from (now) to z_to, the largest move at `speed` (m/s)."""
        z_from = np.asarray(z_from, dtype=float)
        self.hold(z_from, source, now)
        dist = float(np.max(np.abs(np.asarray(z_to) - z_from))) if z_from.size else 0.0
        self.points.append((now + max(dist / speed, self.period), np.array(z_to, dtype=float)))

    def play(self, traj: Trajectory, q, v, source: str) -> None:
        self.points.clear()
        self.trajectory = traj
        self.traj_start_q, self.traj_start_v = np.array(q, dtype=float), np.array(v, dtype=float)
        self.source = source

    def at(self, t: float) -> np.ndarray:
        if self.trajectory is not None:
            q, _ = sample_trajectory(self.trajectory, t, self.traj_start_q, self.traj_start_v)
            if t >= self.trajectory.end_s:  # finished: hold the last point
                self.hold(q, self.source, t)
            return q
        while self.points and self.points[0][0] <= t:
            self.target_t, self.target = self.points.popleft()
        if not self.points:
            return self.target
        t1, z1 = self.points[0]
        w = (t - self.target_t) / (t1 - self.target_t)
        return self.target + w * (z1 - self.target)

    def bounds(self):
        """Timeline: (lo, hi) of the command reached last and those ahead, the envelope the
        posts must not leave (CommandShaper.step); None while a trajectory plays."""
        if self.trajectory is not None:
            return None
        if not self.points:
            return self.target, self.target
        zs = np.vstack([self.target] + [z for _, z in self.points])
        return zs.min(axis=0), zs.max(axis=0)

    def busy(self, t: float) -> bool:
        """A trajectory or a ramp still playing at t (the watchdog waits for it)."""
        return (self.trajectory is not None and t < self.trajectory.end_s) or bool(self.points)


class Authority:
    """The first publisher (gid) holds the posts until it is silent for `timeout_s`.

    Silence is judged by publication times (the DDS source stamps of the messages), not by
    when this process gets to them: a node that stalls with a backlog of the holder's and a
    flood's messages must not read its own delay as the holder's silence."""

    def __init__(self, timeout_s: float):
        self.timeout_s = timeout_s
        self.holder = b""
        self.last_s = -math.inf
        self.handovers = 0
        self.last_handover = "none"

    def may_command(self, gid: bytes, published_s: float) -> bool:
        return not self.holder or gid == self.holder or published_s - self.last_s > self.timeout_s

    def heard(self, gid: bytes, published_s: float) -> None:
        """The holder published at published_s (it is alive then)."""
        if gid == self.holder:
            self.last_s = max(self.last_s, published_s)

    def took(self, gid: bytes, now_s: float, sim_t: float) -> None:
        if self.holder and gid != self.holder:
            self.handovers += 1
            self.last_handover = (f"t={sim_t:.3f} s: {self.holder.hex()} -> {gid.hex()} "
                                  f"(silent {now_s - self.last_s:.2f} s)")
        if gid != self.holder:
            self.last_s = -math.inf
        self.holder, self.last_s = gid, max(self.last_s, now_s)

    def release(self) -> None:
        self.holder, self.last_s = b"", -math.inf


def _no_log(level: str, text: str) -> None:
    pass


class RigConsole:
    """console = RigConsole(session, ConsoleConfig(...)); console.advance() -> RigSample."""

    def __init__(self, session, config: ConsoleConfig = ConsoleConfig(),
                 log: Callable[[str, str], None] = _no_log, notify: Callable[[], None] = lambda: None,
                 clock: Callable[[], float] = time.monotonic, on_sample: Callable = lambda sample: None):
        self.session = s = session
        self.hydraulic = bool(session.hydraulic)
        config.check(self.hydraulic)
        self.cfg = config
        self.mode, self.level = config.mode, config.command_level
        self.log, self.notify, self.clock, self.on_sample = log, notify, clock, on_sample
        self.faults_caught = _solver_errors()
        self.post_names = list(s.post_names)
        self.arm_names = list(s.arm_names)
        self.n = n = len(self.post_names)
        self.envelope = env = Envelope(*s.envelope).per_post(n)    # (n,) limits per post
        self.stroke, self.speed, self.accel = env.stroke_m, env.speed_mps, env.accel_mps2
        self.period = s.sample_period
        self.shaper = CommandShaper(env, self.period, n)
        self.setpoint = Setpoint(n, self.period)
        self.authority = Authority(config.command_timeout_s)
        self.rejected = dict.fromkeys(REJECT_REASONS + (HYDRAULIC_REJECT_REASONS if self.hydraulic else ()), 0)
        self.valve_u = np.zeros(n)         # valve level: the held valve command
        self.estop_engaged = False         # last value on the e-stop topic
        self.trips = 0
        self.hyd = s.hydraulics_state() if self.hydraulic else None
        self.clamped = 0
        self.faults = 0
        self.fault = ""
        self.paused = False
        self.watchdog_tripped = False
        self.last_command_wall = None
        self.samples = 0
        self.accepted = 0                  # commands taken (after admission and the checks)
        self.last_sample = None
        self.coalesced = 0                 # messages superseded in their batch, never decoded
        self.max_batch = 0                 # most messages taken at once (a backlog beyond the
                                           # reader's history depth may have been dropped by DDS)
        # realtime clock (module doc)
        self.overruns = 0
        self.lost_time_s = 0.0
        self._R = s.t
        self._R_wall = self.clock()
        self._last_command = None           # realtime: (simulation time, wall time) of the last
        self._rtf_window = deque()          # (wall, sim) of recent ticks, >= 1 s span
        self._slow_since = None
        self._status = (self._R_wall, s.t, 0)  # (wall, sim time, samples) at the last status()

    # --- admission ------------------------------------------------------------------------
    def reject(self, reason: str, topic: str, detail: str) -> None:
        self.rejected[reason] = self.rejected.get(reason, 0) + 1
        self.log("reject", f"rejected command on {topic} ({reason}): {detail}")

    def admit(self, gid: bytes, topic: str, level: str = "displacement", count: int = 1,
              published_s: float | None = None) -> bool:
        """May `gid` command (its message published at published_s, default now)? Rejections
        (count messages) are counted by reason."""
        reason, detail = self._refusal(gid, level, self.clock() if published_s is None else published_s)
        if reason is None:
            return True
        self.rejected[reason] = self.rejected.get(reason, 0) + count
        self.log("reject", f"rejected command on {topic} ({reason}): {detail}")
        return False

    def _refusal(self, gid: bytes, level: str, published_s: float):
        if self.fault:
            return "faulted", "solver fault, call ~/reset"
        if self.hydraulic:
            if level != self.level:
                return "wrong_level", f"command_level is {self.level}, this input is for {level}"
            if self.hyd["state"] == "tripped":
                return "tripped", self.hyd_text() + ": call ~/clear_trip"
            if self.hyd["state"] not in ACCEPTING:
                return "hydraulics_off", self.hyd_text() + ": call ~/hydraulics true"
        if not self.authority.may_command(gid, published_s):
            return "authority", (f"posts held by publisher {gid_hex(self.authority.holder)}, "
                                 f"not {gid_hex(gid)}")
        return None, ""

    def select(self, batch, topic: str, level: str = "displacement") -> list:
        """Indices of a batch [(gid, wall_s), ...] (taken together, in arrival order) to decode:
        admitted publishers only; outside lockstep only the latest per publisher and sample
        slot of the realtime clock. Rejected and superseded messages are counted."""
        self.max_batch = max(self.max_batch, len(batch))
        keep = {}
        order = []
        by_gid = {}
        for i, (gid, _w) in enumerate(batch):
            by_gid.setdefault(gid, []).append(i)
        # the holder first: its messages in this batch prove it alive before anyone else's are
        # judged (a batch is whatever queued up while this process was busy)
        holder = self.authority.holder
        for gid in sorted(by_gid, key=lambda g: g != holder):
            idx = by_gid[gid]
            latest = max(batch[i][1] for i in idx)
            if not self.admit(gid, topic, level, count=len(idx), published_s=latest):
                continue
            self.authority.heard(gid, latest)
            if self.mode == "lockstep":
                order.extend(idx)
                continue
            for i in idx:
                key = (gid, math.floor(self.command_time(batch[i][1]) / self.period))
                if key in keep:
                    self.coalesced += 1
                keep[key] = i
        order.extend(keep.values())
        return sorted(order)

    def command_time(self, wall_s: float) -> float:
        """Simulation time at which a command published at wall_s (clock()) takes effect.
        Realtime: the previous command's time plus the wall-clock spacing, reduced while
        the commands run more than max_lead_s ahead of the simulation (they keep their
        spacing through stalls and are compressed evenly when the machine is too slow), or, for a first command or after a pause of
        more than max_lead_s, the realtime clock at wall_s; never before the simulation's
        time, at most 2 max_lead_s after it. Otherwise: the current simulation time."""
        t = self.session.t
        if self.mode != "realtime":
            return t
        lead = self.cfg.max_lead_s
        last = self._last_command
        if last is None or wall_s - last[1] > lead:
            tc = self._R + (wall_s - self._R_wall)
        else:
            # wall-clock spacing while the commands are at most max_lead_s ahead of the
            # simulation, then less and less up to 2 max_lead_s: a machine too slow for
            # realtime settles at a lead where the spacing is compressed by sim/wall, evenly
            rate = min(1.0, max(0.0, (2.0 * lead - (last[0] - t)) / lead))
            tc = last[0] + (wall_s - last[1]) * rate
        return min(max(tc, t), t + 2.0 * lead)

    def _accepted(self, gid: bytes) -> None:
        now = self.clock()
        self.authority.took(gid, now, self.session.t)
        self.accepted += 1
        self.last_command_wall = now
        if self.watchdog_tripped:
            self.watchdog_tripped = False
            self.log("info", "commands resumed")
        if self.mode == "lockstep" and not self.paused:
            self.advance()

    def _envelope(self, z: np.ndarray, topic: str):
        """z within the stroke, clamped or None (rejected) per envelope_policy."""
        if np.all(np.abs(z) <= self.stroke):
            return z
        if self.cfg.envelope_policy == "reject":
            j = int(np.argmax(np.abs(z) - self.stroke))
            self.reject("envelope", topic, f"|z| = {abs(z[j]):.4f} m beyond stroke {self.stroke[j]:g} m "
                                           f"(post {self.post_names[j]})")
            return None
        self.clamped += 1
        return np.clip(z, -self.stroke, self.stroke)

    def _set(self, z, topic: str, wall_s: float) -> None:
        if self.mode == "realtime":
            tc = self.command_time(wall_s)
            self.setpoint.add(tc, z, topic, self.session.t)
            self._last_command = (tc, wall_s)
        else:
            self.setpoint.hold(z, topic, self.session.t)

    # --- command inputs (decoded by the shell; gid and arrival wall time from the take) -----
    def command_posts(self, gid: bytes, topic: str, z, wall_s: float) -> None:
        """Every post's displacement (m), post order."""
        z = self._envelope(np.asarray(z, dtype=float), topic)
        if z is None:
            return
        self._set(z, topic, wall_s)
        self._accepted(gid)

    def command_setpoints(self, gid: bytes, topic: str, idx, pos, stamp_age_s: float, wall_s: float) -> None:
        """By-name setpoints: posts idx to pos (m); stamp_age_s = now - stamp (0: unstamped)."""
        if stamp_age_s > self.cfg.max_command_age_s:
            return self.reject("stale_stamp", topic, f"stamp {stamp_age_s:.3f} s old")
        pos = self._envelope(np.asarray(pos, dtype=float), topic)
        if pos is None:
            return
        z = (self.setpoint.points[-1][1] if self.setpoint.points else self.setpoint.at(self.session.t)).copy()
        z[idx] = pos
        self._set(z, topic, wall_s)
        self._accepted(gid)

    def command_trajectory(self, gid: bytes, topic: str, traj: Trajectory, stamped: bool) -> None:
        now = self.session.t
        if stamped and traj.end_s < now - self.cfg.max_command_age_s:
            return self.reject("stale_stamp", topic, f"trajectory ended at {traj.end_s:.3f} s, now {now:.3f} s")
        traj = self._trajectory_envelope(traj, topic)
        if traj is None:
            return
        self.setpoint.play(traj, self.shaper.z.copy(), self.shaper.v.copy(), topic)
        self._accepted(gid)

    def command_valve(self, gid: bytes, topic: str, u) -> None:
        u = np.asarray(u, dtype=float)
        if np.any(np.abs(u) > 1.0):
            if self.cfg.envelope_policy == "reject":
                return self.reject("envelope", topic, f"|u| = {np.max(np.abs(u)):.4f} beyond 1")
            self.clamped += 1
            u = np.clip(u, -1.0, 1.0)
        self.valve_u = u
        self.setpoint.source = topic
        self._accepted(gid)

    def _trajectory_envelope(self, traj: Trajectory, topic: str):
        q = np.vstack([self.shaper.z.copy(), traj.positions])
        seg_speed = np.abs(np.diff(q, axis=0)) / np.diff(np.concatenate([[0.0], traj.times]))[:, None] \
            if traj.times[0] > 0.0 else np.abs(np.diff(traj.positions, axis=0)) / np.diff(traj.times)[:, None]
        over = (np.any(np.abs(traj.positions) > self.stroke)
                or (seg_speed.size and np.any(seg_speed > self.speed))
                or (traj.velocities is not None and np.any(np.abs(traj.velocities) > self.speed))
                or (traj.accelerations is not None and np.any(np.abs(traj.accelerations) > self.accel)))
        if not over:
            return traj
        if self.cfg.envelope_policy == "reject":
            self.reject("envelope", topic, "trajectory leaves the post envelope (stroke, speed or accel)")
            return None
        self.clamped += 1  # positions clipped here; speed and accel are enforced by the shaper
        clip = (lambda a, lim: None if a is None else np.clip(a, -lim, lim))
        return traj._replace(positions=clip(traj.positions, self.stroke),
                             velocities=clip(traj.velocities, self.speed),
                             accelerations=clip(traj.accelerations, self.accel))

    def set_estop(self, engaged: bool, topic: str) -> None:
        """The e-stop topic's level (any publisher: no control authority); idempotent."""
        if engaged == self.estop_engaged:
            return
        self.estop_engaged = engaged
        if engaged:
            self.log("error", f"e-stop engaged on {topic}")
            self.estop(f"e-stop ({topic})")
        else:
            self.log("warn", f"e-stop released on {topic}: hydraulics stay off until ~/clear_trip "
                             f"and ~/hydraulics true")
            self.notify()

    # --- time loop ------------------------------------------------------------------------
    def advance(self):
        """One sample: setpoint -> shaper -> solver. The RigSample, or None when faulted."""
        if self.fault:
            return None
        s = self.session
        try:
            if self.level == "valve":
                sample = s.advance_valve(self.valve_u, 1)
            else:
                target = np.clip(self.setpoint.at(s.t + self.period), -self.stroke, self.stroke)
                # realtime: the posts stay within the commands of the timeline (Setpoint.bounds)
                bounds = self.setpoint.bounds() if self.mode == "realtime" else None
                sample = s.advance(self.shaper.step(target, bounds).copy(), 1)  # the shaper reuses its buffer
        except self.faults_caught as exc:
            self.fault = f"{type(exc).__name__}: {exc}"
            self.faults += 1
            self.log("error", f"solver fault at t={s.t:.4f} s, state publication stopped "
                              f"until ~/reset: {self.fault}")
            self.notify()
            return None
        self.samples += 1
        self.last_sample = sample
        self.on_sample(sample)
        if self.hydraulic:
            self.refresh_hydraulics(sample.hydraulics.displacement)
        return sample

    def due(self) -> int:
        """Realtime: advance the realtime clock to now; the number of samples due."""
        now = self.clock()
        if self.paused or self.fault:
            self._R, self._R_wall = self.session.t, now
            self._rtf_window.clear()
            self._slow_since = None
            return 0
        wall = now - self._R_wall
        R = self._R + wall
        lead = self.session.t + self.cfg.max_lead_s
        if R > lead:
            self.overruns += 1
            self.lost_time_s += R - lead
            R = lead
        self._R, self._R_wall = R, now
        self._track_rtf(now)
        return max(0, int(math.floor((R - self.session.t) / self.period + 1e-9)))

    def tick_realtime(self, take: Callable[[], None], budget_s: float) -> None:
        """One realtime tick: `take()` the queued commands (the holder's latest first: a
        stalled node must not trip on its own delay), the watchdog, then the samples due,
        each after a take; a catch-up burst stops after budget_s (wall) and what is left
        stays due for the next tick."""
        take()
        self.check_watchdog()
        stop = self.clock() + budget_s
        for _ in range(self.due()):
            take()
            if self.advance() is None or self.clock() > stop:
                break

    def tick_fast(self, take: Callable[[], None], budget_s: float, ok: Callable[[], bool] = lambda: True) -> None:
        """Fast mode: samples (each after a take) for budget_s of wall time, while ok()."""
        if self.paused or self.fault:
            time.sleep(0.002)
            return
        stop = self.clock() + budget_s
        while self.clock() < stop and ok():
            take()
            if self.advance() is None:
                break

    def _track_rtf(self, now: float) -> None:
        w = self._rtf_window
        w.append((now, self.session.t))
        while len(w) > 2 and now - w[1][0] >= 1.0:
            w.popleft()
        span = now - w[0][0]
        if span >= 1.0:
            rtf = (self.session.t - w[0][1]) / span
            if rtf < SLOW_RTF:
                self._slow_since = self._slow_since if self._slow_since is not None else w[0][0]
            else:
                self._slow_since = None
        self.rtf_1s = (self.session.t - w[0][1]) / span if span > 0 else float("nan")

    rtf_1s = float("nan")

    def slow_s(self) -> float:
        """For how long (wall s) sim/wall has been below SLOW_RTF over 1 s windows (0: not)."""
        return 0.0 if self._slow_since is None else self.clock() - self._slow_since

    def check_watchdog(self) -> None:
        if self.last_command_wall is None or self.watchdog_tripped or self.mode != "realtime":
            return
        if self.setpoint.trajectory is not None and self.setpoint.busy(self.session.t + self.period):
            return  # a trajectory still playing is a command in force
        timeout = self.cfg.command_timeout_s
        if self.clock() - self.last_command_wall <= timeout:
            return
        self.watchdog_tripped = True
        if self.level == "valve":  # a held valve opening would drive the posts to the end
            self.valve_u[:] = 0.0
            self.setpoint.source = "watchdog (valves centred)"
            self.log("warn", f"no command for {timeout} s: valves centred")
            return
        action = self.cfg.watchdog_action
        if action == "hold":
            self.setpoint.hold(self.shaper.z.copy(), "watchdog (hold)", self.session.t)
        else:
            self.setpoint.ramp(self.shaper.z.copy(), np.zeros(self.n), self.cfg.neutral_speed_mps,
                               self.session.t, "watchdog (neutral)")
        self.log("warn", f"no command for {timeout} s: posts {action}"
                 + (f" at {self.cfg.neutral_speed_mps} m/s" if action == "neutral" else ""))

    # --- hydraulics (hydraulic scenes only) ------------------------------------------------
    def refresh_hydraulics(self, displacement=None) -> None:
        """Read the interlock state after a sample or a service; act on a change. While the
        hydraulics are off or tripped the command follows the posts (bumpless restart)."""
        old, new = self.hyd, self.session.hydraulics_state()
        self.hyd = new
        if new["state"] != old["state"]:
            if new["state"] == "tripped":
                self.trips += 1
                self.log("error", f"hydraulics tripped at t={self.session.t:.4f} s: {new['reason']}"
                         + (f" ({new['post']})" if new.get("post") else "")
                         + "; posts settle under the vehicle, commands rejected until ~/clear_trip")
            else:
                self.log("info", f"hydraulics {old['state']} -> {new['state']}"
                         + (f" ({new['reason']})" if new.get("reason") else ""))
        if new["state"] in ("off", "tripped"):
            if displacement is None:
                displacement = self.session.sample().hydraulics.displacement
            self._follow_posts(displacement, f"hydraulics {new['state']}")
        if new["state"] != old["state"]:
            self.notify()

    def _follow_posts(self, displacement, source: str) -> None:
        """Drop the command: setpoint and shaper at the measured displacement, valves centred."""
        z = np.clip(np.asarray(displacement, dtype=float), -self.stroke, self.stroke)
        self.setpoint.hold(z, source, self.session.t)
        self.shaper.reset(z)
        self.valve_u[:] = 0.0

    def hyd_text(self) -> str:
        h = self.hyd
        return (f"hydraulics {h['state']}" + (f": {h['reason']}" if h.get("reason") else "")
                + (f" ({h['post']})" if h.get("post") else "")
                + (", e-stop engaged" if self.estop_engaged else ""))

    # --- services: (success, message) -----------------------------------------------------
    def reset(self):
        if self.hydraulic and self.estop_engaged:
            return False, "e-stop engaged on the e-stop topic: release it first"
        self.session.reset()
        self.shaper.reset()
        self.setpoint = Setpoint(self.n, self.period)
        self.authority.release()  # reset releases the posts (the handover count is kept)
        self.fault = ""
        self.watchdog_tripped = False
        self.last_command_wall = None
        self.last_sample = None
        self._R, self._R_wall = self.session.t, self.clock()
        self._rtf_window.clear()
        self._last_command = None
        self._status = (self._R_wall, self.session.t, self.samples)  # the rate figure restarts too
        message = f"settled state, t = {self.session.t:.6f} s; /clock restarted"
        if self.hydraulic:
            self.valve_u[:] = 0.0
            self.refresh_hydraulics()
            message += "; " + self.hyd_text()
        return True, message

    def pause(self, on: bool):
        self.paused = bool(on)
        self._R, self._R_wall = self.session.t, self.clock()
        self._last_command = None
        return True, "paused" if self.paused else "running"

    def step(self, n: int):
        """n samples while paused; the samples are returned for publishing."""
        if not self.paused:
            return False, "not paused: call ~/pause true first", []
        if n < 1:
            return False, f"step of {n} samples: need at least 1", []
        out = []
        for _ in range(n):
            sample = self.advance()
            if sample is None:
                return False, f"faulted: {self.fault}", out
            out.append(sample)
        return True, f"{n} samples, t = {self.session.t:.6f} s", out

    def estop(self, reason: str) -> None:
        if self.hyd["state"] != "tripped":  # first-out: an earlier trip keeps its reason
            self.session.estop(reason)
        self.refresh_hydraulics()

    def hydraulics(self, on: bool):
        state = self.hyd["state"]
        if self.fault:
            return False, f"faulted: {self.fault} (call ~/reset)"
        if on and self.estop_engaged:
            return False, "e-stop engaged on the e-stop topic: release it, then ~/clear_trip"
        if on and state == "tripped":
            return False, self.hyd_text() + ": call ~/clear_trip first"
        if on and state == "stopping":
            return False, "hydraulics stopping: start them again once off"
        ok, message = False, ""
        try:
            if on and state == "off":
                self._follow_posts(self.session.sample().hydraulics.displacement, "hydraulics starting")
                self.session.start()
            elif not on and state in ACCEPTING:
                self.session.stop()
            ok = True
        except ValueError as exc:  # the session's refusal, e.g. a trip raced the call
            message = f"{exc}; "
        self.refresh_hydraulics()
        return ok, message + self.hyd_text()

    def clear_trip(self):
        if self.estop_engaged:
            return False, "e-stop engaged on the e-stop topic: release it first"
        if self.hyd["state"] != "tripped":
            return False, f"not tripped ({self.hyd_text()})"
        try:  # refused by the session while a post is still beyond its displacement limit
            self.session.clear_trip()
        except ValueError as exc:
            return False, str(exc)
        self.refresh_hydraulics()
        return True, f"trip cleared, {self.hyd_text()}; start with ~/hydraulics true"

    # --- status -----------------------------------------------------------------------------
    def status(self) -> tuple[str, str, dict]:
        """(level: ok | warn | error | stale, message, values) of the simulation, for the
        diagnostics; rtf is over the time since the previous call (or reset)."""
        now, t = self.clock(), self.session.t
        rtf = (t - self._status[1]) / max(now - self._status[0], 1e-9)
        advanced = self.samples - self._status[2]
        self._status = (now, t, self.samples)
        slow = self.slow_s() if self.mode == "realtime" else 0.0
        if self.fault:
            level, message = "error", f"solver fault: {self.fault} (call ~/reset)"
        elif self.watchdog_tripped:
            level, message = "warn", f"watchdog: no command for {self.cfg.command_timeout_s} s, " \
                                     f"posts {self.cfg.watchdog_action}"
        elif self.paused:
            level, message = "ok", "paused"
        elif advanced == 0:
            level, message = "stale", "no sample in the last period" + \
                (" (lockstep: waiting for commands)" if self.mode == "lockstep" else "")
        elif slow > 1.0:
            level, message = "warn", (f"slower than the wall clock: sim/wall {self.rtf_1s:.2f} for {slow:.1f} s; "
                                      "commands are read in simulation time, so the drive keeps its shape but "
                                      "runs slower: use a faster scene (rig_fast, rig_bolted), fewer samples/s, "
                                      "or mode fast")
        else:
            level, message = "ok", f"running ({self.mode})"
        d = dict(self.session.diagnostics())
        values = {"mode": self.mode, "rtf": rtf, "rtf_1s": self.rtf_1s, "slow_s": slow, "sim_time_s": t,
                  "dt_s": d.get("dt_s", float("nan")), "energy_ratio": d.get("energy_ratio", float("nan")),
                  "max_penetration_m": d.get("max_penetration_m", float("nan"))}
        values.update(self.counters())
        return level, message, values

    def hydraulics_values(self) -> dict:
        h = self.hyd
        return {"state": h["state"], "reason": h.get("reason") or "none", "post": h.get("post") or "none",
                "supply_pressure_pa": float(h["supply_pressure_pa"]), "command_level": self.level,
                "estop_topic": "engaged" if self.estop_engaged else "released", "trips": self.trips}

    def limiting(self) -> dict:
        sl = self.shaper.samples_limited
        return {"speed_limited_samples": sl["speed"], "accel_limited_samples": sl["accel"],
                "limited_samples": sl["any"]}

    def counters(self) -> dict:
        values = {"samples": self.samples, "paused": self.paused, "accepted": self.accepted,
                  "command_source": self.setpoint.source, "command_holder": gid_hex(self.authority.holder),
                  "handovers": self.authority.handovers, "last_handover": self.authority.last_handover,
                  "watchdog": "tripped" if self.watchdog_tripped else "ok",
                  "rejected_total": sum(self.rejected.values()), "clamped": self.clamped,
                  "coalesced": self.coalesced + self.setpoint.coalesced,
                  "faults": self.faults, "fault": self.fault or "none", "overruns": self.overruns,
                  "lost_time_s": self.lost_time_s, "max_batch": self.max_batch}
        values.update(self.limiting())
        values.update({f"rejected_{k}": v for k, v in self.rejected.items()})
        return values


def gid_hex(gid: bytes) -> str:
    return gid.hex() if gid else "none"


def _solver_errors() -> tuple:
    """SolverInstability and the project's error base class: the faults a sample may raise."""
    from nposts_sim.core import SolverInstability
    from nposts_sim.errors import NpostsError
    return tuple(dict.fromkeys((SolverInstability, NpostsError)))
