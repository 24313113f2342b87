"""eco_msgs over DDS: two nodes in two rclpy contexts (two DDS participants), and the round-trip
console script in two processes. Every wait is bounded."""

import os
import shutil
import subprocess
import sys
import time

import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

WAIT_S = 15.0
QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _spin_until(executors, done, timeout_s=WAIT_S):
    deadline = time.monotonic() + timeout_s
    while not done():
        if time.monotonic() > deadline:
            return False
        for executor in executors:
            executor.spin_once(timeout_sec=0.02)
    return True


@pytest.fixture
def two_nodes():
    """Two nodes, each in its own context and executor; torn down in finally."""
    made = []
    try:
        for name in ("eco_test_sender", "eco_test_receiver"):
            context = rclpy.Context()
            rclpy.init(context=context)
            node = rclpy.create_node(name, context=context)
            executor = SingleThreadedExecutor(context=context)
            executor.add_node(node)
            made.append((context, node, executor))
        yield [(node, executor) for _, node, executor in made]
    finally:
        for context, node, executor in made:
            executor.shutdown()
            node.destroy_node()
            rclpy.shutdown(context=context)


def test_pedal_demand_crosses_dds(two_nodes, fill):
    from eco_msgs.msg import PedalDemand

    (sender, sender_exec), (receiver, receiver_exec) = two_nodes
    topic = "/eco_test/pedal_demand"
    received = []
    receiver.create_subscription(PedalDemand, topic, received.append, QOS)
    pub = sender.create_publisher(PedalDemand, topic, QOS)
    executors = [sender_exec, receiver_exec]
    assert _spin_until(executors, lambda: pub.get_subscription_count() == 1), "no DDS match"

    sent = [fill(PedalDemand(), seed=s) for s in (1, 2, 3)]
    for msg in sent:
        pub.publish(msg)
    assert _spin_until(executors, lambda: len(received) == len(sent)), \
        f"received {len(received)} of {len(sent)} within {WAIT_S} s"
    assert received == sent


def test_step_service_crosses_dds(two_nodes):
    from eco_msgs.srv import StepSim

    (server, server_exec), (client_node, client_exec) = two_nodes

    def handle(request, response):
        response.success = True
        response.message = f"stepped {request.steps}"
        response.step = 100 + request.steps
        response.stamp.sec, response.stamp.nanosec = 1, 250_000_000
        return response

    server.create_service(StepSim, "/eco_test/step", handle)
    client = client_node.create_client(StepSim, "/eco_test/step")
    executors = [server_exec, client_exec]
    assert _spin_until(executors, client.service_is_ready), "service not discovered"
    future = client.call_async(StepSim.Request(steps=7))
    assert _spin_until(executors, future.done), "no service response"
    response = future.result()
    assert (response.success, response.message, response.step) == (True, "stepped 7", 107)
    assert (response.stamp.sec, response.stamp.nanosec) == (1, 250_000_000)


def test_no_cross_talk_between_domains(fill):
    """A node in another domain does not see the test domain's publisher."""
    from eco_msgs.msg import PedalDemand

    ours = int(os.environ["ROS_DOMAIN_ID"])
    other_domain = ours % 100 + 1
    contexts = []
    try:
        nodes = []
        for name, domain in (("eco_test_pub", ours), ("eco_test_other", other_domain)):
            context = rclpy.Context()
            rclpy.init(context=context, domain_id=domain)
            contexts.append(context)
            nodes.append(rclpy.create_node(name, context=context))
        pub = nodes[0].create_publisher(PedalDemand, "/eco_test/isolated", QOS)
        received = []
        nodes[1].create_subscription(PedalDemand, "/eco_test/isolated", received.append, QOS)
        executors = [SingleThreadedExecutor(context=c) for c in contexts]
        for executor, node in zip(executors, nodes):
            executor.add_node(node)
        pub.publish(fill(PedalDemand()))
        # Discovery on one host takes well under a second; give it three.
        assert not _spin_until(executors, lambda: pub.get_subscription_count() > 0 or received,
                               timeout_s=3.0)
        for executor in executors:
            executor.shutdown()
        for node in nodes:
            node.destroy_node()
    finally:
        for context in contexts:
            rclpy.shutdown(context=context)


def test_roundtrip_console_script():
    """`make run`'s program: talker and echo in two processes, every message comes back."""
    exe = shutil.which("eco-sim-roundtrip")
    assert exe, "eco-sim-roundtrip is not on PATH (source env.sh, or run make test)"
    proc = subprocess.run([exe, "--count", "4", "--timeout", "20"], capture_output=True,
                          text=True, timeout=90, stdin=subprocess.DEVNULL)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.count("echo: received PedalDemand") == 4
    assert proc.stdout.count("identical") == 4
    assert f"ROS_DOMAIN_ID={os.environ['ROS_DOMAIN_ID']}" in proc.stdout
    assert "roundtrip: OK, 4 eco_msgs/PedalDemand messages" in proc.stdout


def test_roundtrip_rejects_bad_arguments():
    proc = subprocess.run([sys.executable, "-m", "eco_sim.roundtrip", "--count", "0"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "--count must be at least 1, got 0" in proc.stderr
