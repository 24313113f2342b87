"""``eco-grade``: grade a folder of submissions against an assignment, in parallel on Dask.

::

    eco-grade SUBMISSIONS/ --assignment config/assignments/udds_least_fuel.yaml
              [-o OUT/] [--workers N] [--scheduler tcp://HOST:8786] [--domain-base D]

Each entry of SUBMISSIONS/ (in name order) is one submission, named by the entry (SUBMISSIONS itself
when it is one bag or one package, e.g. a student grading their own controller):

* a **bag** (a rosbag2 folder with metadata.yaml or .mcap files, or an .mcap file): scored as
  ``eco-bag score`` does (:func:`eco_driver.grading.bag_score.score_bag`);
* a **controller package** (a folder holding one package.xml, at its top or up to three levels
  below, e.g. a workspace's src/): built with colcon in a workspace of its own, then driven through
  the ROS sim in lockstep for the assignment (:mod:`eco_driver.grading.drive`: one sim, recorder and
  controller per submission, in a DDS domain of their own, within the rules' wall-time budget), and
  the bag it made scored.

Writes to OUT/ (default: ``grades/<assignment name>``): ``grades.csv`` (one row per submission),
``leaderboard.md`` (accepted runs by score, then the rejected with the reason), ``plots/NAME.png``
(the drive against the target) and, for packages, ``bags/NAME/`` and ``logs/NAME/``.

Submissions run as Dask tasks: by default on an embedded ``LocalCluster`` of ``--workers`` worker
processes (one task at a time each, bound to 127.0.0.1, no dashboard); with ``--scheduler`` on a
running cluster (``dask scheduler`` / ``dask worker``: every worker needs this repository set up
and env.sh sourced, and SUBMISSIONS/ and OUT/ on a file system they share). A worker's drives use DDS domain ``--domain-base`` + its number (LocalCluster
names its workers 0, 1, ...; other workers by a hash of their name), so parallel drives on one
machine never see each other. A grade depends only on the submission: the CSV is the same,
byte for byte, whatever the number of workers. Exit status 0 when every submission was graded
(accepted or rejected) and on Ctrl-C/SIGTERM (the cluster and its drives stopped), 2 on a usage
error.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
import time
import traceback
from pathlib import Path

CSV_COLUMNS = ("rank", "submission", "kind", "accepted", "score", "fuel_l", "trace_rms_m_s",
               "jerk_rms_m_s3", "outside_band_s", "trace_max_m_s", "distance_m", "l_per_100km",
               "misses", "rejection", "bag", "plot")
DOMAIN_SPAN = 9
"""Domains a machine's workers use: --domain-base .. --domain-base + DOMAIN_SPAN - 1."""


def submission_kind(path: Path) -> str:
    """'bag', 'package' or 'unknown'."""
    if path.is_file():
        return "bag" if path.suffix == ".mcap" else "unknown"
    if (path / "metadata.yaml").is_file() or any(path.glob("*.mcap")):
        return "bag"
    from eco_driver.grading.drive import DriveError, find_package
    try:
        return "package" if find_package(path) is not None else "unknown"
    except DriveError:
        return "package"        # several packages: grade_submission says so


def submission_entries(folder: Path) -> list[Path]:
    """The submissions of ``folder``: itself when it is a bag or a package, else its entries."""
    if (folder / "package.xml").is_file() or submission_kind(folder) == "bag":
        return [folder]
    return sorted(p for p in folder.iterdir() if not p.name.startswith("."))


def safe_name(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name).strip("_") or "submission"


def worker_domain(domain_base: int) -> int:
    """The DDS domain of the Dask worker running this task (module docstring)."""
    try:
        from distributed import get_worker
        name = get_worker().name
    except (ImportError, ValueError):
        name = 0
    try:
        slot = int(name)
    except (TypeError, ValueError):
        import zlib
        slot = zlib.crc32(str(name).encode())
    return domain_base + slot % DOMAIN_SPAN


def grade_submission(path: str, assignment_path: str, out_dir: str, domain_base: int,
                     verify: bool = True) -> dict:
    """Grade one submission (a Dask task): a row of grades.csv, without the rank."""
    from eco_driver.grading.bag_score import score_bag
    from eco_driver.grading.drive import DriveError, build_package, find_package, record_run
    from eco_sim.assignments import load_assignment

    path, out = Path(path), Path(out_dir)
    name = path.name
    key = safe_name(name)
    assignment = load_assignment(assignment_path)
    kind = submission_kind(path)
    row = {"submission": name, "kind": kind, "accepted": False}
    t0 = time.monotonic()
    try:
        if kind == "unknown":
            raise DriveError("neither a bag (metadata.yaml or .mcap) nor a controller package "
                             "(package.xml)")
        bag = path
        if kind == "package":
            import tempfile
            logs = out / "logs" / key
            with tempfile.TemporaryDirectory(prefix="eco-grade-ws-") as ws:
                cmd = build_package(find_package(path), Path(ws), logs)
                bag = out / "bags" / key
                if bag.exists():
                    import shutil
                    shutil.rmtree(bag)
                record_run(cmd, assignment, assignment_path, bag, worker_domain(domain_base), logs,
                           driver_text=f"eco-grade submission {name}")
        verdict = score_bag(bag, assignment, assignment_path=assignment_path, verify=verify)
        row["bag"] = os.path.relpath(bag, out)
        row["accepted"] = verdict.accepted
        row["rejection"] = verdict.rejection or ""
        row["misses"] = verdict.misses
        if verdict.score:
            for k in CSV_COLUMNS:
                if k in verdict.score:
                    row[k] = verdict.score[k]
        if verdict.score or verdict.accepted:
            row["plot"] = _plot(bag, assignment, out / "plots" / f"{key}.png", out)
    except DriveError as e:
        row["rejection"] = str(e)
    except Exception as e:  # one broken submission must not stop the class's grading
        row["rejection"] = f"grading failed: {type(e).__name__}: {e}"
        (out / "logs" / key).mkdir(parents=True, exist_ok=True)
        (out / "logs" / key / "grade_error.txt").write_text(traceback.format_exc())
    row["wall_s"] = time.monotonic() - t0
    return row


def _plot(bag: Path, assignment, png: Path, out: Path) -> str:
    from eco_driver.bag.cli import cmd_plot
    import contextlib
    import io
    png.parent.mkdir(parents=True, exist_ok=True)
    t = assignment.scenario.target
    with contextlib.redirect_stdout(io.StringIO()):
        cmd_plot(argparse.Namespace(bag=str(bag), output=str(png),
                                    trace=Path(t.cycle) if t.cycle is not None else None))
    return os.path.relpath(png, out)


def rank(rows: list[dict]) -> list[dict]:
    """Accepted runs by score (then name), then the rejected by name; rank 1.. for the accepted."""
    accepted = sorted((r for r in rows if r["accepted"]), key=lambda r: (r["score"], r["submission"]))
    rejected = sorted((r for r in rows if not r["accepted"]), key=lambda r: r["submission"])
    for i, r in enumerate(accepted, 1):
        r["rank"] = i
    for r in rejected:
        r["rank"] = ""
    return accepted + rejected


def write_csv(rows: list[dict], path: Path) -> None:
    from eco_sim.batch.sweep import write_table_csv    # the sweep's table: the same cells
    write_table_csv(path, CSV_COLUMNS, ([r.get(c) for c in CSV_COLUMNS] for r in rows))


def write_leaderboard(rows: list[dict], assignment, assignment_path: str, path: Path) -> None:
    w = assignment.score.weights
    lines = [f"# Leaderboard: {assignment.name}", "",
             f"Assignment `{assignment_path}`: {assignment.target_text()}, "
             f"{assignment.scenario.duration_s:g} s. Score = "
             f"{w.fuel_l:g} × fuel [L] + {w.trace_rms_m_s:g} × trace error RMS [m/s] + "
             f"{w.jerk_rms_m_s3:g} × jerk RMS [m/s³] + {w.outside_band_s:g} × time outside the band "
             f"[s]; lower is better.", "",
             "| rank | submission | score | fuel [L] | L/100 km | trace RMS [m/s] | jerk RMS [m/s³] "
             "| outside band [s] | plot |",
             "|---:|---|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        if r["accepted"]:
            lines.append(f"| {r['rank']} | {r['submission']} | {r['score']:.4f} | {r['fuel_l']:.4f} | "
                         f"{r['l_per_100km']:.2f} | {r['trace_rms_m_s']:.3f} | {r['jerk_rms_m_s3']:.3f} | "
                         f"{r['outside_band_s']:.1f} | [plot]({r.get('plot', '')}) |")
    rejected = [r for r in rows if not r["accepted"]]
    if rejected:
        lines += ["", "## Not graded", ""]
        lines += [f"- **{r['submission']}** ({r['kind']}): {r['rejection']}" for r in rejected]
    path.write_text("\n".join(lines) + "\n")


from eco_sim.batch.cluster import completed, start_client    # the cluster eco-sim sweep runs on too
from eco_sim.executor import stop_signal


def grade_folder(submissions: Path, assignment_path: str, out: Path, *, workers: int = 2,
                 scheduler: str | None = None, domain_base: int | None = None,
                 progress=print) -> tuple[list[dict], float]:
    """Grade every submission in ``submissions``; (ranked rows, wall seconds). Writes OUT's files."""
    from eco_driver.grading.grade import grade_submission     # by name, also under python -m
    from eco_sim.assignments import load_assignment

    assignment = load_assignment(assignment_path)
    entries = submission_entries(Path(submissions))
    out.mkdir(parents=True, exist_ok=True)
    if domain_base is None:
        domain_base = int(os.environ.get("ROS_DOMAIN_ID", "42")) + 1
    t0 = time.monotonic()
    client, cluster = start_client(workers, scheduler)
    try:
        futures = [client.submit(grade_submission, str(p.resolve()), str(Path(assignment_path).resolve()),
                                 str(out.resolve()), domain_base, key=f"grade-{i}-{safe_name(p.name)}",
                                 pure=False)
                   for i, p in enumerate(entries)]
        rows = []
        for fut in completed(futures):
            r = fut.result()
            rows.append(r)
            what = (f"score {r['score']:.4f}" if r["accepted"] else f"REJECTED: {r['rejection']}")
            progress(f"eco-grade: [{len(rows)}/{len(entries)}] {r['submission']} ({r['kind']}, "
                     f"{r['wall_s']:.1f} s): {what}")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    wall = time.monotonic() - t0
    rows = rank(rows)
    write_csv(rows, out / "grades.csv")
    write_leaderboard(rows, assignment, assignment_path, out / "leaderboard.md")
    return rows, wall


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="eco-grade", description=__doc__.split("\n\n")[0])
    p.add_argument("submissions", type=Path, help="folder of submissions (bags or controller packages)")
    p.add_argument("--assignment", required=True, help="assignment file (config/assignments/*.yaml)")
    p.add_argument("-o", "--output", type=Path, help="folder for grades.csv, leaderboard.md, plots/")
    p.add_argument("--workers", type=int, default=max(1, (os.cpu_count() or 2) // 2),
                   help="worker processes of the embedded cluster (default: half the cores)")
    p.add_argument("--scheduler", metavar="tcp://HOST:8786", help="a running Dask scheduler instead")
    p.add_argument("--domain-base", type=int, metavar="D",
                   help=f"first DDS domain of the drives (D .. D+{DOMAIN_SPAN - 1}; default ROS_DOMAIN_ID+1)")
    args = p.parse_args(argv)
    from eco_sim.errors import ConfigError
    from eco_sim.assignments import load_assignment
    try:
        assignment = load_assignment(args.assignment)
    except ConfigError as e:
        print(f"eco-grade: {e}", file=sys.stderr)
        return 2
    if not args.submissions.is_dir():
        print(f"eco-grade: {args.submissions}: not a folder of submissions", file=sys.stderr)
        return 2
    if args.workers < 1:
        print(f"eco-grade: --workers {args.workers}: expected at least 1", file=sys.stderr)
        return 2
    if args.domain_base is not None and not 0 <= args.domain_base <= 232 - DOMAIN_SPAN:
        print(f"eco-grade: --domain-base {args.domain_base}: expected 0..{232 - DOMAIN_SPAN}",
              file=sys.stderr)
        return 2
    out = args.output or Path("grades") / safe_name(Path(args.assignment).stem)
    n = len(submission_entries(args.submissions))
    where = args.scheduler or f"a local cluster of {args.workers} worker(s) on 127.0.0.1"
    print(f"eco-grade: {n} submission(s) in {args.submissions} against '{assignment.name}' on {where}",
          flush=True)
    try:
        with stop_signal.handled():     # Ctrl-C and SIGTERM: the cluster and its drives stopped
            rows, wall = grade_folder(args.submissions, args.assignment, out, workers=args.workers,
                                      scheduler=args.scheduler, domain_base=args.domain_base,
                                      progress=lambda s: print(s, flush=True))
    except KeyboardInterrupt:
        print("eco-grade: interrupted; the cluster and every drive stopped, nothing written",
              file=sys.stderr)
        return 0
    accepted = sum(1 for r in rows if r["accepted"])
    rate = len(rows) / wall * 60.0 if wall > 0 else math.inf
    print(f"eco-grade: {len(rows)} graded ({accepted} accepted, {len(rows) - accepted} rejected) in "
          f"{wall:.1f} s: {rate:.1f} submissions/min")
    print(f"eco-grade: {out / 'grades.csv'}, {out / 'leaderboard.md'}, {out / 'plots'}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
