"""rig_node through real DDS between processes (figures printed and saved, never asserted).

  1. realtime, default scene: publish interval of vehicle/road_arm_states as seen by a client
     (p50 / p99 / max against the nominal 1/205 s), missed samples (gaps in the header stamps)
     and the node's own `overruns` counter from /diagnostics, while the client commands a
     gentle harmonic on rig/post_commands at 205 Hz;
  2. command-to-effect latency (realtime): a step command, counted in sim-time samples from
     the last post state the client had seen when it published, and in wall-clock ms;
  3. fast mode: RTF through ROS (/clock stamps over wall time) against the offline RTF of the
     same scene and input (shaper + RigSession.advance in a loop, as RigConsole.advance does,
     without publishing);
  4. floods and node cost (fast mode, one node process, windows in turn): node CPU per sample
     with the holder commanding at 205 Hz (quiet), with a second process flooding
     rig/post_commands at 10 kHz (non-holder flood), and with the holder itself flooding at
     10 kHz; a flood's cost is its extra node CPU per sample as % of the quiet node's (in fast
     mode the node's time budget is all of its core, so this is the share of the solver's time
     the flood takes). Against the bare loop: node CPU per sample (quiet) over
     `RigSession.advance` CPU per sample measured in this process in the same run.

The node runs in a subprocess (`python -m nposts_sim.nodes.rig_node`) in its own ROS domain,
localhost only, as test/nodes/rig_dds.py does; the client is rclpy in this process.

    NUMBA_CACHE_DIR=.cache/numba .venv/bin/python benchmarks/bench_node.py [--duration 60]
"""
import argparse
import json
import math
import os
import statistics
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from _util import save

from nposts_sim import launch  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
from nposts_sim.rig.layout import rig_layout  # noqa: E402

RATE_HZ = rig_layout().sample_rate_hz   # the rig layout (config/rig.yaml)
PERIOD = 1.0 / RATE_HZ
PERIOD_NS = 1e9 / RATE_HZ
# own domain, away from the tests' 1..101 (test/nodes/rig_dds.py), so both can run at once
DOMAIN_ID = 150 + os.getpid() % 80
AMP_M, FREQ_HZ = 0.010, 1.5                      # gentle harmonic: 10 mm, 1.5 Hz
PHASES = np.arange(12) * (math.pi / 6.0)         # one phase per post: heave + roll + pitch
STEP_M = 0.005                                   # latency step: all posts +5 mm


def harmonic(t: float) -> np.ndarray:
    return AMP_M * np.sin(2.0 * math.pi * FREQ_HZ * t + PHASES)


def isolate_environment() -> dict:
    os.environ["ROS_DOMAIN_ID"] = str(DOMAIN_ID)
    os.environ["ROS_LOCALHOST_ONLY"] = "1"
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.setdefault("NUMBA_CACHE_DIR", str(REPO / ".cache" / "numba"))
    return dict(os.environ)


def pct(a, q):
    return float(np.percentile(np.asarray(a, dtype=float), q)) if len(a) else float("nan")


def cpu_s(pid: int) -> float:
    """user + system CPU seconds of a process (Linux /proc)."""
    try:
        f = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return float("nan")


class NodeProcess(launch.NodeProcess):
    """rig_node in the benchmark's own domain."""

    def __init__(self, params: dict, log_path: Path):
        super().__init__("nposts_sim.nodes.rig_node", params, log_path, isolate_environment())


class Record:
    """Arrivals of one topic: (callback monotonic ns, header/clock stamp ns, DDS source ns,
    DDS received ns, optional payload), appended by the client's spin thread."""

    def __init__(self, stamp_of, payload_of=None):
        self.lock = threading.Lock()
        self.rows = []
        self.stamp_of, self.payload_of = stamp_of, payload_of

    def __call__(self, msg, info):  # two required args: rclpy hands the message info
        now = time.monotonic_ns()
        st = self.stamp_of(msg)
        row = (now, st.sec * 1_000_000_000 + st.nanosec, info.get("source_timestamp", 0),
               info.get("received_timestamp", 0),
               self.payload_of(msg) if self.payload_of else None)
        with self.lock:
            self.rows.append(row)

    def snapshot(self, start=0):
        with self.lock:
            return list(self.rows[start:])

    def __len__(self):
        with self.lock:
            return len(self.rows)

    def last(self):
        with self.lock:
            return self.rows[-1] if self.rows else None

    def wait(self, n=1, timeout=120.0) -> bool:
        end = time.monotonic() + timeout
        while len(self) < n and time.monotonic() < end:
            time.sleep(0.01)
        return len(self) >= n


class Client:
    def __init__(self, name="bench_node_client"):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        isolate_environment()
        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        while self.context.ok():
            try:
                self.executor.spin_once(timeout_sec=0.05)
            except Exception:
                if self.context.ok():
                    raise

    def subscribe(self, msg_type, topic, record, depth=1000):
        from rclpy.qos import QoSProfile, ReliabilityPolicy
        qos = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
        return self.node.create_subscription(msg_type, topic, record, qos)

    def close(self):
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)
        self._thread.join(timeout=2.0)


class Commander:
    """Publishes a Float64MultiArray on rig/post_commands at 205 Hz (absolute-time pacing) from
    its own thread: `source()` -> (12,) gives the value; publish_now() sends one at once."""

    def __init__(self, client):
        from std_msgs.msg import Float64MultiArray
        self.msg_type = Float64MultiArray
        self.pub = client.node.create_publisher(Float64MultiArray, "rig/post_commands", 10)
        self.lock = threading.Lock()
        self.source = lambda: np.zeros(12)
        self.sent = 0
        self.late = 0  # ticks the thread woke > 1 period late (client-side pacing, for context)
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)

    def wait_matched(self, timeout=60.0) -> bool:
        end = time.monotonic() + timeout
        while self.pub.get_subscription_count() == 0 and time.monotonic() < end:
            time.sleep(0.01)
        return self.pub.get_subscription_count() > 0

    def publish_now(self, z) -> int:
        msg = self.msg_type()
        msg.data = [float(x) for x in z]
        with self.lock:
            t, t_real = time.monotonic_ns(), time.time_ns()
            self.pub.publish(msg)
            self.sent += 1
        return t, t_real

    def start(self):
        self._thread.start()

    def _run(self):
        t0 = time.monotonic()
        k = 0
        while not self._stop.is_set():
            k += 1
            wake = t0 + k * PERIOD
            dt = wake - time.monotonic()
            if dt > 0:
                time.sleep(dt)
            elif -dt > PERIOD:
                self.late += 1
            self.publish_now(self.source())

    def stop(self):
        self._stop.set()
        self._thread.join(timeout=2.0)


def diag_values(msg) -> dict:
    for s in msg.status:
        if s.name.endswith("simulation"):
            return {kv.key: kv.value for kv in s.values}
    return {}


class DiagRecord:
    def __init__(self):
        self.lock = threading.Lock()
        self.rows = []  # (monotonic s, values dict)

    def __call__(self, msg):
        v = diag_values(msg)
        if v:
            with self.lock:
                self.rows.append((time.monotonic(), v))

    def between(self, t0, t1):
        with self.lock:
            return [v for t, v in self.rows if t0 <= t <= t1]

    def last(self):
        with self.lock:
            return self.rows[-1][1] if self.rows else {}


def interval_stats(times_ns) -> dict:
    d = np.diff(np.asarray(times_ns, dtype=np.int64)) / 1e6
    if d.size == 0:
        return {}
    nom = PERIOD * 1e3
    return {"n": int(d.size), "p1_ms": pct(d, 1), "p50_ms": pct(d, 50), "p99_ms": pct(d, 99),
            "max_ms": float(d.max()), "min_ms": float(d.min()),
            "p99_abs_dev_ms": pct(np.abs(d - nom), 99),
            "over_nominal_plus_1ms": int(np.sum(d > nom + 1.0))}


def stamp_gaps(stamps_ns) -> dict:
    s = np.asarray(stamps_ns, dtype=np.float64)
    k = np.rint(s / PERIOD_NS).astype(np.int64)
    dk = np.diff(k)
    step_err_ns = np.abs(np.diff(s) - PERIOD_NS) if s.size > 1 else np.zeros(0)
    return {"received": int(s.size), "expected": int(k[-1] - k[0] + 1) if s.size else 0,
            "missed": int(np.sum(dk[dk > 1] - 1)), "gaps": int(np.sum(dk > 1)),
            "duplicate_or_backwards": int(np.sum(dk <= 0)),
            "max_step_error_ns": float(step_err_ns[dk == 1].max()) if np.any(dk == 1) else float("nan"),
            "max_offgrid_ns": float(np.max(np.abs(s - k * PERIOD_NS))) if s.size else float("nan")}


# --- 1 + 2: realtime --------------------------------------------------------------------------
def realtime(duration: float, n_steps: int, logdir: Path) -> dict:
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import JointState
    node = NodeProcess({"scene": "rig_default", "mode": "realtime"}, logdir / "rig_node_realtime.log")
    client = Client()
    try:
        arms = Record(lambda m: m.header.stamp)
        posts = Record(lambda m: m.header.stamp, lambda m: np.array(m.position))
        diag = DiagRecord()
        client.subscribe(JointState, "vehicle/road_arm_states", arms)
        client.subscribe(JointState, "rig/post_states", posts)
        client.node.create_subscription(DiagnosticArray, "/diagnostics", diag, 10)
        t_launch = time.monotonic()
        if not arms.wait(1, timeout=180.0):
            raise RuntimeError("rig_node (realtime) published nothing:\n" + node.tail())
        startup_s = time.monotonic() - t_launch
        cmd = Commander(client)
        cmd.wait_matched()
        t_cmd0 = time.monotonic()
        cmd.source = lambda: harmonic(time.monotonic() - t_cmd0)
        cmd.start()
        time.sleep(3.0)                                   # warm-up: commands flowing, caches hot
        # --- 1. interval and missed samples over `duration`
        i0 = len(arms)
        w0, c0, late0, sent0 = time.monotonic(), cpu_s(node.proc.pid), cmd.late, cmd.sent
        while time.monotonic() - w0 < duration:
            time.sleep(0.2)
            if node.proc.poll() is not None:
                raise RuntimeError("rig_node exited:\n" + node.tail())
        w1, c1 = time.monotonic(), cpu_s(node.proc.pid)
        rows = arms.snapshot(i0)
        time.sleep(1.2)                                   # one more diagnostics message
        diags = diag.between(w0 - 1.0, w1 + 1.2)
        overruns = [int(v.get("overruns", "0")) for v in diags]
        rtfs = [float(v["rtf"]) for v in diag.between(w0 + 1.0, w1) if "rtf" in v]
        r1 = {"duration_s": w1 - w0, "startup_s": startup_s,
              "interval_callback": interval_stats([r[0] for r in rows]),
              "interval_dds_received": interval_stats([r[3] for r in rows]) if rows and rows[0][3] else {},
              "interval_dds_source": interval_stats([r[2] for r in rows]) if rows and rows[0][2] else {},
              "stamps": stamp_gaps([r[1] for r in rows]),
              "node_overruns_in_window": (max(overruns) - min(overruns)) if overruns else None,
              "node_overruns_total": int(diag.last().get("overruns", "-1")),
              "node_rtf_median": statistics.median(rtfs) if rtfs else float("nan"),
              "node_cpu_fraction": (c1 - c0) / (w1 - w0),
              "commands_sent": cmd.sent - sent0, "commander_late_ticks": cmd.late - late0,
              "node_rejected_total": diag.last().get("rejected_total"),
              "load_avg_after": os.getloadavg()}
        # --- 2. command-to-effect latency: hold 0, then steps 0 -> +5 mm -> 0 ...
        cmd.source = lambda: np.zeros(12)
        time.sleep(1.0)
        rng = np.random.default_rng(0)
        level = 0.0
        lat = []
        for _ in range(n_steps):
            time.sleep(0.25 + rng.uniform(0.0, PERIOD))   # random phase against the node's ticks
            z_before = posts.last()[4]
            level = STEP_M if level == 0.0 else 0.0
            # publish once now (and keep publishing it from the thread); then find the first
            # post state that left the previous level
            target = np.full(12, level)
            n_before = len(posts)
            seen_stamp = posts.last()[1]
            t_pub, t_pub_real = cmd.publish_now(target)
            cmd.source = (lambda v: (lambda: v))(target)
            hit = None
            end = time.monotonic() + 2.0
            while hit is None and time.monotonic() < end:
                for r in posts.snapshot(n_before):
                    if np.max(np.abs(r[4] - z_before)) > 1e-6:
                        hit = r
                        break
                time.sleep(0.0005)
            if hit is None:
                lat.append({"samples": None, "wall_ms": None})
                continue
            lat.append({"samples": int(round((hit[1] - seen_stamp) / PERIOD_NS)),
                        "wall_ms": (hit[0] - t_pub) / 1e6,
                        "dds_wall_ms": (hit[3] - t_pub_real) / 1e6 if hit[3] else None})
        cmd.stop()
        ok = [x for x in lat if x["samples"] is not None]
        s = [x["samples"] for x in ok]
        w = [x["wall_ms"] for x in ok]
        wd = [x["dds_wall_ms"] for x in ok if x["dds_wall_ms"] is not None]
        r2 = {"steps": n_steps, "detected": len(ok), "step_m": STEP_M,
              "samples_median": statistics.median(s) if s else None, "samples_max": max(s) if s else None,
              "samples_hist": {str(v): s.count(v) for v in sorted(set(s))},
              "wall_ms_median": statistics.median(w) if w else None, "wall_ms_max": max(w) if w else None,
              "wall_ms_min": min(w) if w else None,
              "dds_received_ms_median": statistics.median(wd) if wd else None, "per_step": lat}
        return {"realtime": r1, "latency": r2}
    finally:
        client.close()
        node.stop()


# --- 3: fast mode against offline -------------------------------------------------------------
def offline_rtf(sim_s: float, repeats: int) -> dict:
    from nposts_sim.rig.envelope import CommandShaper
    from nposts_sim.rig.session import RigSession
    sess = RigSession("rig_default", sample_rate_hz=RATE_HZ)
    shaper = CommandShaper(sess.envelope, sess.sample_period, sess.n_posts)
    n = int(round(sim_s * RATE_HZ))

    def run(n_samples):
        sess.reset()
        shaper.reset()
        t0, c0 = time.perf_counter(), time.process_time()
        for k in range(1, n_samples + 1):
            z = shaper.step(np.clip(harmonic(k * PERIOD), -0.15, 0.15)).copy()
            sess.advance(z, 1)
        return time.perf_counter() - t0, time.process_time() - c0

    def bare(n_samples):  # RigSession.advance alone, the same inputs
        sess.reset()
        zs = [np.clip(harmonic(k * PERIOD), -0.15, 0.15) for k in range(1, n_samples + 1)]
        c0 = time.process_time()
        for z in zs:
            sess.advance(z, 1)
        return (time.process_time() - c0) / n_samples

    run(int(0.5 * RATE_HZ))                                # warm-up (JIT / caches)
    bare_cpu = [bare(n) for _ in range(repeats)]
    runs = [run(n) for _ in range(repeats)]
    walls = [w for w, _ in runs]
    rtfs = [n * PERIOD / w for w in walls]
    cpu_rtfs = [n * PERIOD / c for _, c in runs]
    return {"sim_s": n * PERIOD, "walls_s": walls, "rtfs": rtfs, "rtf_median": statistics.median(rtfs),
            "rtf_per_cpu_s_median": statistics.median(cpu_rtfs),
            "cpu_fraction_median": statistics.median([c / w for w, c in runs]),
            "bare_advance_cpu_ms_per_sample": [1e3 * c for c in bare_cpu],
            "bare_advance_cpu_ms_median": 1e3 * statistics.median(bare_cpu)}


FLOOD_PY = REPO / "test" / "nodes" / "flood.py"


def take_cost(client, rounds: int = 5, n: int = 900) -> dict:
    """The node's own share of a flood message, in this process: GidSubscription.take_data
    (rcl take, copy, gid) plus RigConsole.select (admission per gid), per message (thread CPU
    time), for n queued messages of a non-holder; the rest of a flood's cost is the DDS
    receive path (the RMW's threads), which no code of ours runs."""
    from std_msgs.msg import Float64MultiArray
    from nposts_sim.nodes._common import COMMAND_READER_QOS, GidSubscription
    from nposts_sim.rig.console import Authority
    holder = Authority(1e9)
    holder.took(b"h" * 16, time.monotonic(), 0.0)
    sub = GidSubscription(client.node, Float64MultiArray, "bench_take_cost", COMMAND_READER_QOS, lambda b: None)
    client.executor.remove_node(client.node)          # this thread takes, not the spin thread
    pub = client.node.create_publisher(Float64MultiArray, "bench_take_cost", 10)
    end = time.monotonic() + 10.0
    while pub.get_subscription_count() == 0 and time.monotonic() < end:
        time.sleep(0.01)
    msg = Float64MultiArray(data=[0.03] * 12)
    take_us, select_us = [], []
    for _ in range(rounds):
        for _ in range(n):
            pub.publish(msg)
        time.sleep(0.5)
        c0 = time.thread_time()
        batch = sub.take_data()
        c1 = time.thread_time()
        for _raw, gid, _w in batch:                     # RigConsole.select's admission per gid
            holder.may_command(gid, time.monotonic())
        c2 = time.thread_time()
        if batch:
            take_us.append(1e6 * (c1 - c0) / len(batch))
            select_us.append(1e6 * (c2 - c1) / len(batch))
    client.executor.add_node(client.node)
    return {"take_us_per_msg": statistics.median(take_us), "admit_us_per_msg": statistics.median(select_us)}


def floods(window_s: float, rounds: int, logdir: Path) -> dict:
    """Section 4: quiet / non-holder flood / holder flood windows in one fast-mode node."""
    import subprocess
    import sys
    from diagnostic_msgs.msg import DiagnosticArray
    from rosgraph_msgs.msg import Clock
    node = NodeProcess({"scene": "rig_default", "mode": "fast", "diagnostics_rate_hz": 5.0},
                       logdir / "rig_node_flood.log")
    client = Client("bench_node_flood_client")
    try:
        clock = Record(lambda m: m.clock)
        diag = DiagRecord()
        client.subscribe(Clock, "/clock", clock, depth=10)
        client.node.create_subscription(DiagnosticArray, "/diagnostics", diag, 10)
        if not clock.wait(1, timeout=180.0):
            raise RuntimeError("rig_node (fast) published nothing:\n" + node.tail())
        cmd = Commander(client)
        cmd.wait_matched()
        cmd.source = lambda: harmonic((clock.last()[1]) / 1e9)
        cmd.start()
        time.sleep(2.0)

        def window(kind):
            flood = None
            if kind != "quiet":
                flood = subprocess.Popen([sys.executable, str(FLOOD_PY), "rig/post_commands", "10000",
                                          str(int(10000 * (window_s + 5))), str(window_s + 3.0), "0.03"],
                                         env=isolate_environment(), stdout=subprocess.PIPE, text=True)
                time.sleep(1.5)                           # the flood process is matched and running
            v0, w0, c0 = diag.last(), time.monotonic(), cpu_s(node.proc.pid)
            s0 = clock.last()[1]
            time.sleep(window_s)
            w1, c1, s1 = time.monotonic(), cpu_s(node.proc.pid), clock.last()[1]
            time.sleep(0.3)
            v1 = diag.last()
            sent = None
            if flood is not None:
                out, _ = flood.communicate(timeout=30)
                sent = json.loads(out.strip().splitlines()[-1])["sent"]
            samples = (s1 - s0) / PERIOD_NS
            return {"kind": kind, "wall_s": w1 - w0, "samples": samples, "rtf": samples * PERIOD / (w1 - w0),
                    "node_cpu_ms_per_sample": 1e3 * (c1 - c0) / samples if samples else float("nan"),
                    "flood_sent_total": sent,
                    "rejected_authority": int(v1.get("rejected_authority", 0)) - int(v0.get("rejected_authority", 0)),
                    "coalesced": int(v1.get("coalesced", 0)) - int(v0.get("coalesced", 0)),
                    "handovers": int(v1.get("handovers", 0)) - int(v0.get("handovers", 0)),
                    "holder": v1.get("command_holder")}

        rows = []
        for _ in range(rounds):
            rows.append(window("quiet"))
            rows.append(window("non_holder_flood"))
        cmd.stop()                                        # the flood process becomes the holder
        time.sleep(1.0)
        for _ in range(rounds):
            rows.append(window("holder_flood"))
        own = take_cost(client)
        med = {k: statistics.median([r["node_cpu_ms_per_sample"] for r in rows if r["kind"] == k])
               for k in ("quiet", "non_holder_flood", "holder_flood")}
        nh = [r for r in rows if r["kind"] == "non_holder_flood"]
        rate = statistics.median([r["rejected_authority"] / r["wall_s"] for r in nh])
        samples_per_s = statistics.median([r["samples"] / r["wall_s"] for r in nh])
        per_msg_us = 1e3 * (med["non_holder_flood"] - med["quiet"]) * samples_per_s / rate if rate else float("nan")
        return {"windows": rows, "cpu_ms_per_sample_median": med, "own_cost": own,
                "non_holder_msgs_per_s": rate, "node_cpu_us_per_flood_msg": per_msg_us,
                "own_share_of_realtime_budget_pct_at_10khz": 100.0 * 10_000 * (own["take_us_per_msg"] +
                                                                              own["admit_us_per_msg"]) * 1e-6,
                "cost_pct": {k: 100.0 * (med[k] / med["quiet"] - 1.0) for k in ("non_holder_flood", "holder_flood")}}
    finally:
        client.close()
        node.stop()


def fast(duration: float, windows: int, logdir: Path) -> dict:
    from diagnostic_msgs.msg import DiagnosticArray
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    node = NodeProcess({"scene": "rig_default", "mode": "fast"}, logdir / "rig_node_fast.log")
    client = Client("bench_node_fast_client")
    try:
        clock = Record(lambda m: m.clock)
        arms = Record(lambda m: m.header.stamp)
        diag = DiagRecord()
        client.subscribe(Clock, "/clock", clock, depth=10)
        client.subscribe(JointState, "vehicle/road_arm_states", arms)
        client.node.create_subscription(DiagnosticArray, "/diagnostics", diag, 10)
        if not clock.wait(1, timeout=180.0):
            raise RuntimeError("rig_node (fast) published nothing:\n" + node.tail())
        cmd = Commander(client)
        cmd.wait_matched()
        # the same harmonic, at the newest simulation time the client has seen
        cmd.source = lambda: harmonic((clock.last()[1]) / 1e9)
        cmd.start()
        time.sleep(2.0)
        i0, j0 = len(clock), len(arms)
        w0, c0 = time.monotonic(), cpu_s(node.proc.pid)
        while time.monotonic() - w0 < duration:
            time.sleep(0.2)
            if node.proc.poll() is not None:
                raise RuntimeError("rig_node exited:\n" + node.tail())
        w1, c1 = time.monotonic(), cpu_s(node.proc.pid)
        cmd.stop()
        rows = clock.snapshot(i0)
        arows = arms.snapshot(j0)
        t_wall = np.array([r[0] for r in rows]) / 1e9
        t_sim = np.array([r[1] for r in rows]) / 1e9
        overall = (t_sim[-1] - t_sim[0]) / (t_wall[-1] - t_wall[0])
        edges = np.linspace(t_wall[0], t_wall[-1], windows + 1)
        win = []
        for a, b in zip(edges[:-1], edges[1:]):
            m = (t_wall >= a) & (t_wall <= b)
            if m.sum() > 1:
                win.append((t_sim[m][-1] - t_sim[m][0]) / (t_wall[m][-1] - t_wall[m][0]))
        rtfs = [float(v["rtf"]) for v in diag.between(w0 + 1.0, w1) if "rtf" in v]
        return {"duration_s": w1 - w0, "rtf_overall": overall,
                "rtf_per_cpu_s": (t_sim[-1] - t_sim[0]) / (c1 - c0) if c1 > c0 else float("nan"), "rtf_windows": win,
                "rtf_median": statistics.median(win), "node_rtf_diag_median":
                statistics.median(rtfs) if rtfs else float("nan"),
                "clock_msgs": len(rows), "arm_state_gaps": stamp_gaps([r[1] for r in arows]),
                "node_cpu_fraction": (c1 - c0) / (w1 - w0), "load_avg_after": os.getloadavg()}
    finally:
        client.close()
        node.stop()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--duration", type=float, default=60.0, help="realtime window, wall s (issue: 60)")
    ap.add_argument("--fast-duration", type=float, default=15.0, help="fast-mode window, wall s")
    ap.add_argument("--offline-s", type=float, default=10.0, help="offline run length, sim s")
    ap.add_argument("--offline-repeats", type=int, default=3)
    ap.add_argument("--steps", type=int, default=20, help="latency steps")
    ap.add_argument("--flood-window", type=float, default=8.0, help="section 4 window, wall s")
    ap.add_argument("--flood-rounds", type=int, default=2)
    ap.add_argument("--sections", default="1234", help="which sections to run, e.g. 34")
    ap.add_argument("--out", default="bench_node", help="results/<out>.json")
    a = ap.parse_args()
    isolate_environment()
    nom = PERIOD * 1e3
    load0 = os.getloadavg()
    print(f"bench_node: rig_node over real DDS (rmw {os.environ.get('RMW_IMPLEMENTATION', 'default')}, "
          f"domain {DOMAIN_ID}, localhost only), scene rig_default, {RATE_HZ:g} samples/s")
    print(f"NOTE: figures from ONE run on a shared {os.cpu_count()}-core machine "
          f"(load average {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f} at start); node and client "
          f"are separate processes on those cores.")
    res = {"machine": {"cpus": os.cpu_count(), "load_avg_start": load0, "single_run": True},
           "nominal_period_ms": nom, "command": {"amp_m": AMP_M, "freq_hz": FREQ_HZ, "rate_hz": RATE_HZ}}
    with tempfile.TemporaryDirectory(prefix="bench_node_") as tmp:
        logdir = Path(tmp)
        if "1" in a.sections or "2" in a.sections:
            print(f"\n[1] realtime, {a.duration:g} s window (after 3 s warm-up), harmonic "
                  f"{AMP_M * 1e3:g} mm {FREQ_HZ:g} Hz commanded at {RATE_HZ:g} Hz ...", flush=True)
            rt = realtime(a.duration, a.steps, logdir)
            res.update(rt)
            r1, r2 = rt["realtime"], rt["latency"]
            print(f"  node start-up to first state: {r1['startup_s']:.1f} s; node CPU {r1['node_cpu_fraction'] * 100:.0f} % "
                  f"of one core; node RTF (diagnostics, median) {r1['node_rtf_median']:.3f}")
            print(f"  vehicle/road_arm_states interval, nominal {nom:.3f} ms:")
            for key, label in (("interval_callback", "client callback"), ("interval_dds_received", "DDS received"),
                               ("interval_dds_source", "DDS source (node)")):
                st = r1[key]
                if st:
                    print(f"    {label:18s} p50 {st['p50_ms']:.3f}  p99 {st['p99_ms']:.3f}  max {st['max_ms']:.3f}  "
                          f"min {st['min_ms']:.3f} ms  (p1 {st['p1_ms']:.3f}; |dev| p99 {st['p99_abs_dev_ms']:.3f} ms; "
                          f"{st['over_nominal_plus_1ms']} of {st['n']} > nominal + 1 ms)")
            st = r1["interval_callback"]
            met = abs(st["p99_ms"] - nom) <= 1.0
            print(f"    target p99 within 1 ms of nominal (client callback): {'MET' if met else 'NOT MET'} "
                  f"(p99 - nominal = {st['p99_ms'] - nom:+.3f} ms)")
            g = r1["stamps"]
            print(f"  header stamps: {g['received']} received of {g['expected']} expected, missed {g['missed']} "
                  f"in {g['gaps']} gaps, {g['duplicate_or_backwards']} duplicate/backwards; max step error "
                  f"{g['max_step_error_ns']:.0f} ns")
            print(f"  node overruns counter (/diagnostics): {r1['node_overruns_in_window']} in the window, "
                  f"{r1['node_overruns_total']} since start")
            miss_ok = g["missed"] == 0 and not r1["node_overruns_in_window"]
            print(f"    target no missed sample: {'MET' if miss_ok else 'NOT MET'}")
            print(f"  commands sent {r1['commands_sent']} (client pacing late ticks {r1['commander_late_ticks']}), "
                  f"rejected by node {r1['node_rejected_total']}")
            print(f"\n[2] command-to-effect latency (realtime), {r2['steps']} steps of {STEP_M * 1e3:g} mm, "
                  f"{r2['detected']} detected:")
            print(f"  samples after the last state seen at publish: median {r2['samples_median']}, "
                  f"max {r2['samples_max']}, histogram {r2['samples_hist']}  (target <= 1: "
                  f"{'MET' if r2['samples_max'] is not None and r2['samples_max'] <= 1 else 'NOT MET'} for all, "
                  f"{'MET' if r2['samples_median'] is not None and r2['samples_median'] <= 1 else 'NOT MET'} median)")
            if r2["wall_ms_median"] is not None:
                print(f"  wall clock publish -> first showing state in client: median {r2['wall_ms_median']:.2f} ms, "
                      f"min {r2['wall_ms_min']:.2f}, max {r2['wall_ms_max']:.2f} ms"
                      + (f" (to DDS reception of that state: median {r2['dds_received_ms_median']:.2f} ms)"
                         if r2["dds_received_ms_median"] is not None else ""))
        off = None
        if "3" in a.sections or "4" in a.sections:
            off = offline_rtf(a.offline_s, a.offline_repeats)
            res["offline"] = off
        if "3" in a.sections:
            print(f"\n[3] fast mode vs offline (same scene, same harmonic; offline = shaper + "
                  f"RigSession.advance per sample, no ROS) ...", flush=True)
            print(f"  offline: {off['sim_s']:.1f} s sim x {a.offline_repeats}: RTF "
                  f"{', '.join(f'{v:.2f}' for v in off['rtfs'])} -> median {off['rtf_median']:.2f} "
                  f"(CPU {off['cpu_fraction_median'] * 100:.0f} % of wall)", flush=True)
            fa = fast(a.fast_duration, 5, logdir)
            ratio = fa["rtf_median"] / off["rtf_median"]
            cpu_ratio = fa["rtf_per_cpu_s"] / off["rtf_per_cpu_s_median"]
            res.update({"offline": off, "fast": fa, "fast_over_offline": ratio,
                        "fast_over_offline_per_cpu_s": cpu_ratio})
            print(f"  fast through ROS ({fa['duration_s']:.0f} s wall, /clock over wall time): RTF windows "
                  f"{', '.join(f'{v:.2f}' for v in fa['rtf_windows'])} -> median {fa['rtf_median']:.2f} "
                  f"(overall {fa['rtf_overall']:.2f}; node's own diagnostics median {fa['node_rtf_diag_median']:.2f}); "
                  f"node CPU {fa['node_cpu_fraction'] * 100:.0f} %")
            print(f"  arm states in fast mode: missed {fa['arm_state_gaps']['missed']} of "
                  f"{fa['arm_state_gaps']['expected']}")
            print(f"  fast / offline = {ratio * 100:.0f} %  (target >= 80 %: {'MET' if ratio >= 0.8 else 'NOT MET'})")
            print(f"  per CPU-second (sim s per CPU s of the solving process; removes time the node was "
                  f"preempted): fast {fa['rtf_per_cpu_s']:.2f} vs offline {off['rtf_per_cpu_s_median']:.2f} "
                  f"= {cpu_ratio * 100:.0f} %  (context only, the target is on wall-clock RTF)")
        if "4" in a.sections:
            print(f"\n[4] floods (fast mode; windows of {a.flood_window:g} s, {a.flood_rounds} rounds) ...", flush=True)
            fl = floods(a.flood_window, a.flood_rounds, logdir)
            res["floods"] = fl
            for r in fl["windows"]:
                print(f"  {r['kind']:17s} node CPU {r['node_cpu_ms_per_sample']:.3f} ms/sample, RTF {r['rtf']:.2f}, "
                      f"flood sent {r['flood_sent_total']}, rejected_authority {r['rejected_authority']}, "
                      f"coalesced {r['coalesced']}, handovers {r['handovers']}")
            med = fl["cpu_ms_per_sample_median"]
            bare = off["bare_advance_cpu_ms_median"]
            res["node_over_bare_advance"] = med["quiet"] / bare
            for k, label in (("non_holder_flood", "non-holder flood"), ("holder_flood", "holder flood")):
                c = fl["cost_pct"][k]
                print(f"  10 kHz {label}: +{c:.1f} % node CPU per sample (target < 10 %: "
                      f"{'MET' if c < 10.0 else 'NOT MET'})")
            own = fl["own_cost"]
            print(f"  per non-holder flood message: node CPU {fl['node_cpu_us_per_flood_msg']:.1f} us in all "
                  f"({fl['non_holder_msgs_per_s']:.0f} msg/s reached the node), of which our take "
                  f"{own['take_us_per_msg']:.1f} us + admission {own['admit_us_per_msg']:.2f} us (measured in this "
                  f"process); the rest is the RMW's receive path")
            print(f"  our share of a 10 kHz flood: {fl['own_share_of_realtime_budget_pct_at_10khz']:.1f} % of one core "
                  f"(the realtime node's time budget is its core)")
            r = med["quiet"] / bare
            print(f"  node CPU per sample (quiet, median) {med['quiet']:.3f} ms vs bare RigSession.advance "
                  f"{bare:.3f} ms (this process, same run) = {r:.2f}x (target <= 1.2x: {'MET' if r <= 1.2 else 'NOT MET'})")
    res["machine"]["load_avg_end"] = os.getloadavg()
    print(f"\nload average at end {res['machine']['load_avg_end'][0]:.2f}; one run, shared 2-core machine: "
          f"treat the figures as indicative.")
    save(a.out, res)


if __name__ == "__main__":
    main()
