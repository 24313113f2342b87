"""Recorder benchmark: messages per second through the recorder's writing path, and bag size per
simulated minute for the sim's default publication (every documented topic at 50 Hz).

The writing path is measured without DDS (:class:`eco_driver.bag.recording.StepOrderedRecorder`
into a real :class:`~eco_driver.bag.writer.BagWriter` on disk, zstd chunks): one simulated minute
of the eleven sim topics at 50 Hz, /clock included, with realistic content (CDR of real messages
whose values change every step). DDS delivery is the sim's and rclpy's cost, not the recorder's.
"""

from __future__ import annotations

import math
import shutil
import tempfile
import time
from pathlib import Path


def _messages(seconds: float, rate_hz: float = 50.0, step_ns: int = 1_000_000):
    from eco_msgs.msg import (ControllerState, Dashboard, DrivetrainState, EngineState, PedalDemand,
                              RoadState, VehicleState, WheelState)
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    types = {"/dashboard": Dashboard, "/engine/state": EngineState, "/drivetrain/state": DrivetrainState,
             "/wheel/state": WheelState, "/vehicle/state": VehicleState, "/road/state": RoadState,
             "/controller/state": ControllerState, "/driver/pedal_applied": PedalDemand}
    every = int(1e9 / rate_hz) // step_ns
    out = []
    for k in range(0, int(seconds * 1e9) // step_ns, every):
        t = k * step_ns
        c = Clock()
        c.clock.sec, c.clock.nanosec = divmod(t, 10**9)
        out.append(("/clock", serialize_message(c)))
        for topic, cls in types.items():
            m = cls()
            m.header.stamp = c.clock
            m.step = k
            for name, ftype in m.get_fields_and_field_types().items():
                if ftype == "double":
                    setattr(m, name, math.sin(k * 1e-3 + len(name)) * 100.0)
            out.append((topic, serialize_message(m)))
        o = Odometry()
        o.header.stamp = c.clock
        o.pose.pose.position.x = k * 0.01
        o.twist.twist.linear.x = math.sin(k * 1e-3)
        out.append(("/odom", serialize_message(o)))
        j = JointState()
        j.header.stamp = c.clock
        j.name = ["engine", "gearbox_output", "wheel"]
        j.position = [k * 0.2, k * 0.03, k * 0.03]
        j.velocity = [200.0 + math.sin(k), 30.0, 30.0]
        j.effort = [100.0, 400.0, 400.0]
        out.append(("/joint_states", serialize_message(j)))
    return out


TYPES = {"/clock": "rosgraph_msgs/msg/Clock", "/odom": "nav_msgs/msg/Odometry",
         "/joint_states": "sensor_msgs/msg/JointState", "/dashboard": "eco_msgs/msg/Dashboard",
         "/engine/state": "eco_msgs/msg/EngineState", "/drivetrain/state": "eco_msgs/msg/DrivetrainState",
         "/wheel/state": "eco_msgs/msg/WheelState", "/vehicle/state": "eco_msgs/msg/VehicleState",
         "/road/state": "eco_msgs/msg/RoadState", "/controller/state": "eco_msgs/msg/ControllerState",
         "/driver/pedal_applied": "eco_msgs/msg/PedalDemand"}


def run(compression: str, messages, sim_seconds: float) -> dict:
    from eco_driver.bag.recording import StepOrderedRecorder
    from eco_driver.bag.writer import BagWriter

    tmp = Path(tempfile.mkdtemp(prefix="eco-bench-rec-"))
    try:
        w = BagWriter(tmp / "bag", compression=compression)
        rec = StepOrderedRecorder(w, step_ns=1_000_000, lag_steps=2000)
        for topic, type_name in TYPES.items():
            rec.add_topic(topic, type_name)
        t0 = time.perf_counter()
        for topic, data in messages:
            rec.add(topic, data)
        rec.flush()
        w.close()
        dt = time.perf_counter() - t0
        size = sum(f.stat().st_size for f in (tmp / "bag").iterdir())
        return {"compression": compression, "messages": len(messages), "seconds": dt,
                "msg_per_s": len(messages) / dt, "bytes_per_sim_minute": size * 60.0 / sim_seconds}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main(argv=None) -> dict:
    sim_seconds = 60.0
    messages = _messages(sim_seconds)
    results = {}
    print(f"bench_recorder: one simulated minute, {len(TYPES)} topics at 50 Hz = {len(messages)} messages")
    for compression in ("zstd", "lz4", "none"):
        r = run(compression, messages, sim_seconds)
        results[compression] = r
        print(f"  {compression:>4}: {r['msg_per_s']:>9.0f} msg/s  "
              f"{r['bytes_per_sim_minute'] / 1e6:6.2f} MB per simulated minute")
    return results


if __name__ == "__main__":
    main()
