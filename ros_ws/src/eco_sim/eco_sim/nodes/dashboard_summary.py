"""Print a drive's summary from /dashboard, in a process of its own (over DDS).

    dashboard_summary [--timeout S] [--idle S] [--expect-end-s T]

Subscribes to ``/dashboard`` (eco_msgs/Dashboard) and keeps the newest message; when the
simulator stops publishing (no message for ``--idle`` seconds after the first, or the sim time
reached ``--expect-end-s``) it prints distance, fuel used, average L/100 km and US mpg, and the
sim time and step of the last reading, then exits 0. It exits 1 if no dashboard arrives within
``--timeout`` seconds. SIGINT or SIGTERM: the summary of what arrived so far, if anything, and
exit 0.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

import rclpy
from eco_msgs.msg import Dashboard
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from eco_sim.executor import stop_signal


def format_summary(d) -> str:
    def num(v, fmt):
        return "n/a" if math.isnan(v) or math.isinf(v) else format(v, fmt)
    return (f"drive summary (sim time {d.elapsed_s:.3f} s, step {d.step}):\n"
            f"  distance      {d.distance_m:10.1f} m\n"
            f"  fuel used     {d.fuel_used_l:10.4f} L\n"
            f"  consumption   {num(d.average_l_100km, '10.2f')} L/100 km\n"
            f"  economy       {num(d.average_mpg, '10.2f')} mpg (US)\n"
            f"  final speed   {d.speed_km_h:10.1f} km/h")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--timeout", type=float, default=60.0, help="wait this long for a first message")
    p.add_argument("--idle", type=float, default=2.0, help="end after this long without messages")
    p.add_argument("--expect-end-s", type=float, default=None,
                   help="end as soon as a message at or after this sim time arrives")
    args = p.parse_args(argv if argv is not None else sys.argv[1:])
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    stop_signal.install()
    node = rclpy.create_node("dashboard_summary")
    last = {}

    def on_dashboard(msg):
        last["msg"] = msg
        last["at"] = time.monotonic()

    try:
        qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                         history=HistoryPolicy.KEEP_LAST)
        node.create_subscription(Dashboard, "/dashboard", on_dashboard, qos)
        start = time.monotonic()
        while True:
            rclpy.spin_once(node, timeout_sec=0.1)
            now = time.monotonic()
            if stop_signal.requested():
                if not last:
                    return 0
                break
            if not last:
                if now - start > args.timeout:
                    print(f"dashboard_summary: no /dashboard within {args.timeout:g} s",
                          file=sys.stderr)
                    return 1
                continue
            if args.expect_end_s is not None and last["msg"].elapsed_s >= args.expect_end_s:
                break
            if now - last["at"] > args.idle:
                break
        print(format_summary(last["msg"]))
        return 0
    except KeyboardInterrupt:       # a second signal
        return 0
    finally:
        stop_signal.ignore()
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()


if __name__ == "__main__":
    sys.exit(main())
