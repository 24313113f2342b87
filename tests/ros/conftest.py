"""ROS tests: every simulator runs in a process of its own (real DDS, private domain, bounded waits).

Helpers start ``python -m eco_sim.executor.cli`` and helper nodes from ``tests/ros/helpers`` with
the source tree on PYTHONPATH; every wait has a timeout, and every process started is stopped in
``finally``.
"""

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests import stopping

REPO = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent
CONFIG = REPO / "config" / "ros" / "eco_sim.yaml"
SHORT = HERE / "scenarios" / "short_pull_away.yaml"


def env() -> dict:
    e = dict(os.environ)
    paths = [str(REPO / "ros_ws" / "src" / "eco_sim"), str(REPO / "ros_ws" / "src" / "eco_driver"),
             str(REPO)]
    e["PYTHONPATH"] = os.pathsep.join(paths + [e.get("PYTHONPATH", "")])
    e["PYTHONUNBUFFERED"] = "1"
    e["PYTHONFAULTHANDLER"] = "1"      # SIGABRT prints every thread's stack (see finish)
    return e


def start_sim(*args, summary: Path | None = None):
    args = [str(a) for a in args]
    ros_args = []
    if "--ros-args" in args:                  # they come last, after --summary
        i = args.index("--ros-args")
        args, ros_args = args[:i], args[i:]
    cmd = [sys.executable, "-m", "eco_sim.executor.cli", "--config", str(CONFIG), *args]
    if summary is not None:
        cmd += ["--summary", str(summary)]
    cmd += ros_args
    return subprocess.Popen(cmd, env=env(), cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def start_helper(name: str, *args):
    cmd = [sys.executable, str(HERE / "helpers" / f"{name}.py"), *map(str, args)]
    return subprocess.Popen(cmd, env=env(), cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def finish(proc, timeout: float):
    """Wait for ``proc`` (bounded; if it overruns, fail with its stacks). Returns (returncode,
    output)."""
    out, _ = stopping.finish(proc, timeout)
    return proc.returncode, out


def stop(proc):
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()


def sim_run(tmp_path: Path, *args, name="run", timeout=60.0):
    """Run a sim with ``args`` and a summary to its end (bounded). Returns (exit code, output,
    the summary or None)."""
    summary = tmp_path / f"{name}.json"
    proc = start_sim(*args, summary=summary)
    try:
        code, out = finish(proc, timeout)
    finally:
        stop(proc)
    return code, out, json.loads(summary.read_text()) if summary.is_file() else None


def run_sim(tmp_path: Path, *args, name="run", timeout=60.0) -> dict:
    code, out, summary = sim_run(tmp_path, *args, name=name, timeout=timeout)
    assert code == 0, out
    return summary


def run_sim_with_helper(tmp_path: Path, helper: tuple, *args, name="run", timeout=60.0):
    """Start helper node ``helper`` (its name, then its arguments), then :func:`sim_run` with
    ``args``; the helper is stopped after the sim. Returns (exit code, output, summary)."""
    ctl = start_helper(*helper)
    try:
        return sim_run(tmp_path, *args, name=name, timeout=timeout)
    finally:
        stop(ctl)


def headless_rows_sha256(scenario_path, steps) -> tuple[str, dict]:
    """The headless core run's digest of the signal rows at ``steps`` (as the executor's
    summary computes it) and its final signals (repr)."""
    import hashlib

    from eco_sim.config.scenario import load_scenario
    from eco_sim.scenario.runner import build_simulation
    sim, ctx = build_simulation(load_scenario(scenario_path))
    names = sim.diagram.signal_names
    order = sorted(range(len(names)), key=lambda i: names[i])
    h = hashlib.sha256()
    for step in sorted(steps):
        sim.advance(ctx, step - ctx.step)
        h.update(repr((step, [ctx.signals[i] for i in order])).encode())
    return h.hexdigest(), {n: repr(v) for n, v in zip(names, ctx.signals)}


def without(topics: dict, *names) -> dict:
    return {t: v for t, v in topics.items() if t not in names}


@pytest.fixture
def rt():
    """These helpers (start_sim, run_sim, start_helper, finish, stop, ...) as one namespace."""
    return sys.modules[__name__]


@pytest.fixture(scope="module")
def idle_run(tmp_path_factory):
    """One idle run of the short scenario with digests: the reference of the identity tests."""
    tmp = tmp_path_factory.mktemp("idle")
    return run_sim(tmp, "--scenario", SHORT, "--digest", name="idle")


SERVICE_WAIT_S = 20.0


@pytest.fixture
def client():
    """A node of the test's own (own rclpy context) with ``node.spin(timeout)``."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node("test_services_client", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    node.spin = lambda timeout: ex.spin_once(timeout_sec=timeout)
    try:
        yield node
    finally:
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)


QUERIES = ("get_state", "get_parameters", "list_parameters", "describe_parameters")
"""Services whose request may be sent again (they change nothing)."""
RESEND_S = 2.0


def call(node, srv_type, name, wait_s: float = SERVICE_WAIT_S, **fields):
    """Call service ``name`` and return its response; fails if it does not answer in time.

    A query (QUERIES) is sent again every RESEND_S without an answer: DDS discovery of a new
    client's response reader can lag its request (under load), and the response is then lost."""
    cli = node.create_client(srv_type, name)
    try:
        assert cli.wait_for_service(timeout_sec=wait_s), f"{name} not available"
        request = srv_type.Request(**fields)
        fut = cli.call_async(request)
        deadline = time.monotonic() + wait_s
        sent = time.monotonic()
        while not fut.done() and time.monotonic() < deadline:
            node.spin(0.05)
            if name.rsplit("/", 1)[-1] in QUERIES and time.monotonic() - sent > RESEND_S \
                    and not fut.done():
                fut = cli.call_async(request)
                sent = time.monotonic()
        assert fut.done(), f"{name} did not answer within {wait_s} s"
        return fut.result()
    finally:
        node.destroy_client(cli)


def wait_until(node, predicate, timeout_s: float, what: str) -> None:
    """Spin ``node`` until ``predicate()`` holds (bounded)."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        assert time.monotonic() < deadline, f"timed out after {timeout_s} s waiting for {what}"
        node.spin(0.05)


SIM_DEMAND_READER = "/eco_sim/driver"
"""The node of the sim's /driver/pedal_demand subscription."""


def wait_for_the_sims_demand_reader(spin_once, node, pub, timeout: float = 30.0) -> None:
    """Wait until ``pub`` (a demand publisher of the test's ``node``) is matched by the sim's
    subscription, and fail at once, naming it, if another reader of the topic is on the graph: a
    demand published when only that one had matched would be lost to the sim (an in-process
    replay of an earlier test left such a reader until garbage collection). ``spin_once(s)``
    spins the test's executor."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        readers = {f"{i.node_namespace.rstrip('/')}/{i.node_name}"
                   for i in node.get_subscriptions_info_by_topic(pub.topic_name)}
        known = {r for r in readers if "_UNKNOWN_" not in r}
        if known - {SIM_DEMAND_READER}:
            pytest.fail(f"readers of {pub.topic_name} that are not the sim's: "
                        f"{sorted(known - {SIM_DEMAND_READER})}")
        if SIM_DEMAND_READER in known and known == readers and pub.get_subscription_count() >= 1:
            return
        spin_once(0.02)
    pytest.fail(f"the sim's {SIM_DEMAND_READER} did not match the demand publisher in {timeout} s")
