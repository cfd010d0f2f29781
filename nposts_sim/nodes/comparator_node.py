"""comparator_node: measured vs simulated road-arm angles, online.

Subscribes ``/lab/road_arm_states`` (measured, stamped with the recorded time) and
``vehicle/road_arm_states`` (the rig, stamped with simulation time from 0). A simulated
sample with stamp t pairs with the measured sample stamped ``origin + t``; ``origin`` is
``lab_time_origin_s`` or, when that is negative (default), the first measured stamp
received (the rig's t = 0 stands for the first recorded sample, see bag_replay). Pairs are
matched exactly (to ``match_tolerance_s``), in any arrival order, and fed in time order to
:class:`nposts_sim.compare.metrics.RunningStats`, whose snapshot goes to ``/diagnostics``
at ``diagnostics_rate_hz``. At the end - the ``~/finish`` Trigger service, or no message on
either stream for ``timeout_s`` after pairs were seen - the node writes the same report as
``nposts replay`` (compute_report on the paired samples, write_report) to ``out_dir`` and,
with ``exit_after_report``, exits.

Excitation for the metrics: ``run`` (a Table 1 name), else ``kind`` / ``frequency_hz`` /
``t_start`` / ``duration_s`` / ``ramp_s`` (duration_s <= 0 = the record's length, known only
at the end; the diagnostics then carry RMS / peak / correlation only).

Rig: ``scene`` (a scene name or path, default rig_default) gives the arms' joint names and
count (its `rig: {layout: ...}` file): the same scene as the rig_node's.

Start-up order: the measured stream is subscribed only once the simulated stream's publisher
is matched (``measured_after_rig``), so a bag_replay, which starts when the measured stream
has a subscriber, never plays to a comparator that has not yet found the rig.
"""
import math
import sys
import time

import numpy as np
import rclpy
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from diagnostic_msgs.msg import DiagnosticArray
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from msg_adapters.diagnostics import OK, WARN, diagnostic_array, status_msg
from msg_adapters.joint_state import arrays_from_joint_state

from nposts_sim.stages import Stages

from ._common import DIAGNOSTICS_QOS, declare_parameter_table, run_node

PARAMETERS = {
    "scene": ("", "rig scene whose arms are compared: name, path or '' for the default rig scene"),
    "lab_arms_topic": ("/lab/road_arm_states", "JointState in, measured"),
    "rig_arms_topic": ("vehicle/road_arm_states", "JointState in, simulated"),
    "diagnostics_topic": ("/diagnostics", "DiagnosticArray out"),
    "diagnostics_rate_hz": (1.0, "running statistics publication rate (wall clock)"),
    "out_dir": ("", "report directory ('' = no report)"),
    "timeout_s": (5.0, "write the report when both streams are silent this long (wall clock)"),
    "exit_after_report": (True, "shut the node down once the report is written"),
    "lab_time_origin_s": (-1.0, "measured stamp paired with simulation t = 0 (< 0: first received)"),
    "match_tolerance_s": (1e-5, "stamps closer than this pair up"),
    "run": ("", "Table 1 run name for the excitation ('' = use kind / frequency_hz ...)"),
    "kind": ("harmonic", "harmonic | ramp"),
    "frequency_hz": (0.0, "harmonic excitation frequency (0 = unknown: RMS/peak/r only)"),
    "t_start": (0.0, "excitation start, simulation time (s)"),
    "duration_s": (0.0, "excitation length (s); <= 0 = the record's length"),
    "ramp_s": (3.0, "harmonic amplitude ramp at start and end (s)"),
    "bag": ("", "source bag, for the report's metadata only"),
    "measured_after_rig": (True, "subscribe the measured stream only once a simulated-stream "
                                 "publisher is matched"),
}

# QoS for the inputs: reliable with a deep queue so a burst is not lost.
INPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                       reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


class Comparator(Node):
    def __init__(self, **kw):
        super().__init__("comparator_node", **kw)
        p = self.params = declare_parameter_table(self, PARAMETERS)
        from nposts_sim.compare.metrics import RunningStats
        from nposts_sim.rig.files import layout_of_scene
        self.layout = layout_of_scene(p["scene"] or None)
        self.arm_names = list(self.layout.arm_joints)
        self.analysis = self._analysis()
        self.stats = RunningStats(layout=self.layout, **self._running_kw())
        self.tol_ns = int(round(p["match_tolerance_s"] * 1e9))
        self.origin_ns = None if p["lab_time_origin_s"] < 0 else int(round(p["lab_time_origin_s"] * 1e9))
        self.lab = {}    # key (rel ns // tol) -> (rel ns, position)
        self.sim = {}
        self.pairs = []  # (t rel s, meas (n_posts,), sim (n_posts,)) in time order
        self._pending = []
        self.last_msg_wall = None
        self.finished = False
        self.report = None
        self.received = {"lab": 0, "sim": 0}
        self.first_ns = {"lab": None, "sim": None}   # first stamps received, for the error message
        # The measured stream is subscribed once the simulated stream's publisher is matched:
        # bag_replay starts when it sees a measured-stream subscriber, and a rig found later by
        # this node's discovery (seconds, on a loaded machine) would publish its first samples -
        # or, in a short replay, all of them - to nobody here.
        self.sub_lab = None
        self.create_subscription(JointState, p["rig_arms_topic"], self._on_sim, INPUT_QOS,
                                 event_callbacks=SubscriptionEventCallbacks(matched=self._on_sim_matched))
        if not p["measured_after_rig"]:
            self._subscribe_measured()
        self.pub_diag = self.create_publisher(DiagnosticArray, p["diagnostics_topic"], DIAGNOSTICS_QOS)
        self.create_service(Trigger, "~/finish", self._srv_finish)
        self.create_timer(1.0 / p["diagnostics_rate_hz"], self._publish_diagnostics)
        self.create_timer(0.1, self._check_timeout)
        Stages("comparator_node").ready(f"{self.analysis}")

    # --- configuration
    def _analysis(self) -> dict:
        p = self.params
        if p["run"]:
            from nposts_sim.rig.excitations import run_by_name
            s = run_by_name(p["run"])
            if s.is_harmonic:
                return dict(kind="harmonic", frequency_hz=s.freq_hz, t_start=0.0,
                            duration_s=s.duration_s, ramp_s=s.env_ramp_s)
            return dict(kind="ramp", frequency_hz=None)
        if p["kind"] not in ("harmonic", "ramp"):
            raise ValueError(f"kind must be harmonic or ramp, got {p['kind']!r}")
        if p["kind"] == "ramp":
            return dict(kind="ramp", frequency_hz=None)
        return dict(kind="harmonic", frequency_hz=p["frequency_hz"] or None,
                    t_start=p["t_start"], duration_s=p["duration_s"] if p["duration_s"] > 0 else None,
                    ramp_s=p["ramp_s"])

    def _running_kw(self) -> dict:
        a = self.analysis
        if a["kind"] == "ramp":
            return dict(kind="ramp")
        return dict(kind="harmonic", frequency_hz=a["frequency_hz"], t_start=a["t_start"],
                    duration_s=a["duration_s"], ramp_s=a["ramp_s"])

    # --- inputs
    def _on_sim_matched(self, info):
        if info.current_count > 0 and self.sub_lab is None:
            self._subscribe_measured()

    def _subscribe_measured(self):
        self.sub_lab = self.create_subscription(JointState, self.params["lab_arms_topic"],
                                                self._on_lab, INPUT_QOS)

    @staticmethod
    def _ns(msg) -> int:
        return int(msg.header.stamp.sec) * 1_000_000_000 + int(msg.header.stamp.nanosec)

    def _key(self, ns: int) -> int:
        return int(round(ns / max(self.tol_ns, 1)))

    def _on_lab(self, msg):
        self.received["lab"] += 1
        self.last_msg_wall = time.monotonic()
        ns = self._ns(msg)
        if self.first_ns["lab"] is None:
            self.first_ns["lab"] = ns
        if self.origin_ns is None:
            self.origin_ns = ns
        pos, _, _ = arrays_from_joint_state(msg, self.arm_names)
        rel = ns - self.origin_ns
        self._offer(self.lab, self.sim, rel, pos, measured=True)

    def _on_sim(self, msg):
        self.received["sim"] += 1
        self.last_msg_wall = time.monotonic()
        pos, _, _ = arrays_from_joint_state(msg, self.arm_names)
        ns = self._ns(msg)
        if self.first_ns["sim"] is None:
            self.first_ns["sim"] = ns
        self._offer(self.sim, self.lab, ns, pos, measured=False)

    def _offer(self, mine, other, rel_ns, pos, measured):
        k = self._key(rel_ns)
        for kk in (k, k - 1, k + 1):
            hit = other.get(kk)
            if hit is not None and abs(hit[0] - rel_ns) <= self.tol_ns:
                del other[kk]
                m, s = (pos, hit[1]) if measured else (hit[1], pos)
                self._pending.append((min(rel_ns, hit[0]) / 1e9, m, s))
                self._flush()
                return
        mine[k] = (rel_ns, pos)

    def _flush(self):
        """Feed pairs to RunningStats in time order (lockstep delivers them in order)."""
        self._pending.sort(key=lambda x: x[0])
        for t, m, s in self._pending:
            if t > self.stats.t_last:
                self.stats.update(t, m, s)
                self.pairs.append((t, m, s))
            else:
                self.get_logger().warn(f"late pair at t={t:.6f} s kept for the report only",
                                       throttle_duration_sec=2.0)
                self.pairs.append((t, m, s))
        self._pending.clear()

    # --- outputs
    def _publish_diagnostics(self):
        snap = self.stats.snapshot() if self.stats.samples else None
        values = {"pairs": len(self.pairs), "measured_received": self.received["lab"],
                  "simulated_received": self.received["sim"],
                  "unpaired_measured": len(self.lab), "unpaired_simulated": len(self.sim)}
        level, text = OK, "comparing"
        if snap is None:
            level, text = WARN, "waiting for paired samples"
        else:
            for k, v in snap["overall"].items():
                values[f"overall.{k}"] = v
            lr = snap["left_right_asymmetry_pct"]
            values["left_right_asymmetry_pct.measured"] = lr["measured"]
            values["left_right_asymmetry_pct.model"] = lr["model"]
            key = f"rms_error_{snap['analysis']['unit']}"     # deg (arms) | mm (struts)
            for lab, m in snap["arms"].items():
                values[f"{lab}.{key}"] = m[key]
        if self.finished:
            text = "report written" if self.report else "finished"
        t = self.pairs[-1][0] if self.pairs else 0.0
        self.pub_diag.publish(diagnostic_array(t, [status_msg(
            "nposts: comparator", "comparator_node", level, text, values)]))

    def _check_timeout(self):
        # Any message starts the silence clock, paired or not: streams that never pair (a lost
        # first measured sample shifts the origin by a sample) end in an error report, not a hang.
        if self.finished or self.last_msg_wall is None:
            return
        if time.monotonic() - self.last_msg_wall > self.params["timeout_s"]:
            self.get_logger().info(f"streams silent for {self.params['timeout_s']} s: finishing")
            self.finish()

    def _srv_finish(self, _req, resp):
        ok, msg = self.finish()
        resp.success, resp.message = ok, msg
        return resp

    def finish(self):
        """Write the report (once). Returns (ok, message)."""
        if self.finished:
            return bool(self.report), "already finished"
        self.finished = True
        if len(self.pairs) < 2:
            first = {k: "none" if v is None else f"{v / 1e9:.9f} s" for k, v in self.first_ns.items()}
            msg = (f"only {len(self.pairs)} paired samples: no report (received {self.received['lab']} "
                   f"measured, first stamp {first['lab']}; {self.received['sim']} simulated, first "
                   f"stamp {first['sim']}; origin {(self.origin_ns or 0) / 1e9:.9f} s, match "
                   f"tolerance {self.params['match_tolerance_s']} s)")
            self.get_logger().error(msg)
            self._publish_diagnostics()
            self._done()
            return False, msg
        from nposts_sim.compare.metrics import compute_report
        from nposts_sim.compare.report import write_report
        pairs = sorted(self.pairs, key=lambda x: x[0])
        t = np.array([p[0] for p in pairs])
        keep = np.concatenate([[True], np.diff(t) > 0])
        t = t[keep]
        M = np.array([p[1] for p in pairs])[keep]
        S = np.array([p[2] for p in pairs])[keep]
        kw = dict(self.analysis)
        if kw["kind"] == "harmonic" and kw.get("duration_s") is None:
            kw["duration_s"] = float(t[-1]) - kw.get("t_start", 0.0)
        try:
            rep = compute_report(t, M, S, layout=self.layout, **kw)
            rep["notes"].append(f"ROS path: {len(t)} paired samples; unpaired measured "
                                f"{len(self.lab)}, unpaired simulated {len(self.sim)}")
            self.report = rep
            msg = "report computed"
            if self.params["out_dir"]:
                meta = {"source": "comparator_node (ROS path)", "bag": self.params["bag"] or "n/a",
                        "pairs": len(t), "time origin (measured stamp)":
                        f"{(self.origin_ns or 0) / 1e9:.9f} s"}
                files = write_report(self.params["out_dir"], rep, t, M, S, meta=meta,
                                     layout=self.layout)
                msg = f"report written to {files['json']}"
            o = rep["overall"]
            self.get_logger().info(msg + ": " + ", ".join(
                f"{k} {v:.4f}" for k, v in o.items() if v is not None and math.isfinite(v)))
            ok = True
        except Exception as exc:  # a report failure must not lose the node's message
            msg = f"report failed: {type(exc).__name__}: {exc}"
            self.get_logger().error(msg)
            ok = False
        self._publish_diagnostics()
        self._done()
        return ok, msg

    def _done(self):
        if self.params["exit_after_report"]:
            self.create_timer(0.3, lambda: rclpy.try_shutdown(context=self.context))


def _finish_on_interrupt(node):
    if node is not None and not node.finished and node.pairs:
        node.finish()
    return 0


def _spin(node):
    rclpy.spin(node)
    return 1 if node.finished and not node.report else 0


def main(args=None) -> int:
    return run_node("comparator_node", Comparator, run=_spin, on_interrupt=_finish_on_interrupt,
                    args=args)


if __name__ == "__main__":
    sys.exit(main())
