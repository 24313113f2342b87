"""Keyboard teleop node: a terminal in raw mode → ``eco_msgs/PedalDemand`` on /driver/pedal_demand.

Run it in a terminal (``eco-keyboard`` or ``ros2 run eco_driver keyboard_teleop``); the key map is
printed at start (see :mod:`eco_driver.keyboard`). ROS parameters:

* ``profile`` (string, default: config/drivers/keyboard.yaml) — ramps, hold windows, watchdog
* ``publish_rate_hz`` (double, default: 20.0) [Hz] — command rate (the ramps are evaluated there)

Key holding and ramps run on the monotonic wall clock (terminal auto-repeat is wall time); the
watchdog and the message stamps on the sim clock (/clock). Ctrl-C or Ctrl-D (read as keys, the
terminal is raw), SIGINT or SIGTERM: the node sends zero throttle, full brake, restores the
terminal and exits — always, in ``finally``.
"""

from __future__ import annotations

import os
import select
import sys
import termios
import time
import tty

from eco_driver.command import Watchdog
from eco_driver.keyboard import KeyboardDriver, help_text, load_keyboard_profile, split_keys
from eco_driver.nodes.common import (COMMAND_QOS, NS_PER_S, PEDAL_DEMAND_TOPIC, SimClock, flush_publisher,
                                     in_namespace, init_ros, pedal_demand)
from eco_driver.nodes.params import config_path, declare
from eco_sim.executor import stop_signal


ENGINE_WORDS = {0: "STALLED (k: key)", 1: "", 2: "stop-start: off", 3: "cranking"}
"""Dashboard engine_state -> what the status line says (nothing while the engine runs)."""


def _status(cmd, single: bool, watchdog: bool, dash=None) -> str:
    mode = "single-pedal" if single else "pedals"
    gear = "N" if cmd.gear == 0 else str(cmd.gear)
    wd = "  WATCHDOG: brake" if watchdog else ""
    car = ""
    if dash is not None:        # what the sim's /dashboard says: shift advice, engine, cut-off
        rec = int(dash.recommended_gear)
        shift = "" if rec == cmd.gear or rec == 0 or cmd.gear == 0 else \
            (f"  shift up -> {rec}" if rec > cmd.gear else f"  shift down -> {rec}")
        engine = ENGINE_WORDS.get(int(dash.engine_state), "")
        car = (f"  {dash.speed_km_h:5.1f} km/h {dash.engine_speed_rpm:5.0f} rpm"
               f"{'  fuel cut' if dash.fuel_cut_active else ''}{shift}"
               f"{'  ENGINE ' + engine if engine else ''}")
    return f"\rthrottle {cmd.throttle:4.2f}  brake {cmd.brake:4.2f}  gear {gear}  [{mode}]{wd}{car}   "


def main(args=None) -> int:
    import rclpy
    from eco_msgs.msg import Dashboard, PedalDemand
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    if not os.isatty(sys.stdin.fileno()):
        print("eco-keyboard: standard input is not a terminal; run it in a terminal "
              "(it reads keys in raw mode)", file=sys.stderr)
        return 2
    init_ros(args)
    node = Node("eco_keyboard_teleop")
    profile_file = declare(node, "profile", "config/drivers/keyboard.yaml",
                           "keyboard profile YAML (eco_driver.keyboard.KeyboardProfile)")
    rate = declare(node, "publish_rate_hz", 20.0, "command rate [Hz]", low=0.1, high=1000.0)
    profile = load_keyboard_profile(config_path(profile_file))
    clock = SimClock(node)
    watchdog = Watchdog(int(profile.watchdog_timeout_s * NS_PER_S), profile.watchdog_brake)
    clock.on_time(watchdog.start)
    pub = node.create_publisher(PedalDemand, in_namespace(PEDAL_DEMAND_TOPIC), COMMAND_QOS)
    dash = []
    def on_dashboard(msg):      # keep the newest
        dash[:] = [msg]
    node.create_subscription(Dashboard, "dashboard", on_dashboard, 10)
    executor = SingleThreadedExecutor()
    executor.add_node(node)

    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    out = sys.stdout
    driver = KeyboardDriver(profile, time.monotonic_ns())
    period_ns = int(NS_PER_S / rate)
    try:
        tty.setraw(fd)
        out.write(help_text(profile).replace("\n", "\r\n") + "\r\n")
        out.flush()
        next_pub = time.monotonic_ns()
        while rclpy.ok() and not driver.quit and not stop_signal.requested():
            executor.spin_once(timeout_sec=0)
            ready, _, _ = select.select([fd], [], [], 0.01)
            now = time.monotonic_ns()
            if ready:
                data = os.read(fd, 64).decode("utf-8", errors="ignore")
                if not data:                              # the terminal went away
                    break
                for key in split_keys(data):
                    driver.press(key, now)
                watchdog.feed(clock.now_ns())
                if driver.help_requested:
                    driver.help_requested = False
                    out.write("\r\n" + help_text(profile).replace("\n", "\r\n") + "\r\n")
            if now >= next_pub or ready:
                t = clock.now_ns()
                cmd = driver.command(now)
                tripped = watchdog.expired(t)
                cmd = watchdog.apply(cmd, t)
                pub.publish(pedal_demand(cmd, clock.step, t))
                out.write(_status(cmd, driver.single_pedal, tripped, dash[0] if dash else None))
                out.flush()
                next_pub = now + period_ns
    except KeyboardInterrupt:       # a second signal
        pass
    finally:
        stop_signal.ignore()
        try:
            stop = driver.command(time.monotonic_ns()).safe_stop()
            pub.publish(pedal_demand(stop, clock.step, clock.now_ns()))
            flush_publisher(node, pub)
        finally:
            termios.tcsetattr(fd, termios.TCSADRAIN, saved)
            out.write("\r\neco-keyboard: sent zero throttle, full brake; bye\r\n")
            out.flush()
            executor.remove_node(node)
            node.destroy_node()
            if rclpy.ok():
                rclpy.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
