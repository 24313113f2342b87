"""SIGINT and SIGTERM end a driver node even when they land in a finalizer.

A signal handler that raises ``KeyboardInterrupt`` loses it when the main thread is inside a
``__del__`` (Python prints "Exception ignored" and goes on): the node then never ends. That is
what left eco-joy running after SIGINT in a loaded CI run. The node below spends most of its
time in a finalizer, so with a raising handler nearly every signal is lost there; with the stop
flag of ``eco_sim.executor.stop_signal`` every one ends the node.
"""
import importlib.util
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

_spec = importlib.util.spec_from_file_location("driver_rosproc", Path(__file__).with_name("rosproc.py"))
rosproc = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(rosproc)

NODE = r'''
import sys, time
from rclpy.node import Node
from eco_driver.nodes.common import init_ros, spin

class Slow:
    def __del__(self):                 # 20 ms of every 21 ms are spent here
        t = time.monotonic()
        while time.monotonic() - t < 0.02:
            pass

init_ros()
node = Node("stop_signal_under_test")
node.create_timer(0.001, lambda: Slow())
if sys.argv[1] == "block":             # a callback that does not return for 60 s
    node.create_timer(0.01, lambda: time.sleep(60))
print("spinning", flush=True)
code = spin(node, on_exit=lambda: print("tore down", flush=True))
sys.exit(code)
'''


def _start(mode: str) -> subprocess.Popen:
    proc = subprocess.Popen([sys.executable, "-c", NODE, mode], env=rosproc.env(), cwd=rosproc.ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "spinning", proc.stderr.read()[-2000:]
    return proc


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGINT, signal.SIGTERM],
                         ids=["SIGINT", "SIGTERM", "SIGINT-again", "SIGTERM-again"])
def test_a_signal_in_a_finalizer_still_ends_the_node(sig):
    proc = _start("spin")
    time.sleep(0.3)                    # several finalizers have run
    code, out, err = rosproc.stop(proc, sig, timeout=20)
    assert code == 0, err[-2000:]
    assert "tore down" in out
    assert "Traceback" not in err and "Exception ignored" not in err, err[-2000:]


def test_a_second_signal_ends_a_node_whose_callback_blocks():
    """The first signal is a request the loop reads between callbacks; a callback that never
    returns would hold it off, so a second signal raises KeyboardInterrupt (a person's way out)."""
    proc = _start("block")
    time.sleep(0.5)                    # the blocking callback has started
    proc.send_signal(signal.SIGINT)
    time.sleep(0.5)
    assert proc.poll() is None, "the first signal only asks"
    code, out, err = rosproc.stop(proc, signal.SIGINT, timeout=20)
    assert code == 0, err[-2000:]
    assert "tore down" in out
