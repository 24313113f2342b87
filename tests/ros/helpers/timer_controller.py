"""The usual ROS pattern, for the lockstep tests (not part of Eco Sim): a ``use_sim_time`` node
whose 10 Hz timer publishes a PedalDemand stamped ``get_clock().now()`` with ``step`` left 0
(throttle 0.3, first gear). It subscribes nothing but /clock (through use_sim_time)."""

import sys
import time

import rclpy
from eco_msgs.msg import PedalDemand
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from serving import serve   # this folder (a helper runs as a script)


def main():
    rclpy.init()
    node = rclpy.create_node("test_timer_controller",
                             parameter_overrides=[Parameter("use_sim_time", value=True)])
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     history=HistoryPolicy.KEEP_LAST)
    pub = node.create_publisher(PedalDemand, "/driver/pedal_demand", qos)
    sent = [0]

    def tick():
        m = PedalDemand()
        m.header.stamp = node.get_clock().now().to_msg()
        m.throttle, m.gear = 0.3, 1
        pub.publish(m)
        sent[0] += 1

    node.create_timer(0.1, tick)
    return serve(node, done=lambda: False, start=time.monotonic(), timeout_s=60.0,
                 sim_gone=lambda: sent[0] and pub.get_subscription_count() == 0,
                 report=lambda: f"sent {sent[0]}")


if __name__ == "__main__":
    sys.exit(main())
