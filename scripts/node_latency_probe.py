#!/usr/bin/python3
"""The probe of `make bench-nodes`: while a bag plays into slam_graph_node, records when each
TF map -> odom message arrives (wall time) and asks ~relative_covariance for the exact marginal of
the first to the newest node every PERIOD seconds; at the end prints the figures as key=value.

usage: node_latency_probe.py SECONDS PERIOD START_DELAY
"""
import sys
import threading
import time

import rospy
from lifelong_mapping.msg import PoseGraph
from lifelong_mapping.srv import RelativeCovariance, RelativeCovarianceRequest


def main():
    seconds, period, delay = (float(a) for a in sys.argv[1:4])
    rospy.init_node("node_latency_probe", anonymous=True)
    arrivals = []
    newest = {"first": None, "last": None}
    lock = threading.Lock()

    def on_tf(msg):
        # tf2_msgs may lack Python bindings here: a map -> odom message carries "map" as frame_id,
        # serialized as its length (3, little endian) and the bytes.
        if b"\x03\x00\x00\x00map" in msg._buff:
            with lock:
                arrivals.append(time.monotonic())

    def on_graph(msg):
        if msg.nodes:
            with lock:
                newest["first"], newest["last"] = msg.nodes[0].id, msg.nodes[-1].id

    rospy.Subscriber("/tf", rospy.AnyMsg, on_tf, queue_size=1000)
    rospy.Subscriber("/slam_graph_node/graph", PoseGraph, on_graph, queue_size=2)
    covariance = rospy.ServiceProxy("/slam_graph_node/relative_covariance", RelativeCovariance)
    start = time.monotonic()
    calls, failed, call_s = 0, 0, []
    while time.monotonic() - start < seconds and not rospy.is_shutdown():
        time.sleep(period)
        with lock:
            first, last = newest["first"], newest["last"]
        if time.monotonic() - start < delay or first is None:
            continue
        t = time.monotonic()
        try:
            answer = covariance(RelativeCovarianceRequest(from_id=first, to_id=last, exact=True))
            calls += 1
            failed += not answer.success
            call_s.append(time.monotonic() - t)
        except rospy.ServiceException:
            failed += 1
    with lock:
        gaps = sorted(b - a for a, b in zip(arrivals, arrivals[1:]))
    n = len(gaps)
    print("tf_messages=%d tf_gap_median_s=%.3f tf_gap_p999_s=%.3f tf_gap_max_s=%.3f tf_gaps_over_0.5s=%d "
          "exact_calls=%d exact_failed=%d exact_s_max=%.3f" % (
              len(arrivals), gaps[n // 2] if n else 0.0, gaps[min(n - 1, int(n * 0.999))] if n else 0.0,
              gaps[-1] if n else 0.0, sum(g > 0.5 for g in gaps), calls, failed, max(call_s) if call_s else 0.0))


if __name__ == "__main__":
    main()
