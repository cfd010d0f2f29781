"""rig_node's CPU per sample against the bare RigSession.advance, in one process, side by
side (figures printed and saved, never asserted).

A RigNode (fast mode, rig_default) is built in this process and its per-sample path run
directly (take the inputs, console.advance: setpoint, shaper, RigSession.advance, publish
/clock and three JointStates), with a second process subscribed to every published topic
(matched readers, as in use). Three loops in turn, `--rounds` times, CPU time per sample:

* bare: RigSession.advance alone on the same inputs (the floor; the issue's target is node
  <= 1.2 x bare);
* node: the node's per-sample path as it is (serialized messages filled in place,
  msg_adapters.serialized);
* node, message objects: the same with the messages built as rclpy message objects per
  sample and converted by rclpy at publish (the previous implementation, kept here as the
  reference).

    ./nposts.sh python benchmarks/bench_node_sample.py [--samples 600] [--rounds 7]
"""
import argparse
import math
import os
import statistics
import subprocess
import sys
import time
from array import array

import numpy as np

from _util import save

SUBSCRIBER = r"""
import rclpy, sys
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
rclpy.init()
n = Node("bench_node_sample_sub")
q = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
for t, topic in ((Clock, "/clock"), (JointState, "rig/post_states"), (JointState, "vehicle/road_arm_states"),
                 (JointState, "joint_states")):
    n.create_subscription(t, topic, lambda m: None, q)
try:
    rclpy.spin(n)
except Exception:
    pass
"""


def legacy_publish(node):
    """The previous RigNode._publish: message objects per sample, array('d') fields."""
    from sensor_msgs.msg import JointState

    from msg_adapters.stamps import clock_msg, time_msg

    def doubles(a):
        out = array("d")
        out.frombytes(np.ascontiguousarray(a, dtype=np.float64).tobytes())
        return out

    msgs = {}
    for key, names in (("posts", node.console.post_names), ("arms", node.console.arm_names),
                       ("joints", node.console.post_names + node.console.arm_names)):
        msgs[key] = JointState()
        msgs[key].name = list(names)

    def fill(m, stamp, p, v, e):
        m.header.stamp = stamp
        m.position, m.velocity, m.effort = doubles(p), doubles(v), doubles(e)
        return m

    def publish(s):
        stamp = time_msg(s.t)
        node.pub_clock.publish(clock_msg(s.t))
        node.pub_posts.publish(fill(msgs["posts"], stamp, s.post_z, s.post_v, s.post_force))
        node.pub_arms.publish(fill(msgs["arms"], stamp, s.arm_angle, s.arm_rate, s.arm_torque))
        node.pub_joints.publish(fill(msgs["joints"], stamp, (*s.post_z, *s.arm_angle), (*s.post_v, *s.arm_rate),
                                     (*s.post_force, *s.arm_torque)))
    return publish


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=int, default=600)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--out", default="bench_node_sample")
    a = ap.parse_args()
    os.environ["ROS_DOMAIN_ID"] = str(150 + os.getpid() % 80)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    from nposts_sim import numba_cache_dir
    os.environ.setdefault("NUMBA_CACHE_DIR", numba_cache_dir())
    import rclpy
    from rclpy.parameter import Parameter
    rclpy.init()
    from nposts_sim.nodes.rig_node import RigNode
    node = RigNode(parameter_overrides=[Parameter("mode", value="fast"), Parameter("scene", value="rig_default")])
    sub = subprocess.Popen([sys.executable, "-c", SUBSCRIBER], env=dict(os.environ))
    try:
        end = time.monotonic() + 60.0
        while node.pub_joints.get_subscription_count() == 0 and time.monotonic() < end:
            time.sleep(0.05)
        time.sleep(1.0)
        sess, console = node.session, node.console
        n = a.samples
        zs = [np.full(sess.n_posts, 0.01 * math.sin(2 * math.pi * 1.5 * k / sess.sample_rate_hz))
              for k in range(n)]
        current, legacy = console.on_sample, legacy_publish(node)

        threads = {}                                       # loop -> [this thread's CPU per sample]

        def bare():
            sess.reset()
            c0, t0 = time.process_time(), time.thread_time()
            for z in zs:
                sess.advance(z, 1)
            threads.setdefault("bare", []).append((time.thread_time() - t0) / n)
            return (time.process_time() - c0) / n

        def node_loop(publish):
            console.on_sample = publish
            sess.reset()
            console.shaper.reset()
            c0, t0 = time.process_time(), time.thread_time()
            for z in zs:
                console.setpoint.hold(z, "bench")
                node._drain()
                console.advance()
            threads.setdefault(publish, []).append((time.thread_time() - t0) / n)
            return (time.process_time() - c0) / n

        loops = {"bare": bare, "node": lambda: node_loop(current), "node_message_objects": lambda: node_loop(legacy)}
        for f in loops.values():
            f()                                            # warm-up
        rows = {k: [] for k in loops}
        load0 = os.getloadavg()
        for _ in range(a.rounds):
            for k, f in loops.items():
                rows[k].append(f())
        ratios = {k: [v / b for v, b in zip(rows[k], rows["bare"])] for k in ("node", "node_message_objects")}
        med = {k: 1e3 * statistics.median(v) for k, v in rows.items()}
        print(f"bench_node_sample: {n} samples x {a.rounds} rounds, loops in turn; load average "
              f"{load0[0]:.2f} at start, {os.getloadavg()[0]:.2f} at end ({os.cpu_count()} cores)")
        own = {"bare": threads["bare"][1:], "node": threads[current][1:], "node_message_objects": threads[legacy][1:]}
        for k in loops:
            extra = "" if k == "bare" else f"; node / bare per round: median {statistics.median(ratios[k]):.3f}x " \
                                           f"(range {min(ratios[k]):.3f}-{max(ratios[k]):.3f})"
            print(f"  {k:22s} CPU {med[k]:.3f} ms/sample (the process; this thread "
                  f"{1e3 * statistics.median(own[k]):.3f}){extra}")
        print("  (the process's CPU includes the RMW's own threads: acknowledgements and heartbeats of the "
              "four reliable per-sample topics; this thread is the node's Python path and the solver)")
        print(f"  target node <= 1.2 x bare: {'MET' if statistics.median(ratios['node']) <= 1.2 else 'NOT MET'}")
        save(a.out, {"samples": n, "rounds": a.rounds, "cpu_ms_per_sample": {k: [1e3 * x for x in v]
                                                                            for k, v in rows.items()},
                     "median_ms": med, "ratio_to_bare": ratios,
                     "this_thread_ms_median": {k: 1e3 * statistics.median(v) for k, v in own.items()}, "load_avg_start": load0})
    finally:
        sub.terminate()
        sub.wait(10)
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    main()
