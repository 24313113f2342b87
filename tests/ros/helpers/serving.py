"""The answer loop of the helper controllers (not part of Eco Sim): spin until done, the sim has
gone or the time is up, print what was done, tear down."""

import time

import rclpy


def serve(node, *, done, sim_gone, start: float, timeout_s: float, report) -> int:
    """Spin ``node`` until ``done()``, ``sim_gone()`` (checked once something was answered) or
    ``timeout_s`` after ``start`` (monotonic); print ``report()``; destroy the node and shut
    rclpy down. Returns the exit status 0."""
    try:
        while not done() and time.monotonic() - start < timeout_s:
            rclpy.spin_once(node, timeout_sec=0.05)
            if sim_gone():
                break   # the simulator has gone
        print(report())
    finally:
        node.destroy_node()
        rclpy.shutdown()
    return 0
