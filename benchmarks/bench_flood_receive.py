"""What a 10 kHz command flood costs the receiving process, by receive-path variant
(figures printed and saved, never asserted; issue 15).

A receiver process (rclpy, no solver) holds rig_node's command reader (GidSubscription,
nodes/_common.py) on one topic and drains it from a 205 Hz timer, as rig_node does in realtime
and fast mode. Its process CPU (all threads: Python and Fast DDS's) is read from /proc over a
quiet window and over a window while a second process (test/nodes/flood.py: a default rclpy
publisher, reliable keep-last 10) floods the topic at 10 kHz. Variants, alternated round by
round (each a fresh receiver):

* `reader`: the reader's QoS, `reliable` (COMMAND_READER_QOS: reliable, 10 000 deep) or
  `best_effort` (same depth; matches the same reliable publishers, no ACKNACKs);
  `other_topic` (the reader on another topic, so the flood's writer is never matched: what a
  per-client command topic would cost the node for a non-holder's flood);
* `wake`: `1` the reader is in the executor's wait set (every arrival wakes rclpy's executor,
  which takes what is queued), `0` it is only drained before each sample (timer);
* `transport`: the receiver's FASTDDS_BUILTIN_TRANSPORTS (`DEFAULT`: shared memory + UDPv4
  between processes on this host; `UDPv4`).

The flood's cost is (flood CPU - quiet CPU) / wall, in % of one core, and per message taken.

    ./nposts.sh python benchmarks/bench_flood_receive.py [--window 5] [--rounds 3]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from _util import save

REPO = Path(__file__).resolve().parents[1]
FLOOD_PY = REPO / "test" / "nodes" / "flood.py"
TOPIC = "bench_flood_receive"

RECEIVER = r"""
import json, sys, time
import rclpy
from rclpy.qos import QoSProfile, HistoryPolicy, ReliabilityPolicy, DurabilityPolicy
from std_msgs.msg import Float64MultiArray
from nposts_sim.nodes._common import GidSubscription, COMMAND_READER_QOS
reader, wake = sys.argv[1], sys.argv[2] == "1"
rclpy.init()
node = rclpy.create_node("bench_flood_receiver")
qos = COMMAND_READER_QOS if reader != "best_effort" else QoSProfile(
    history=HistoryPolicy.KEEP_LAST, depth=COMMAND_READER_QOS.depth,
    reliability=ReliabilityPolicy.BEST_EFFORT, durability=DurabilityPolicy.VOLATILE)
count = [0, 0]
def batch(b):
    count[0] += len(b)
    count[1] = max(count[1], len(b))
topic = "%s" + ("_elsewhere" if reader == "other_topic" else "")
sub = GidSubscription(node, Float64MultiArray, topic, qos, batch, wake=wake)
node.create_timer(1.0 / 205.0, sub.drain)
print("ready", flush=True)
def report():
    print(json.dumps({"taken": count[0], "max_batch": count[1]}), flush=True)
node.create_subscription(Float64MultiArray, "%s_report", lambda m: report(), 10)
try:
    rclpy.spin(node)
except Exception:
    pass
""" % (TOPIC, TOPIC)


def cpu_s(pid: int) -> float:
    f = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(f[11]) + int(f[12])) / os.sysconf("SC_CLK_TCK")


def one(variant: dict, window: float, env: dict) -> dict:
    import rclpy
    from std_msgs.msg import Float64MultiArray
    renv = dict(env, FASTDDS_BUILTIN_TRANSPORTS=variant["transport"])
    rec = subprocess.Popen([sys.executable, "-c", RECEIVER, variant["reader"], str(variant["wake"])],
                           env=renv, stdout=subprocess.PIPE, text=True)
    try:
        assert rec.stdout.readline().strip() == "ready"
        node = rclpy.create_node("bench_flood_receive_driver")
        rep = node.create_publisher(Float64MultiArray, TOPIC + "_report", 10)
        time.sleep(2.0)                                   # discovery settles
        c0, t0 = cpu_s(rec.pid), time.monotonic()
        time.sleep(window)
        quiet = (cpu_s(rec.pid) - c0) / (time.monotonic() - t0)
        flood = subprocess.Popen([sys.executable, str(FLOOD_PY), TOPIC, "10000", "1000000",
                                  str(window + 3.0), "0.03"], env=env, stdout=subprocess.PIPE, text=True)
        time.sleep(2.0)                                   # matched and flooding
        c0, t0 = cpu_s(rec.pid), time.monotonic()
        time.sleep(window)
        flooded = (cpu_s(rec.pid) - c0) / (time.monotonic() - t0)
        out, _ = flood.communicate(timeout=60)
        sent = json.loads(out.strip().splitlines()[-1])
        end = time.monotonic() + 10
        line = ""
        while not line and time.monotonic() < end:
            rep.publish(Float64MultiArray())
            time.sleep(0.2)
            import select
            if select.select([rec.stdout], [], [], 0.5)[0]:
                line = rec.stdout.readline()
        counts = json.loads(line) if line else {"taken": float("nan"), "max_batch": float("nan")}
        node.destroy_node()
        rate = sent["sent"] / sent["seconds"]
        return {**variant, "quiet_core_pct": 100 * quiet, "flood_core_pct": 100 * flooded,
                "cost_core_pct": 100 * (flooded - quiet), "flood_msgs_per_s": rate,
                "us_per_msg": 1e6 * (flooded - quiet) / rate, "taken": counts["taken"],
                "sent": sent["sent"], "max_batch": counts["max_batch"]}
    finally:
        rec.terminate()
        rec.wait(10)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--window", type=float, default=5.0)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--variants", default="reliable:1:DEFAULT,reliable:0:DEFAULT,best_effort:0:DEFAULT,"
                                          "reliable:0:UDPv4,best_effort:0:UDPv4",
                    help="comma-separated reader:wake:transport")
    ap.add_argument("--out", default="bench_flood_receive")
    a = ap.parse_args()
    os.environ["ROS_DOMAIN_ID"] = str(150 + os.getpid() % 80)
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    env = dict(os.environ)
    import rclpy
    rclpy.init()
    variants = [dict(zip(("reader", "wake", "transport"), (r, int(w), t)))
                for r, w, t in (v.split(":") for v in a.variants.split(","))]
    load0 = os.getloadavg()
    rows = []
    for r in range(a.rounds):
        for v in variants:
            row = one(v, a.window, env)
            row["round"] = r
            rows.append(row)
            print(f"  round {r} {v['reader']:11s} wake={v['wake']} {v['transport']:7s}: quiet "
                  f"{row['quiet_core_pct']:.1f} %, flood {row['flood_core_pct']:.1f} % of a core "
                  f"({row['flood_msgs_per_s']:.0f} msg/s sent, {row['taken']} taken, largest batch "
                  f"{row['max_batch']}): {row['us_per_msg']:.1f} us per message", flush=True)
    print(f"bench_flood_receive: {a.rounds} rounds x {len(variants)} variants, windows of {a.window:g} s; load "
          f"average {load0[0]:.2f} at start, {os.getloadavg()[0]:.2f} at end ({os.cpu_count()} cores)")
    summary = {}
    for v in variants:
        mine = [x for x in rows if all(x[k] == v[k] for k in v)]
        key = f"{v['reader']}:{v['wake']}:{v['transport']}"
        summary[key] = {"cost_core_pct_median": statistics.median(x["cost_core_pct"] for x in mine),
                        "us_per_msg_median": statistics.median(x["us_per_msg"] for x in mine),
                        "taken_fraction_median": statistics.median(x["taken"] / x["sent"] for x in mine)}
        s = summary[key]
        print(f"  {key:26s} flood cost median {s['cost_core_pct_median']:.1f} % of a core, "
              f"{s['us_per_msg_median']:.1f} us per message, {100 * s['taken_fraction_median']:.0f} % of sent taken")
    save(a.out, {"window_s": a.window, "rounds": a.rounds, "rows": rows, "summary": summary,
                 "load_avg_start": load0, "load_avg_end": os.getloadavg()})
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
