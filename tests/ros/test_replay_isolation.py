"""An in-process replay (the one ``eco-bag verify`` runs, ``eco_sim.executor.cli.build_replay``)
leaves nothing on the ROS graph once its nodes are destroyed, and, in the context verify gives it
(``replay_context``), is never on the caller's domain at all: its /clock and state publications
reach no sim, recorder or teleop, and no teleop's demand reaches it.

Observed from a second rclpy context of this process (the ``client`` node), on the test domain
(real DDS).
"""

import time

import rclpy

from eco_sim.config.scenario import load_scenario
from eco_sim.executor.cli import build_replay, replay_context

from .conftest import CONFIG, SHORT

WAIT_S = 15.0


def demand_readers(node) -> list[str]:
    return sorted(f"{i.node_namespace.rstrip('/')}/{i.node_name}"
                  for i in node.get_subscriptions_info_by_topic("/driver/pedal_demand"))


def clock_writers(node) -> list[str]:
    return sorted(f"{i.node_namespace.rstrip('/')}/{i.node_name}"
                  for i in node.get_publishers_info_by_topic("/clock"))


def until(cond, timeout=WAIT_S) -> bool:
    deadline = time.monotonic() + timeout
    while not cond() and time.monotonic() < deadline:
        time.sleep(0.05)
    return cond()


def replay(context):
    nodes = []
    ex = build_replay(load_scenario(SHORT, []), CONFIG, context=context, digest=None, nodes=nodes)
    return ex, nodes


def close(context, nodes):
    for n in reversed(nodes):
        n.destroy_node()
    rclpy.shutdown(context=context)


def test_a_destroyed_replay_leaves_no_demand_reader_behind(client):
    """The replay's demand subscription (taken directly, kept out of the ROS executor) is
    destroyed with its node, and every node with its entities: before, they outlived
    ``destroy_node``, and with them the context's DDS participant, whose demand reader a teleop
    (or a test's demand publisher) on the domain then matched."""
    context = rclpy.Context()
    rclpy.init(args=["test-replay", "--ros-args", "--params-file", str(CONFIG)], context=context)
    ex, nodes = replay(context)
    sub = ex.driver.subscription
    try:
        ex.advance(10)
        ex.publish_state()
        assert until(lambda: "/driver" in demand_readers(client)), demand_readers(client)
    finally:
        close(context, nodes)
    assert ex.driver.subscription is None and sub.handle.pointer == 0      # destroyed
    # every node has gone: a component's publishers list once hid rclpy's own (the node's
    # /parameter_events writer), which then kept the node alive
    assert until(lambda: demand_readers(client) == [] and
                 client.get_node_names() == ["test_services_client"]), client.get_node_names()


def test_verify_s_replay_is_not_on_the_domain(client):
    context = replay_context(["test-replay", "--ros-args", "--params-file", str(CONFIG)])
    ex, nodes = replay(context)
    try:
        seen = []
        for _ in range(10):                 # 1 s of the replay publishing /clock and the state
            ex.advance(10)
            ex.publish_state()
            seen += demand_readers(client) + clock_writers(client)
            time.sleep(0.1)
        assert ex.ctx.step == 100
    finally:
        close(context, nodes)
    assert seen == []
    assert client.get_node_names() == ["test_services_client"]
