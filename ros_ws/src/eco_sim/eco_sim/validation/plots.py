"""Figures of the validation tests, in the manner of the report's figures 27–33.

One PNG per test, drawn from a :class:`~eco_sim.validation.result.ValidationResult`'s series with
matplotlib's Agg backend (no display needed): axes labelled with units, a legend, the check
summary in the title. :data:`PLOTTERS` maps a result key to its drawing function.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)


def _title(ax, result, figure):
    n, ok = len(result.checks), sum(c.passed for c in result.checks)
    ax.set_title(f"{result.section} {result.title} (cf. report fig {figure}) — {ok}/{n} checks pass",
                 fontsize=10)


def _speed_traces(result, path, figure, ylabel="vehicle speed ẋ [m/s]", extra=None):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, s in result.series.items():
        ax.plot(s["t_s"], s["speed_m_s"], label=label, lw=1.2)
    if extra:
        extra(ax)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel(ylabel)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    _title(ax, result, figure)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_clutch(result, path):
    s = result.series
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(s["t_s"], s["engine_speed_rad_s"], label="engine ω_e")
    ax.plot(s["t_s"], s["clutch_plate_speed_rad_s"], label="clutch plate ω_t", ls="--")
    ax.plot(s["t_s"], s["wheel_speed_rad_s"], label="wheel ω_w")
    m = result.meta
    ax.axvline(m["t_lock_s"], color="k", lw=0.8, ls=":", label=f"analytic lock {m['t_lock_s']:.4f} s")
    ax.axvline(m["t_down_s"], color="grey", lw=0.8, ls="-.", label="pedal down (unlock)")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("rotational speed [rad/s]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    _title(ax, result, 27)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_inertia(result, path):
    _speed_traces(result, path, 28)


def plot_aero(result, path):
    def refs(ax):
        for k, v in result.meta["terminal_speeds_m_s"].items():
            ax.axhline(v, color="grey", lw=0.6, ls=":")
        ax.plot([], [], color="grey", lw=0.6, ls=":", label="eq 24 terminal speeds")
    _speed_traces(result, path, 29, extra=refs)


def plot_rolling(result, path):
    _speed_traces(result, path, 30)


def plot_gravity(result, path):
    s = result.series["run"]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    ax.plot(s["t_s"], s["speed_m_s"], label="vehicle speed ẋ")
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("vehicle speed ẋ [m/s]")
    ax.grid(True, alpha=0.3)
    ax2 = ax.twinx()
    ax2.plot(s["t_s"], s["gradient_rad"], color="tab:orange", lw=0.8, ls="--", label="gradient θ")
    ax2.set_ylabel("road gradient θ [rad]")
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=8, loc="lower left")
    _title(ax, result, 31)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_gear_sets(result, path):
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    for label, s in result.series.items():
        axes[0].plot(s["t_s"], s["speed_m_s"], label=label, lw=1.1)
        axes[1].plot(s["t_s"], s["engine_speed_rpm"], label=label, lw=0.9)
        axes[2].step(s["t_s"], s["gear"], where="post", label=label, lw=1.1)
    axes[0].set_ylabel("vehicle speed ẋ [m/s]")
    axes[1].set_ylabel("engine speed ω_e [rev/min]")
    axes[2].set_ylabel("gear index i_G [-]")
    axes[2].set_xlabel("time t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    _title(axes[0], result, 32)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_fuel(result, path):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for label, s in result.series.items():
        if s["speed_m_s"]:
            ax.plot([v * 3.6 for v in s["speed_m_s"]], s["km_per_l"], marker="o", label=label)
    ax.set_xlabel("vehicle speed ẋ [km/h]")
    ax.set_ylabel("fuel efficiency η [km/L]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    _title(ax, result, 33)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_convergence(result, path):
    table = result.series["table"]
    steps = result.series["steps_s"]
    quantities = list(next(iter(table.values()))[steps[0]])
    fig, axes = plt.subplots(1, len(quantities), figsize=(13, 3.8))
    for ax, q in zip(axes, quantities):
        for label, per_step in table.items():
            xs = [h * 1e3 for h in steps if math.isfinite(per_step[h][q]) and per_step[h][q] > 0]
            ys = [per_step[h][q] for h in steps if math.isfinite(per_step[h][q]) and per_step[h][q] > 0]
            ax.loglog(xs, ys, marker="o", label=label)
        bound = result.meta["bounds"].get(q)
        if bound is not None:
            ax.axhline(bound, color="grey", ls=":", lw=0.8, label="bound")
        ax.axvline(result.meta["default_step_s"] * 1e3, color="k", ls="--", lw=0.6)
        ax.set_xlabel("step h [ms]")
        ax.set_ylabel(f"max error in {q}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"Step-size convergence against h = {result.meta['reference_step_s'] * 1e3:g} ms "
                 f"({sum(c.passed for c in result.checks)}/{len(result.checks)} checks pass)",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


PLOTTERS = {
    "clutch_transmission": plot_clutch,
    "body_inertia": plot_inertia,
    "body_aero": plot_aero,
    "body_rolling": plot_rolling,
    "body_gravity": plot_gravity,
    "gear_sets": plot_gear_sets,
    "fuel_efficiency": plot_fuel,
    "step_convergence": plot_convergence,
}
