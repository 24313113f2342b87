"""``eco-sim sim`` / ``ros2 run eco_sim sim``: every component in one process on one sim clock.

::

    sim --config config/ros/eco_sim.yaml [--scenario config/scenarios/pull_away_flat.yaml]
        [--realtime [FACTOR]] [--duration S] [--lockstep] [--external-driver] [--paused]
        [--publish-period S] [--wait-for TOPIC] [--summary out.json] [--digest] [--ros-args ...]

``--config``: a ROS params YAML (node sections ``eco_sim`` and one per component of
:data:`eco_sim.description.VEHICLE`: ``controller``, ``engine``, ``drivetrain``, ``wheel``,
``vehicle``, ``road``, ``accessory``; or ``/**``), read and checked by the sim itself
(:func:`eco_sim.executor.params_file.check`, as are ``-p``/``--params-file`` items of
``--ros-args``); the nodes get its values as typed parameter overrides. Relative paths in it
(``engine.map_file``) are relative to its folder.

``--scenario``: the scenario's vehicle, road, initial state (wheel speed and clutch lock
included), step and duration are used — the very
values its headless run (``eco_sim.scenario.runner.run_scenario``) uses — and they override the
component parameters of ``--config`` (so the ROS run equals the headless run to the last bit). The
scenario's own schedule driver drives, unless ``--external-driver`` or ``--lockstep``: then the
pedals come from ``/driver/pedal_demand``. Without ``--scenario`` the vehicle and road are the
params file's and the driver is external.

``--realtime [FACTOR]``: pace at FACTOR sim seconds per wall second (default 1). ``--duration``:
sim seconds to run (default: the scenario's, else ``duration_s``; 0 = until Ctrl-C).
``--lockstep``: wait for an external controller each control period (``--lockstep-period S``: its
length in sim seconds, a whole number of steps, default 0.1; ``--max-misses N``: end the run at N
misses, exit status 3). ``--set KEY=VALUE`` (repeatable, with
``--scenario``): override a scenario field, as ``eco-sim run --set`` does (``duration_s=120``).
``--paused``: start paused.

At start the sim publishes its run configuration once on ``/eco_sim/config`` (std_msgs/String,
YAML, transient local, depth 1: scenario files and overrides, params file, executor settings,
package versions, git revision, sha256; :mod:`eco_sim.executor.run_config`), which ``eco-record``
records and ``eco-bag verify`` re-simulates from.
``--stop-at-position M``: end the run, as at its duration (last state published, subscribers'
acknowledgements awaited, summary written), at the first publication where the vehicle's
``body.position_m`` is at least M [m]: a game level's finish line (recorded in /eco_sim/config's
executor settings as ``stop_at_position_m``).
``--wait-for TOPIC``: before step 0 wait up to 10 s (``--wait-for-timeout S``) for a subscriber on TOPIC (so a separate
process, e.g. ``dashboard_summary``, sees the whole drive), then up to 5 s until the first publication is acknowledged. ``--summary PATH``: write the final step, every signal, the counters and the real-time overruns (sim time and lag of each) as JSON; with ``--digest``
also SHA-256 digests of every published message (the determinism tests use this).

``--config`` and ``--scenario`` paths that do not exist as given are taken relative to the
repository root (ECO_SIM_ROOT), so the README's commands work from any folder. ``--ros-args -r
__ns:=/car1`` puts every topic and service under ``/car1`` and the nodes under ``/car1/eco_sim``
(the sim applies the namespace itself; the params file's sections stay keyed by node name).

SIGINT (Ctrl-C) and SIGTERM end a run the same way: the loop stops at the next step boundary, the
last state is published, ``--summary`` is written and the sim exits 0 within a second.

One simulator per domain: each sim announces itself on ``/eco_sim/presence`` (run id, start
time; :mod:`eco_sim.executor.presence`). Before step 0 it refuses to start (exit 2) if a sim that
started before it is on its ROS domain, or a publisher of ``/clock`` that announces nothing (a bag
player); a sim that started after it, or any other sim heard later, is logged as an error and
counted in ``/diagnostics`` (``other_simulators``; ``other_clock_publishers`` from the graph).
Each run carries a ``run_id`` (random, in ``/eco_sim/config`` and the announcement; not part of
the configuration's ``sha256``), so a recorder can tell two sources apart.

Exit status: 0 when the run ends (duration reached, Ctrl-C or SIGTERM), 2 on a configuration error
(the params file and `-p` values are checked before rclpy reads them: file:line, unknown keys with
"did you mean", types, ranges) or another simulator on the domain, 3 when a lockstep run ended at
``lockstep_max_misses``, 1 when the simulation cannot go on (a `SimulationError`, printed).
"""

from __future__ import annotations

import argparse
import os
import sys
import threading

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.parameter import Parameter

from eco_sim import description
from eco_sim.config.scenario import seconds_to_ns
from eco_sim.errors import EcoSimError
from eco_sim.executor.executor import (EXIT_TOO_MANY_MISSES, DeterministicExecutor, Digest,
                                       OtherSimulatorError)
from eco_sim.executor.settings import SimSettings, declare_settings
from eco_sim.executor import stop_signal
from eco_sim.models.parameters import RoadParams, VehicleParams
from eco_sim.models.vehicle import DriverInputBlock

SIM_NODE = "eco_sim"
COMPONENTS_NAMESPACE = "eco_sim"
"""The components' nodes live in <ns>/eco_sim (/eco_sim/engine, /eco_sim/controller, ...), so a
student's node named ``controller`` or ``driver`` does not collide with the sim's."""


def split_namespace(ros_args: list[str]) -> tuple[str, list[str]]:
    """``(namespace, the other ROS arguments)`` of ``-r __ns:=/car1`` (or ``--remap``). The sim
    applies the namespace itself: every topic and service goes under it (``/car1/dashboard``,
    ``/car1/eco_sim/reset``) and its nodes under ``/car1/eco_sim``; "" when none is given."""
    ns, rest, i = "", [], 0
    while i < len(ros_args):
        a = ros_args[i]
        if a in ("-r", "--remap") and i + 1 < len(ros_args) and \
                ros_args[i + 1].startswith("__ns:="):
            ns = ros_args[i + 1][len("__ns:="):]
            i += 2
            continue
        rest.append(a)
        i += 1
    ns = "/" + ns.strip("/") if ns.strip("/") else ""
    return ns, rest


def component_subsystems():
    """The subsystems that run as component nodes (:func:`eco_sim.description.components`)."""
    return description.components()


def create_components(defaults, overrides: bool, nodes: list, *, context=None,
                      params=None, where=None, ignored=None, config=None) -> list:
    """One :class:`~eco_sim.nodes.component.Component` per component subsystem, each appended to
    ``nodes`` as soon as it exists (so the caller destroys it whatever fails); ``params(node)``:
    the parameter overrides of the params file for that node; ``overrides``: the ``defaults`` (a
    scenario's values) override those (and each params-file value they replace that differs is
    appended to ``ignored``, given the params file ``config``); ``where``: the nodes' namespace
    and topic prefix."""
    from eco_sim.nodes.component import Component
    out = []
    for sub in component_subsystems():
        mine = {sec: defaults[sec] for sec in sub.sections}
        over = list(params(sub.node)) if params is not None else []
        if overrides:
            theirs = scenario_overrides(mine)
            if ignored is not None and config is not None:
                ignored += ignored_params_file_values(config, theirs)
            over += theirs
        c = Component(sub, defaults, context=context, parameter_overrides=over or None,
                      **(where or {}))
        nodes.append(c)
        out.append(c)
    return out


def repo_path(path: str) -> str:
    """``path`` as given if it exists (or is absolute), else relative to the repository root
    (ECO_SIM_ROOT), so ``sim --config config/ros/eco_sim.yaml`` works from any folder."""
    from eco_sim.executor.run_config import repo_root
    if os.path.exists(path) or os.path.isabs(path):
        return path
    candidate = os.path.join(str(repo_root()), path)
    return candidate if os.path.exists(candidate) else path


def parse_args(argv):
    p = argparse.ArgumentParser(prog="sim", description="Eco Sim: all components on one "
                                "deterministic executor with a fixed sim clock.")
    p.add_argument("--config", required=True, help="ROS params YAML (config/ros/*.yaml)")
    p.add_argument("--scenario", help="scenario YAML (config/scenarios/*.yaml)")
    p.add_argument("--vehicle", metavar="PRESET",
                   help="drive the scenario with config/vehicles/PRESET.yaml (report, hatchback, ...)")
    p.add_argument("--realtime", nargs="?", const=1.0, type=float, metavar="FACTOR",
                   help="pace at FACTOR x real time (default 1)")
    p.add_argument("--duration", type=float, metavar="S", help="sim seconds to run (0: forever)")
    p.add_argument("--lockstep", action="store_true", help="lockstep with an external controller")
    p.add_argument("--external-driver", action="store_true",
                   help="with --scenario: pedals from /driver/pedal_demand, not the schedules")
    p.add_argument("--paused", action="store_true", help="start paused")
    p.add_argument("--publish-period", type=float, metavar="S",
                   help="DDS publication period in sim seconds (0: every step)")
    p.add_argument("--lockstep-timeout", type=float, metavar="S",
                   help="wall-clock wait for a command before a miss (lockstep_timeout_s)")
    p.add_argument("--lockstep-period", type=float, metavar="S",
                   help="lockstep control period in sim seconds (a whole number of steps; "
                        "default: lockstep_period_s, 0.1 s)")
    p.add_argument("--max-misses", type=int, metavar="N",
                   help="end a lockstep run at N misses, exit status 3 (lockstep_max_misses; "
                        "0 = never)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="with --scenario: override a scenario field (e.g. duration_s=120)")
    p.add_argument("--miss-policy", choices=("hold", "brake"))
    p.add_argument("--wait-for", metavar="TOPIC", action="append", default=[],
                   help="before step 0, wait (up to 10 s) for a subscriber on TOPIC (repeatable)")
    p.add_argument("--wait-for-timeout", type=float, default=10.0, metavar="S",
                   help="the longest --wait-for waits, in wall seconds (default 10)")
    p.add_argument("--stop-at-position", type=float, metavar="M",
                   help="end the run (as at its duration) at the first publication where the "
                        "vehicle's position is at least M metres (a finish line)")
    p.add_argument("--summary", metavar="PATH", help="write the final state as JSON")
    p.add_argument("--digest", action="store_true", help="digest every published message")
    p.add_argument("--digest-messages", action="store_true",
                   help="also keep one hash per message in the summary")
    return p.parse_args(argv)


def scenario_overrides(sections: dict) -> list[Parameter]:
    """ROS parameter overrides ``section.field`` for every parameter of the given model sections
    (``{"engine": EngineParams, ...}``: a scenario's values), path parameters made absolute; a
    component created with them has the scenario's values whatever the params file says."""
    out = []
    for section, obj in sections.items():
        import dataclasses
        for f in dataclasses.fields(obj):
            if not (f.init and "unit" in f.metadata):
                continue
            v = getattr(obj, f.name)
            if isinstance(v, tuple):
                v = [float(x) for x in v]
            if f.metadata["unit"] == "path":
                v = os.path.abspath(v)
            out.append(Parameter(f"{section}.{f.name}", value=v))
    return out


_overrides = scenario_overrides     # the former private name


def model_sections(scenario) -> dict:
    """{section: parameters} of a scenario's vehicle and road, as the components take them."""
    return _sections(scenario.vehicle, scenario.road)


def _sections(vehicle, road) -> dict:
    defaults = {f: getattr(vehicle, f) for f in description.vehicle_sections()}
    defaults["road"] = road
    return defaults


def ignored_params_file_values(params_path: str, overrides: list) -> list[str]:
    """With ``--scenario``: the component values of the params file that the scenario's replace
    and that differ from them (``"body.mass_kg: 900.0 (scenario: 1500.0)"``), so the sim can say
    so instead of ignoring them silently. Paths are compared resolved."""
    import yaml

    try:
        with open(params_path) as f:
            doc = yaml.safe_load(f) or {}
    except (OSError, yaml.YAMLError):
        return []           # rclpy reports a broken params file itself
    base = os.path.dirname(os.path.abspath(params_path))
    given = {}
    for node_name, body in doc.items() if isinstance(doc, dict) else ():
        params = (body or {}).get("ros__parameters") if isinstance(body, dict) else None
        if node_name == SIM_NODE or not isinstance(params, dict):
            continue
        for section, fields in params.items():
            if isinstance(fields, dict):
                for name, value in fields.items():
                    given[f"{section}.{name}"] = value
    out = []
    for p in overrides:
        if p.name not in given:
            continue
        mine, theirs = given[p.name], p.value
        if isinstance(theirs, str) and os.path.isabs(theirs) and isinstance(mine, str):
            same = os.path.abspath(os.path.join(base, mine)) == theirs
        elif isinstance(theirs, list):
            same = isinstance(mine, list) and [float(x) for x in mine] == theirs
        elif isinstance(theirs, (int, float)) and not isinstance(theirs, bool):
            same = isinstance(mine, (int, float)) and float(mine) == float(theirs)
        else:
            same = mine == theirs
        if not same:
            out.append(f"{p.name}: {mine!r} (scenario: {theirs!r})")
    return out


_REPLAY_INIT_LOCK = threading.Lock()


def replay_context(args: list[str]):
    """An initialised rclpy Context for an in-process replay (``eco-bag verify``): its DDS
    participant discovers no other process (``ROS_AUTOMATIC_DISCOVERY_RANGE=OFF`` while rcl reads
    it, at init), so the replay's publications (/clock, the state topics) never reach a sim, a
    recorder or a teleop on the caller's domain, and no publisher there reaches the replay's
    demand subscription. ``args``: rcl arguments (``["verify", "--ros-args", ...]``). Shut it
    down when done.

    The variable is the only way rclpy (Jazzy) takes a discovery range: it is set for the moment of
    the init, under a lock (replays in several threads, as eco-game's scoring, take turns)."""
    import rclpy
    key = "ROS_AUTOMATIC_DISCOVERY_RANGE"
    with _REPLAY_INIT_LOCK:
        before = os.environ.get(key)
        os.environ[key] = "OFF"
        try:
            context = rclpy.Context()
            rclpy.init(args=args, context=context)
        finally:
            if before is None:
                del os.environ[key]
            else:
                os.environ[key] = before
    return context


def build_replay(scenario, params_file, *, context, digest, nodes: list) -> DeterministicExecutor:
    """An executor for re-simulating a recorded run in-process (``eco-bag verify``).

    ``scenario``: the loaded scenario (its vehicle, road, step and duration); ``params_file``:
    the ROS params YAML of the run (the ``eco_sim`` section's settings; relative paths resolved
    from its folder); ``context``: an initialised rclpy Context of the caller's (the nodes are
    created in it, so a replay never touches the global context); ``digest``: the publish hook,
    called as ``digest(topic, msg)`` for every publication; ``nodes``: every node created is
    appended at once, so the caller destroys them in ``finally`` whatever fails.

    The driver is external (a :class:`~eco_sim.models.vehicle.DriverInputBlock` starting in the
    scenario's initial gear), as in a lockstep or external-driver run; drive it with
    :meth:`DeterministicExecutor.apply_driver_state`, :meth:`~DeterministicExecutor.advance` and
    :meth:`~DeterministicExecutor.publish_state`, not with ``run``.
    """
    from eco_sim.nodes.driver import DriverNode

    node = rclpy.create_node(SIM_NODE + "_replay", context=context)
    nodes.append(node)
    declare_settings(node)
    components = create_components(model_sections(scenario), True, nodes, context=context)
    gear = next(c for c in components if "gearbox" in c.sections) \
        .get_parameter("gearbox.initial_gear").value
    driver = DriverNode(DriverInputBlock("driver", gear=gear), context=context)
    nodes.append(driver)
    settings = SimSettings.from_node(node, step_ns=scenario.step_ns, substeps=scenario.substeps,
                                     duration_s=scenario.duration_s)
    return DeterministicExecutor(node, components + [driver], driver, settings,
                                 base_dir=os.path.dirname(os.path.abspath(params_file)),
                                 external=True, digest=digest, initial=scenario.initial,
                                 announce=False)


def sim_main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = []
    if "--ros-args" in argv:
        i = argv.index("--ros-args")
        argv, ros_args = argv[:i], argv[i + 1:]
    args = parse_args(argv)
    namespace, ros_args = split_namespace(ros_args)
    args.config = repo_path(args.config)
    if args.scenario:
        args.scenario = repo_path(args.scenario)
    if args.vehicle:
        from eco_sim.validation.cycles import preset_path
        try:
            vehicle_file = preset_path(args.vehicle)
        except (ValueError, FileNotFoundError) as e:
            print(f"sim: --vehicle: {e}", file=sys.stderr)
            return 2
        if not args.scenario:
            print("sim: --vehicle needs --scenario", file=sys.stderr)
            return 2
        # before the user's --set, which keeps the last word; the preset's own start speed
        args.overrides = [f"vehicle={vehicle_file}", "initial.engine_speed_rad_s=null",
                          *args.overrides]
    if args.overrides and not args.scenario:
        print("sim: --set needs --scenario", file=sys.stderr)
        return 2
    if not os.path.isfile(args.config):
        print(f"sim: --config {args.config}: no such file", file=sys.stderr)
        return 2
    scenario = None
    if args.scenario:
        from eco_sim.config.scenario import load_scenario
        try:
            scenario = load_scenario(args.scenario, args.overrides)
        except EcoSimError as e:
            print(f"sim: {e}", file=sys.stderr)
            return 2
    from eco_sim.executor import params_file
    try:
        # Checked here, before rclpy reads them: file:line, unknown keys, types, ranges (exit 2).
        args.checked_params = params_file.check(args.config, ros_args)
    except EcoSimError as e:
        print(f"sim: {e}", file=sys.stderr)
        return 2
    external = scenario is None or args.external_driver or args.lockstep
    from rclpy.signals import SignalHandlerOptions
    try:
        # The parameters reach the nodes as the checked, typed overrides (build); rcl gets the rest.
        rclpy.init(args=["sim", "--ros-args"] + params_file.other_ros_args(ros_args),
                   signal_handler_options=SignalHandlerOptions.NO)
    except (_rclpy.RCLError, _rclpy.UnknownROSArgsError) as e:
        print(f"sim: --ros-args: {e}", file=sys.stderr)
        return 2
    running = {"ex": None}

    def _stop() -> None:
        # During the run: end the loop at the next step boundary, so the last state is published
        # and the summary written (rclpy's own handler would shut the context down under the
        # loop's feet). Before it: the run does not start.
        if running["ex"] is not None:
            running["ex"].stop_requested = True

    stop_signal.install(_stop, repeat_raises=False)
    nodes = []
    try:
        try:
            ex, settings = build(args, scenario, external, nodes, namespace=namespace)
        except (EcoSimError, ValueError, ParameterException) as e:
            # rclpy rejects a value outside a parameter's declared range when it is declared.
            print(f"sim: {args.config}: {e}", file=sys.stderr)
            return 2
        running["ex"] = ex
        if stop_signal.requested():     # a signal came while the sim was being built
            return 0
        try:
            ex.refuse_if_other_simulator()
        except OtherSimulatorError as e:
            print(f"sim: {e}", file=sys.stderr)
            return 2
        try:
            if args.wait_for:
                ex.wait_for_subscribers(args.wait_for, args.wait_for_timeout)
            ex.run(settings.duration_ns)
        except EcoSimError as e:
            print(f"sim: the run stopped: {e}", file=sys.stderr)
            return 1
        if args.summary:
            ex.write_summary(args.summary)
        if ex.verdict:
            print(f"sim: lockstep run {ex.verdict}", file=sys.stderr)
            return EXIT_TOO_MANY_MISSES
        return 0
    finally:
        for n in reversed(nodes):
            n.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
        # Finalise the context now (its DDS participant says goodbye), not at interpreter exit,
        # where it may never be: then the other nodes see the sim gone only after their lease.
        rclpy.get_default_context().destroy()


def _typed(values: dict) -> list[Parameter]:
    """The checked params-file and ``-p`` values of one node as overrides of their declared type
    (rclpy would refuse ``duration_s: 120`` for a double)."""
    return [Parameter(name, value=v) for name, v in values.items()]


def build(args, scenario, external: bool, nodes: list, namespace: str = ""):
    """Create the simulator node, the components and the executor (rclpy initialised).

    Every node created is appended to ``nodes`` at once, so the caller can destroy them in
    ``finally`` whatever fails. Returns ``(executor, settings)``.
    """
    from eco_sim.executor import params_file
    checked = getattr(args, "checked_params", None) or {}
    node = rclpy.create_node(SIM_NODE, namespace=namespace or None,
                             parameter_overrides=_typed(checked.get(SIM_NODE, {})))
    nodes.append(node)
    declare_settings(node)
    where = {"namespace": f"{namespace}/{COMPONENTS_NAMESPACE}", "topic_prefix": namespace}
    defaults = model_sections(scenario) if scenario is not None else \
        _sections(VehicleParams(), RoadParams())
    ignored = []
    components = create_components(defaults, scenario is not None, nodes,
                                   params=lambda node: _typed(checked.get(node, {})),
                                   where=where, ignored=ignored, config=args.config)
    if ignored:
        shown = "; ".join(ignored[:8]) + (f"; and {len(ignored) - 8} more" if len(ignored) > 8
                                           else "")
        node.get_logger().warning(
            f"--scenario {args.scenario}: the vehicle and road come from the scenario, so "
            f"{len(ignored)} component value(s) of {args.config} that differ are ignored: {shown}")
    if external:
        gear = next(c for c in components if "gearbox" in c.sections) \
            .get_parameter("gearbox.initial_gear").value
        block = DriverInputBlock("driver", gear=gear)
    else:
        from eco_sim.scenario.runner import scenario_driver
        block = scenario_driver(scenario)
    from eco_sim.nodes.driver import DriverNode
    driver = DriverNode(block, **where)
    nodes.append(driver)
    overrides = {"publish_period_s": args.publish_period,
                 "realtime_factor": args.realtime,
                 "lockstep_timeout_s": args.lockstep_timeout,
                 "lockstep_miss_policy": args.miss_policy,
                 "lockstep_max_misses": args.max_misses}
    if args.lockstep:
        overrides["lockstep"] = True
    if args.paused:
        overrides["start_paused"] = True
    if args.lockstep_period is not None:
        step_ns = scenario.step_ns if scenario else seconds_to_ns(node.get_parameter("step_s").value)
        period_ns = seconds_to_ns(args.lockstep_period)
        if period_ns <= 0 or period_ns % step_ns:
            raise ValueError(f"--lockstep-period {args.lockstep_period!r}: expected a whole number "
                             f"(>= 1) of steps of {step_ns} ns")
        overrides["lockstep_period_s"] = args.lockstep_period
    if args.duration is not None:
        overrides["duration_s"] = args.duration
    elif scenario is not None:
        overrides["duration_s"] = scenario.duration_s
    settings = SimSettings.from_node(
        node, step_ns=scenario.step_ns if scenario else None,
        substeps=scenario.substeps if scenario else None, **overrides)
    digest = Digest(keep_messages=args.digest_messages) if (args.digest or
                                                            args.digest_messages) else None
    ex = DeterministicExecutor(node, components + [driver], driver, settings,
                               base_dir=os.path.dirname(os.path.abspath(args.config)),
                               external=external, digest=digest, topic_prefix=namespace,
                               initial=scenario.initial if scenario is not None else None)
    if getattr(args, "stop_at_position", None) is not None:
        ex.stop_at_position_m = float(args.stop_at_position)
    ex.run_config, ex.config_publisher = publish_run_config(node, args, settings, ex.mode_name(),
                                                            external, topic_prefix=namespace,
                                                            run_id=ex.presence.me.run_id)
    node.get_logger().info(
        f"running {scenario.name if scenario else 'params-file vehicle'}: step "
        f"{settings.step_ns} ns, publish every {settings.publish_every} steps, "
        f"{ex.mode_name()}, driver "
        f"{'external (/driver/pedal_demand)' if external else 'scenario'}; ROS log: "
        f"{rclpy.logging.get_logging_directory()}")
    return ex, settings


def publish_run_config(node, args, settings, mode: str, external: bool, topic_prefix: str = "",
                       run_id: str | None = None):
    """Publish the run's configuration once on /eco_sim/config (std_msgs/String, YAML; reliable,
    transient local, depth 1: a late subscriber still gets it); see
    :mod:`eco_sim.executor.run_config`. Returns (the configuration dict, the publisher: keep it
    alive for the run, or the transient-local copy goes with it)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import String

    from eco_sim.executor import run_config as rc

    import uuid
    executor = rc.executor_settings(settings, mode, external)
    if getattr(args, "stop_at_position", None) is not None:
        executor["stop_at_position_m"] = float(args.stop_at_position)
    cfg = rc.sim_run_config(scenario_path=args.scenario, overrides=args.overrides,
                            params_path=args.config, executor=executor)
    # Which run this is (not part of the configuration's sha256): two sims on one domain, or one
    # restarted, publish different ids, so a recorder can refuse to mix two sources.
    cfg["run_id"] = run_id or uuid.uuid4().hex
    qos = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                     reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
    pub = node.create_publisher(String, topic_prefix + rc.SIM_CONFIG_TOPIC, qos)
    pub.publish(String(data=rc.to_yaml(cfg)))
    return cfg, pub


def main() -> None:
    sys.exit(sim_main())


if __name__ == "__main__":
    main()
