"""Run every validation test, write a figure per test and ``summary.md``; the CLI entry point.

``eco-sim validate --out DIR`` is :func:`cli_main`; it returns the number of failed checks (0 when
everything passes), capped at 255 for use as an exit status by the caller.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Callable, Sequence

from eco_sim.validation.convergence import step_convergence
from eco_sim.validation.plots import PLOTTERS
from eco_sim.validation.result import ValidationResult
from eco_sim.validation.subsystem_tests import (clutch_transmission, vehicle_aero, vehicle_gravity,
                                                vehicle_inertia, vehicle_rolling)
from eco_sim.validation.vehicle_tests import fuel_efficiency, gear_sets

TESTS: tuple[tuple[str, Callable[[], ValidationResult]], ...] = (
    ("clutch_transmission", clutch_transmission),
    ("body_inertia", vehicle_inertia),
    ("body_aero", vehicle_aero),
    ("body_rolling", vehicle_rolling),
    ("body_gravity", vehicle_gravity),
    ("gear_sets", gear_sets),
    ("fuel_efficiency", fuel_efficiency),
    ("step_convergence", step_convergence),
)
"""Every validation test, in the order of the report (key, function)."""


def _escape(text: str) -> str:
    return str(text).replace("|", "\\|")


def summary_markdown(results: Sequence[ValidationResult], seconds: dict[str, float]) -> str:
    """The summary: one table row per check (test, check, value, limit, pass/fail), then the
    convergence table and the notes."""
    total = sum(len(r.checks) for r in results)
    failed = sum(len(r.failures) for r in results)
    lines = ["# Eco Sim validation against the report's §8", "",
             f"{total - failed} of {total} checks pass; {failed} fail.", "",
             "| test | § | check | value | unit | limit | result |",
             "|---|---|---|---|---|---|---|"]
    for r in results:
        for c in r.checks:
            lines.append(f"| {r.key} | {r.section} | {_escape(c.name)} | {_escape(c.value_text())} | "
                         f"{c.unit} | {_escape(c.limit_text())} | {'pass' if c.passed else '**FAIL**'} |")
    conv = next((r for r in results if r.key == "step_convergence"), None)
    if conv is not None:
        table, steps = conv.series["table"], conv.series["steps_s"]
        lines += ["", "## Step-size convergence", "",
                  f"Largest error on a {0.01 * 1e3:g} ms grid against a "
                  f"{conv.meta['reference_step_s'] * 1e3:g} ms reference run.", ""]
        for label, per_step in table.items():
            qs = list(per_step[steps[0]])
            lines += [f"**{label}**", "", "| step [ms] | " + " | ".join(qs) + " |",
                      "|---" * (len(qs) + 1) + "|"]
            for h in steps:
                cells = ["unstable" if not math.isfinite(per_step[h][q]) else f"{per_step[h][q]:.3g}"
                         for q in qs]
                lines.append(f"| {h * 1e3:g} | " + " | ".join(cells) + " |")
            order = conv.meta["order"][label]
            lines += ["", "observed order: " + ", ".join(f"{q} {order[q]:.2f}" for q in qs), ""]
        lines.append(f"Default step {conv.meta['default_step_s'] * 1e3:g} ms; largest step within "
                     f"every bound: {conv.meta['largest_step_within_bounds_s'] * 1e3:g} ms."
                     if conv.meta["largest_step_within_bounds_s"] else "No step meets every bound.")
        for what, err in conv.series["failed"].items():
            lines.append(f"- run failed: {what}: {err}")
    lines += ["", "## Notes", ""]
    for r in results:
        for n in r.notes:
            lines.append(f"- {r.key}: {n}")
    lines += ["", "## Run time", ""] + [f"- {k}: {v:.1f} s" for k, v in seconds.items()]
    return "\n".join(lines) + "\n"


class _Progress:
    """One line per test: rich on a terminal if installed, plain text otherwise."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stdout
        self.console = None
        if self.stream.isatty():
            try:
                from rich.console import Console
                self.console = Console(file=self.stream)
            except ImportError:
                pass

    def start(self, i, n, key):
        if self.console is None:
            print(f"[{i}/{n}] {key} ...", file=self.stream, flush=True)
            return None
        return self.console.status(f"[{i}/{n}] {key} ...")

    def done(self, i, n, key, result, seconds):
        ok = len(result.checks) - len(result.failures)
        text = f"[{i}/{n}] {key}: {ok}/{len(result.checks)} checks pass ({seconds:.1f} s)"
        if self.console is not None:
            style = "green" if result.passed else "bold red"
            self.console.print(f"[{style}]{text}[/{style}]")
        else:
            print(text, file=self.stream, flush=True)
        for c in result.failures:
            print(f"    FAIL {c.name}: {c.value_text()} (limit {c.limit_text()})", file=self.stream)


def run_all(out_dir, only: Sequence[str] | None = None, stream=None) -> int:
    """Run the validation tests (``only``: a subset of keys), write ``<key>.png`` for each and
    ``summary.md`` into ``out_dir``; return the number of failed checks."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    tests = [(k, f) for k, f in TESTS if not only or k in only]
    unknown = set(only or ()) - {k for k, _ in TESTS}
    if unknown:
        raise ValueError(f"unknown validation test(s) {sorted(unknown)}; known: {[k for k, _ in TESTS]}")
    progress = _Progress(stream)
    results, seconds = [], {}
    for i, (key, fn) in enumerate(tests, 1):
        status = progress.start(i, len(tests), key)
        t0 = time.perf_counter()
        if status is not None:
            with status:
                result = fn()
        else:
            result = fn()
        seconds[key] = time.perf_counter() - t0
        PLOTTERS[key](result, out / f"{key}.png")
        progress.done(i, len(tests), key, result, seconds[key])
        results.append(result)
    (out / "summary.md").write_text(summary_markdown(results, seconds), encoding="utf-8")
    return sum(len(r.failures) for r in results)


def cli_main(argv: Sequence[str] | None = None) -> int:
    """``eco-sim validate --out DIR [--only KEY ...]``: returns the failed-check count (≤ 255)."""
    parser = argparse.ArgumentParser(prog="eco-sim validate",
                                     description="Run the §8 validation tests; write figures and summary.md.")
    parser.add_argument("--out", required=True, help="output folder for the PNGs and summary.md")
    parser.add_argument("--only", nargs="+", metavar="TEST", choices=[k for k, _ in TESTS],
                        help="run only these tests")
    args = parser.parse_args(argv)
    failed = run_all(args.out, args.only)
    print(f"{failed} failed check(s); summary in {Path(args.out) / 'summary.md'}")
    return min(failed, 255)


main = cli_main
