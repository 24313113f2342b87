"""``eco-bag verify``: re-simulate a recorded drive and compare every recorded output.

The bag holds the run's configuration (/eco_sim/config from the sim: the scenario and every file it
references, the overrides and the params file's text; else /eco_record/config from the recorder,
for bags of a sim that did not publish it) and the pedals the sim
actually applied (/driver/pedal_applied, published whenever the latched demand changed and at every
publication). Verify rebuilds the sim in-process — the same components on the same
:class:`~eco_sim.executor.executor.DeterministicExecutor`, an external driver — and steps it,
setting at each step the newest applied demand recorded for a step at or before it, and
publishing at the steps the sim published at (the executor's replay API:
``eco_sim.executor.cli.build_replay``, ``apply_driver_state``, ``advance``, ``publish_state``) (the
joint-state positions are integrated between publications). Each output message is serialized and
compared, byte for byte, with the recorded one of the same topic and step.

What ``identical`` proves: given the applied inputs in the bag, the physics of this code produces
every output the bag holds, bit for bit, from the run's step 0 to its end. It does not prove who
drove (an applied demand is what the sim latched, from whichever driver it accepted), nor that the
bag is the run a student claims: the configuration and its hash say which car and road it was.

The verdict (:class:`Verdict`, from :func:`verify_bags`; ``eco-bag verify`` prints its ``summary`` as
the first line and exits 0 only for ``identical``) is one of:

* ``identical`` — the whole run, step 0 to the run's end, every output equal;
* ``damaged`` — the file or its metadata is not what was written (truncated, a CRC that does not
  match, metadata.yaml missing or disagreeing, a configuration whose hash does not match): what
  could be compared is not the whole recording, whatever it shows;
* ``two_sources`` — the bag mixes two publishers of the sim's topics (the recorder saw it, or a step
  recorded twice on a topic the sim publishes once per step), or bags of different runs;
* ``inputs_inconsistent`` — the applied demands recorded contradict the sim's own publication of
  them (a /driver/pedal_applied the sim did not publish);
* ``starts_mid_run`` — the recording starts after step 0: the inputs before are unknown;
* ``incomplete`` — messages the sim published are missing (a recorder that fell behind, a gap
  between two recorders), or recorded outputs could not be compared;
* ``differs`` — the first output that differs: step, topic and field with both values;
* ``stopped_early`` — identical as far as it goes, but the recording ends before the run did
  (the recorder stopped or was killed first).

Several bags of one run (a recorder that took over from another) are verified together:
``eco-bag verify A B``; a gap between them is ``incomplete``.

The input-timeout fields of /dashboard (``input_timeout_active``, ``input_timeouts``: the sim's
record of a driver gone quiet, an input like the applied pedals, whose effect the applied pedals
carry) are taken from the bag, not re-simulated.

Topics not compared: inputs (/driver/pedal_demand, /joy), configuration topics, the sim's
announcement of itself on the domain (/eco_sim/presence: its run id, wall-clock start, pid), /diagnostics
(counters of rejected inputs and real-time overruns depend on the wall clock and DDS timing, not
on the simulation), /rosout, /parameter_events.

The bag records the git revision of the checkout that made it. When the checkout that verifies is
at another revision, or either has uncommitted changes, verify says so on stderr before its verdict: a
difference may then come from a change of the code rather than from the drive.
"""

from __future__ import annotations

import os
import struct
import sys
import tempfile
from collections import defaultdict
from dataclasses import asdict, dataclass, field
from pathlib import Path

from eco_driver.bag import END_RECORD, REPAIR_RECORD, BagError
from eco_driver.bag.reader import config_of, decoder, flatten, read_bag
from eco_driver.bag.run_config import git_revision, materialize

NOT_COMPARED = {"/driver/pedal_demand", "/joy", "/eco_record/config", "/eco_sim/config", "/diagnostics",
                "/rosout", "/parameter_events", "/eco_sim/presence"}
APPLIED = "/driver/pedal_applied"
LATCHED = {"/clock", APPLIED}
"""The sim's transient-local topics: a late subscriber gets messages published before it joined."""
DASHBOARD = "/dashboard"
STATUSES = ("identical", "damaged", "two_sources", "inputs_inconsistent", "starts_mid_run",
            "incomplete", "differs", "stopped_early")


@dataclass
class Verdict:
    """The result of verifying a recording. ``status`` is one of :data:`STATUSES` (module
    docstring); ``summary`` the one-line verdict; ``details`` further lines (what else was found).
    Steps are sim steps; ``difference`` is set for ``differs`` (and for ``incomplete`` when a gap
    made the re-simulation diverge): {step, time_s, topic, field}."""
    status: str
    summary: str
    details: list = field(default_factory=list)
    bags: list = field(default_factory=list)
    compared: int = 0                   # output messages compared, byte for byte
    recorded_outputs: int = 0           # output messages in the bag(s)
    topics: int = 0                     # output topics compared
    first_step: int | None = None       # first and last step of the recording's sim messages
    last_step: int | None = None
    compared_through: int | None = None  # the last step re-simulated and compared
    run_end_step: int | None = None     # the run's last step (its duration), None if unbounded
    step_ns: int | None = None
    missing: int = 0                    # publications of the sim not in the bag
    first_missing: tuple | None = None  # (topic, step)
    difference: dict | None = None
    problems: list = field(default_factory=list)  # integrity findings of the reader
    notes: list = field(default_factory=list)     # e.g. the revision note

    @property
    def ok(self) -> bool:
        return self.status == "identical"

    def to_dict(self) -> dict:
        d = asdict(self)
        d["ok"] = self.ok
        return d


def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        return struct.pack("<d", a) == struct.pack("<d", b)      # bit for bit (NaN, -0.0)
    return a == b


def _set_input_timeout(ex, decode, recorded_dashboards) -> None:
    """The input timeout the sim recorded on /dashboard at this step (its own record of an input,
    as /driver/pedal_applied is of the pedals: not re-simulated, taken from the bag)."""
    if not recorded_dashboards:
        return
    d = decode(DASHBOARD, recorded_dashboards[0])
    if hasattr(d, "input_timeout_active"):
        ex.set_input_timeout(bool(d.input_timeout_active), int(d.input_timeouts))


def _first_difference(decode, topic, recorded: bytes, resim: bytes) -> tuple | None:
    """(field, recorded value, re-simulated value) of the first field that differs, or None when
    the two differ only in CDR padding bytes (DDS leaves padding unset)."""
    a, b = flatten(decode(topic, recorded)), flatten(decode(topic, resim))
    for key in list(a) + [k for k in b if k not in a]:
        if key not in a or key not in b or not _same(a[key], b[key]):
            return key, a.get(key), b.get(key)
    return None


def verify(args) -> int:
    """``eco-bag verify BAG [BAG ...]``: print the verdict (first line) and its details."""
    bags = list(getattr(args, "bags", None) or [args.bag])
    v = verify_bags(bags, config=args.config)
    for note in v.notes:
        print(f"eco-bag verify: note: {note}", file=sys.stderr)
    print(v.summary)
    for line in v.details:
        print(f"  {line}")
    return 0 if v.ok else 1


def verify_bags(paths, config: str | None = None, on_publish=None) -> Verdict:
    """Verify the recording in ``paths`` (one bag, or several of one run in order); a
    :class:`Verdict`. Raises :class:`BagError` only when there is nothing to verify (no bag, no
    recorded scenario, no applied inputs). ``on_publish(topic, msg)``, if given, is called with
    every message the re-simulation publishes (what the recorded inputs make the sim do: the
    game's ghosts come from it)."""
    paths = [Path(p) for p in ([paths] if isinstance(paths, (str, Path)) else paths)]
    contents = [read_bag(p) for p in paths]
    c = contents[0]
    configs = [config_of(bag) for bag in contents]      # (checks the sim's configuration hash)
    cfg, source = configs[0]
    problems = []
    for p, bag in zip(paths, contents):
        problems += [(f"{p.name}: {x}" if len(paths) > 1 else x) for x in bag.problems]
    if problems:
        return Verdict("damaged", f"damaged: {problems[0]}", details=problems[1:] + [
            "not verified: what can be read is not the whole recording "
            "(`eco-bag repair BAG` rewrites a killed recorder's bag from what is there)"],
            bags=[str(p) for p in paths], problems=problems)
    if not cfg or "scenario" not in cfg:
        raise BagError(f"{paths[0]}: no scenario in the recorded configuration ({source or 'none recorded'}); "
                       "record with `eco-record --scenario FILE` (or a sim that publishes /eco_sim/config)")
    base = dict(bags=[str(p) for p in paths], problems=problems, step_ns=cfg.get("step_ns"))
    note = revision_note(cfg.get("git"))
    notes = [note] if note else []
    base["notes"] = notes
    ex = cfg.get("executor") or {}
    step_ns = int(cfg.get("step_ns") or ex.get("step_ns") or 0) or None
    duration_ns = int(ex.get("duration_ns") or 0)
    run_end = duration_ns // step_ns if (duration_ns and step_ns) else None
    base["run_end_step"] = run_end

    # the bags must be of one run: the same configuration
    def run_key(conf):      # the sim's hash, else (a recorder's notes) the scenario recorded
        conf = conf or {}
        return conf.get("sha256") or repr(conf.get("scenario"))

    for p, (o_cfg, _) in zip(paths[1:], configs[1:]):
        if run_key(o_cfg) != run_key(cfg):
            return Verdict("two_sources", f"two sources: {p} is not of the same run as {paths[0]} "
                           "(its configuration differs)", **base)

    messages = [m for bag in contents for m in bag.messages]
    decode = decoder(c)
    # Where the recording starts and ends: the steps of the sim's state publications. Not those of
    # its latched topics: a recorder that joins mid-run receives /clock's history (as deep as the
    # sim's qos_depth) and the demand applied last, stamped with the (earlier, often 0) step it
    # was applied at.
    sim_steps = sorted({m[2] for m in messages if m[0] not in NOT_COMPARED and m[0] not in LATCHED})
    first_step, last_step = (sim_steps[0], sim_steps[-1]) if sim_steps else (None, None)
    base.update(first_step=first_step, last_step=last_step)
    outputs: dict[int, dict[str, list[bytes]]] = defaultdict(lambda: defaultdict(list))
    for topic, _, step, data in messages:
        if topic not in NOT_COMPARED:
            outputs[step][topic].append(data)
    recorded_outputs = sum(len(v) for by in outputs.values() for t, v in by.items() if t != APPLIED)
    base["recorded_outputs"] = recorded_outputs

    ends = [bag.mcap_metadata.get(END_RECORD) for bag in contents]
    for p, end in zip(paths, ends):
        if end and end.get("two_sources"):
            return Verdict("two_sources", f"two sources: the recorder stopped on a second publisher: "
                           f"{end['two_sources']}", details=[f"{p}: recorded steps {end.get('first_step')}"
                                                             f"..{end.get('last_step')} before it stopped"],
                           **base)
    twice = _repeated_steps(outputs, len(paths))
    if twice:
        topic, step, n = twice
        return Verdict("two_sources", f"two sources: {n} messages on {topic} at step {step}, which "
                       "the sim publishes once a step: the bag mixes two publishers (two sims on one "
                       "domain, a replay, or a node publishing on a sim topic) or two runs (a reset)", **base)
    applied = [m for m in messages if m[0] == APPLIED]
    if not applied:
        raise BagError(f"{paths[0]}: no {APPLIED} messages: the inputs the sim applied are not in the bag")
    if first_step is None or not any(t != APPLIED for by in outputs.values() for t in by):
        raise BagError(f"{paths[0]}: no recorded sim outputs to compare")
    if first_step > 0:
        t = f" (t = {first_step * step_ns * 1e-9:.3f} s)" if step_ns else ""
        return Verdict("starts_mid_run", f"starts mid-run: the recording begins at step {first_step}{t}, "
                       "not at the run's step 0; the inputs applied before it are not in the bag, so it "
                       "cannot be re-simulated", details=[
                           "record from the start (the recorder first, the sim started paused, or "
                           "`eco-record --resume-sim` on a paused sim), or verify this bag together "
                           "with the one before it: eco-bag verify EARLIER THIS"], **base)

    inputs = []
    for _, _, step, data in applied:
        m = decode(APPLIED, data)
        inputs.append((int(m.step), (float(m.throttle), float(m.brake), float(m.gear),
                                     1.0 if m.clutch_override else 0.0, float(m.clutch),
                                     1.0 if getattr(m, "engine_start", False) else 0.0)))
    inputs.sort(key=lambda x: x[0])            # stable: a step's messages keep their order
    # Inputs are known through the last applied demand recorded: outputs after it (a recording
    # that stops in the middle of a publication) cannot be re-simulated.
    cutoff = min(last_step, max(s for s, _ in inputs))
    not_compared = sum(len(v) for s, by in outputs.items() if s > cutoff
                       for t, v in by.items() if t != APPLIED)
    recorded_steps = sorted(s for s, by in outputs.items() if s <= cutoff and any(t != APPLIED for t in by))
    publish_steps = sorted(set(recorded_steps) | set(sim_publication_steps(cfg, cutoff)))
    recorded_topics = {t for bag in contents for t in bag.topics if t not in NOT_COMPARED and t != APPLIED}

    with tempfile.TemporaryDirectory(prefix="eco-verify-") as tmp:
        scenario_path = materialize(cfg, Path(tmp))
        params = config or _params_file(cfg, Path(tmp))
        r = _resimulate(scenario_path, cfg["scenario"].get("overrides", []), params, inputs,
                        outputs, publish_steps, cutoff, recorded_topics, decode, on_publish)
    base.update(compared=r["compared"], topics=r["topics"], compared_through=r["through"],
                missing=r["missing"], first_missing=r["first_missing"], step_ns=r["step_ns"])
    what = f"{r['compared']} messages on {r['topics']} topics over steps 0..{r['through']}"
    missing_text = ""
    if r["missing"]:
        topic, k = r["first_missing"]
        missing_text = (f"{r['missing']} messages the sim published are not in the bag (the first: "
                        f"{topic} at step {k})")
    if r["inconsistent"]:
        k, mine, recorded = r["inconsistent"]
        return Verdict("inputs_inconsistent", f"inputs inconsistent: at step {k} the sim's publication "
                       f"of {APPLIED} says {recorded}, but the applied demands recorded before it give "
                       f"{mine}: the bag holds applied demands the sim did not publish (a second "
                       "publisher?)", **base)
    if r["difference"]:
        d = r["difference"]
        base["difference"] = d
        line = (f"differs at step {d['step']} (t = {d['time_s']:.6f} s): topic {d['topic']}, "
                f"field {d['field']}: recorded {d['recorded']!r}, re-simulated {d['resimulated']!r}")
        if r["missing"] and r["first_missing"][1] <= d["step"]:
            return Verdict("incomplete", f"incomplete: {missing_text}; the re-simulation then "
                           f"diverges", details=[line], **base)
        return Verdict("differs", line, **base)
    if r["missing"]:
        return Verdict("incomplete", f"incomplete: identical where recorded ({what}), but "
                       f"{missing_text}", **base)
    tail = (f"{not_compared} recorded outputs after step {cutoff}, the last with an applied demand "
            "recorded, were not compared (the recording stops in the middle of a publication)")
    end_note = next((e for e in reversed(ends) if e), None)
    repaired = any(REPAIR_RECORD in bag.mcap_metadata for bag in contents)
    why = ("the recorder was killed (the bag was repaired)" if repaired and not end_note
           else f"the recorder stopped first ({end_note['reason']})" if end_note
           else "the recorder stopped first")
    sim_gone = bool(end_note) and end_note.get("sim_publishing_at_stop") == "False"
    tail_lines = [tail] if not_compared else []
    if sim_gone and run_end is not None and r["through"] < run_end and not not_compared:
        # the sim had stopped (Ctrl-C, a kill) before the recorder: the bag holds all it published
        return Verdict("identical", f"identical: {what}", details=[
            f"the run ended at step {r['through']}, before its duration (step {run_end}): the sim "
            "was stopped; the recorder stopped after it"], **base)
    if run_end is not None and r["through"] < run_end and not sim_gone:
        return Verdict("stopped_early", f"stopped early: identical over steps 0..{r['through']}, but "
                       f"the run went on to step {run_end}: {why}", details=[
                           f"{what}; the rest of the run is not in the bag"] + tail_lines, **base)
    if run_end is None and ((end_note and end_note.get("sim_publishing_at_stop") == "True")
                            or (repaired and not end_note)):
        return Verdict("stopped_early", f"stopped early: identical over steps 0..{r['through']}, but "
                       f"the sim was still running: {why}", details=[what] + tail_lines, **base)
    if not_compared:
        return Verdict("incomplete", f"incomplete: identical over steps 0..{cutoff}, but {tail}", **base)
    return Verdict("identical", f"identical: {what}", **base)


def _repeated_steps(outputs, n_bags: int):
    """(topic, step, count) of a sim output recorded more often at one step than the sim
    publishes it (once; /driver/pedal_applied twice: the publication and a change), counting
    each bag once (bags of one run may overlap), or None."""
    for step in sorted(outputs):
        for topic, msgs in outputs[step].items():
            allowed = (2 if topic == APPLIED else 1) * n_bags
            distinct = len(set(msgs)) if n_bags > 1 else len(msgs)
            if len(msgs) > allowed or (n_bags > 1 and distinct > (2 if topic == APPLIED else 1)):
                return topic, step, len(msgs)
    return None


def sim_publication_steps(cfg: dict, last_step: int) -> list[int]:
    """The steps ≤ ``last_step`` at which the sim published every topic, from its recorded
    executor settings: step 0, every ``publish_every_steps``, and in lockstep the first step of
    every control period (besides, the steps a user stepped to, which the bag shows).

    Verify publishes at these steps whether or not the bag has their messages: the joint-state
    positions are integrated from one publication to the next, so re-simulating only the recorded
    steps would turn a message the recorder lost into a false difference."""
    ex = cfg.get("executor") or {}
    steps = {0}
    every = int(ex.get("publish_every_steps") or 0)
    if every > 0:
        steps.update(range(0, last_step + 1, every))
    period = int(ex.get("lockstep_period_steps") or 0)
    if ex.get("lockstep") and period > 0:
        steps.update(range(0, last_step + 1, period))
    return sorted(steps)


def revision_note(recorded: dict | None, here: dict | None = None) -> str | None:
    """A sentence when the recording's code and this checkout's may differ, else None."""
    if here is None:
        from eco_driver.nodes.params import repo_root
        here = git_revision(repo_root())
    recorded = recorded if isinstance(recorded, dict) else {}
    rec_rev, here_rev = recorded.get("revision"), here.get("revision")
    known = lambda rev: rev not in (None, "", "unknown")  # noqa: E731
    if not known(rec_rev):
        return "the bag does not record the git revision it was made with"
    if not known(here_rev):
        return f"recorded at revision {rec_rev[:12]}; this installation is not a git checkout"
    parts = []
    if rec_rev != here_rev:
        parts.append(f"recorded at revision {rec_rev[:12]}, re-simulating at {here_rev[:12]}")
    if recorded.get("dirty"):
        parts.append("the recording's checkout had uncommitted changes")
    if here.get("dirty"):
        parts.append("this checkout has uncommitted changes")
    if not parts:
        return None
    return "; ".join(parts) + ": a difference may come from the code, not from the drive"


def _params_file(cfg: dict, into: Path) -> str:
    """The sim's ROS params file: the text the sim recorded (/eco_sim/config ``sim_params``)
    written at its relative path under ``into``, else a recorded path, else the repository's."""
    from eco_driver.nodes.params import repo_root

    recorded = cfg.get("sim_params")
    if isinstance(recorded, dict) and "text" in recorded:
        target = into / recorded.get("path", "eco_sim.yaml")
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(recorded["text"])
        return str(target)
    if isinstance(recorded, str):
        return recorded
    return str(repo_root() / "config" / "ros" / "eco_sim.yaml")


def _resimulate(scenario_path, overrides, params_file, inputs, outputs, publish_steps, last_step,
                recorded_topics, decode, on_publish=None) -> dict:
    """Step the re-simulation through ``last_step``; a dict: compared, topics, through, missing,
    first_missing, difference, inconsistent (step, re-simulated applied, recorded applied), step_ns."""
    import rclpy
    from rclpy.serialization import serialize_message

    from eco_sim.config.scenario import load_scenario
    from eco_sim.executor.cli import build_replay, replay_context

    scenario = load_scenario(scenario_path, overrides)
    captured: dict[str, list[bytes]] = defaultdict(list)

    def hook(topic, msg):
        captured[topic].append(msg if isinstance(msg, bytes) else serialize_message(msg))

    out = {"compared": 0, "topics": 0, "through": None, "missing": 0, "first_missing": None,
           "difference": None, "inconsistent": None, "step_ns": scenario.step_ns}
    topics_seen = set()
    context = replay_context(["verify", "--ros-args", "--params-file", str(params_file)])
    nodes = []
    try:
        publish_hook = hook if on_publish is None else \
            (lambda topic, msg: (hook(topic, msg), on_publish(topic, msg)))
        ex = build_replay(scenario, params_file, context=context, digest=publish_hook, nodes=nodes)
        publish_set = set(publish_steps) | {0}    # the executor always publishes at step 0
        j = 0
        current = None
        while ex.step <= last_step:
            k = ex.step
            out["through"] = k
            # the sim publishes at step k before it latches the demand for step k
            if k in publish_set:
                captured.clear()
                here = outputs.get(k, {})
                _set_input_timeout(ex, decode, here.get(DASHBOARD))
                ex.publish_state()
                if k != last_step:      # a recording may end in the middle of a publication
                    for topic in sorted(recorded_topics & set(captured)):
                        if topic not in here:
                            out["missing"] += 1
                            out["first_missing"] = out["first_missing"] or (topic, k)
                recorded_applied = here.get(APPLIED)
                mine_applied = captured.get(APPLIED)
                if recorded_applied and mine_applied and not any(
                        _first_difference(decode, APPLIED, rec, mine_applied[-1]) is None
                        for rec in recorded_applied):
                    show = lambda b: {f: v for f, v in flatten(decode(APPLIED, b)).items()   # noqa: E731
                                      if f in ("throttle", "brake", "gear", "clutch_override", "clutch")}
                    out["inconsistent"] = (k, show(mine_applied[-1]), show(recorded_applied[0]))
                    return out
                for topic, recorded in sorted(here.items()):
                    if topic == APPLIED:
                        continue
                    mine = captured.get(topic)
                    if mine is None:
                        out["difference"] = {"step": k, "time_s": k * scenario.step_ns * 1e-9,
                                             "topic": topic, "field": "(the topic)",
                                             "recorded": "published", "resimulated": "not published"}
                        return out
                    topics_seen.add(topic)
                    out["topics"] = len(topics_seen)
                    for rec in recorded:
                        out["compared"] += 1
                        if rec != mine[-1]:
                            diff = _first_difference(decode, topic, rec, mine[-1])
                            if os.environ.get("ECO_VERIFY_DEBUG"):
                                print(rec.hex(), mine[-1].hex(), sep="\n")
                            if diff is not None:
                                out["difference"] = {
                                    "step": k, "time_s": k * scenario.step_ns * 1e-9, "topic": topic,
                                    "field": diff[0], "recorded": diff[1], "resimulated": diff[2]}
                                return out
            while j < len(inputs) and inputs[j][0] <= k:
                j += 1
            value = inputs[j - 1][1] if j else None
            if value is not None and value != current:
                current = value
                ex.apply_driver_state(value)
            if k == last_step:
                break
            ex.advance(1)
        return out
    finally:
        for n in reversed(nodes):
            n.destroy_node()
        rclpy.shutdown(context=context)
