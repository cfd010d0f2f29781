"""A command flood from its own process (test/nodes/test_flood_dds.py):

    python flood.py TOPIC RATE_HZ MAX_COUNT MAX_S VALUE [nowait]

publishes Float64MultiArray([VALUE] * 12) on TOPIC (reliable, keep last 10: the rclpy default)
at up to RATE_HZ, at most MAX_COUNT messages and MAX_S seconds, in this process's ROS domain
(the parent sets ROS_DOMAIN_ID and localhost only); prints {"sent": n, "seconds": s} as JSON.
Starts flooding once the rig node's reader has matched (at most 30 s), or at once with `nowait`
(a topic nobody reads: a leased rig node's shared command topic)."""
import json
import sys
import time

import rclpy
from std_msgs.msg import Float64MultiArray


def main():
    topic, rate, count, max_s, value = sys.argv[1], float(sys.argv[2]), int(sys.argv[3]), float(sys.argv[4]), \
        float(sys.argv[5])
    rclpy.init()
    node = rclpy.create_node("flood")
    pub = node.create_publisher(Float64MultiArray, topic, 10)
    end = time.monotonic() + (0.0 if sys.argv[6:] == ["nowait"] else 30.0)
    while pub.get_subscription_count() == 0 and time.monotonic() < end:
        time.sleep(0.01)
    msg = Float64MultiArray(data=[value] * 12)
    sent, t0 = 0, time.monotonic()
    period = 1.0 / rate
    while sent < count:
        now = time.monotonic()
        if now - t0 >= max_s:
            break
        due = min(count, int((now - t0) / period) + 1)
        while sent < due:
            pub.publish(msg)
            sent += 1
        if sent >= due:
            time.sleep(max(0.0, t0 + sent * period - time.monotonic()))
    print(json.dumps({"sent": sent, "seconds": time.monotonic() - t0}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == "__main__":
    main()
