"""Figures (matplotlib only). Each function takes RunResults and returns a saved PNG path."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from afsmc.control.fuzzy import RuleBase, smf, zmf
from afsmc.sim.result import RunResult

__all__ = [
    "adaptive_gains",
    "field_label",
    "joint_torques",
    "memberships",
    "save",
    "tip_path",
    "tracking_errors",
]


DESIRED_ZORDER = 5  # the desired path above every trace
DETAIL_S = 0.05  # s: the torque detail window, 100 control steps at 0.5 ms


#: SI unit of a scenario field by its last name (for the axes of the sweep plots)
FIELD_UNITS = {
    "L1": "m", "L2": "m", "m1": "kg", "m2": "kg", "mass": "kg", "g": "m/s²", "offset": "m",
    "duration": "s", "dt": "s", "t": "s", "period": "s", "move_time": "s", "radius": "m",
    "centre": "m", "tip_offset": "m", "max_error": "m", "lambda": "1/s", "K": "N",
    "Gamma": "N", "beta": "N s/m", "delta": "N/m", "phi": "m/s", "half_width": "m/s",
    "half_range": "m/s", "gamma_width": "m/s", "zeta_min": "m/s", "Kp": "1/s²", "Kd": "1/s",
    "amplitude": "N", "omega": "rad/s", "phase": "rad", "torque_limit": "N m",
    "tip_position": "m", "tip_velocity": "m/s", "joint_position": "rad",
    "joint_velocity": "rad/s",
}


def field_label(key: str) -> str:
    """An axis label for a dotted scenario field: ``nominal.m1 (kg)``; list items by index
    (``disturbance.0.omega``) take the unit of their field."""
    leaf = next((p for p in reversed(key.split(".")) if not p.isdigit()), key)
    unit = FIELD_UNITS.get(leaf)
    return f"{key} ({unit})" if unit else key


def save(fig, path: Path | str) -> Path:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return p


def _label(r: RunResult, labels: Sequence[str] | None, i: int) -> str:
    return labels[i] if labels else f"{r.name} ({r.controller})"


def tip_path(results: Sequence[RunResult], path: Path | str, *, title: str = "",
             labels: Sequence[str] | None = None) -> Path:
    """Desired vs actual tip path in the task plane (paper Fig. 3); the desired path is drawn
    last, above the traces, so that it stays visible where they lie on it."""
    fig, ax = plt.subplots(figsize=(5.5, 5))
    for i, r in enumerate(results):
        ax.plot(r.x[:, 0], r.x[:, 1], lw=2.2, alpha=0.8, label=_label(r, labels, i), zorder=2)
    ax.plot(results[0].x_des[:, 0], results[0].x_des[:, 1], color="k", ls=(0, (4, 3)), lw=1.0,
            label="desired", zorder=DESIRED_ZORDER)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or "Tip path")
    return save(fig, path)


def _series_pair(results: Sequence[RunResult], path: Path | str, *, series: str,
                 names: tuple[str, ...], unit: str, title: str, labels: Sequence[str] | None,
                 zoom_after: float | None, detail: float | None = None) -> Path:
    """A column per axis or joint (``names``: 2 on the paper's arm, up to every joint of another
    arm) of ``series`` against time: the whole run, a row
    after ``zoom_after`` s, and a row of ``detail`` s from the middle of that window (or of the
    run) drawn step by step, where a band of switching resolves into single steps. The first
    run is drawn a little stronger; every y axis is labelled with its unit."""
    windows: list[tuple[str, float, float]] = [("", -np.inf, np.inf)]
    if zoom_after is not None:
        windows.append((f", t >= {zoom_after:g} s", zoom_after, np.inf))
    if detail is not None:
        end = float(results[0].t[-1])
        t0 = 0.5 * ((zoom_after if zoom_after is not None else 0.0) + end)
        t0 = max(0.0, min(t0, end - detail))
        windows.append((f", detail t = {t0:.3g}..{t0 + detail:.3g} s", t0, t0 + detail))
    cols = len(names)
    fig, axes = plt.subplots(len(windows), cols, figsize=(max(10.0, 3.6 * cols),
                                                          3.0 * len(windows)), squeeze=False)
    for i, r in enumerate(results):
        values = r.series[series]
        style = {"lw": 0.8, "alpha": 0.9 if i == 0 else 0.75}
        for row, (_, lo, hi) in enumerate(windows):
            inside = (r.t >= lo) & (r.t <= hi)
            step = {"drawstyle": "steps-post"} if np.isfinite(hi) else {}
            for j in range(min(cols, values.shape[1])):
                axes[row, j].plot(r.t[inside], values[inside, j], label=_label(r, labels, i),
                                  **style, **step)
    for j, name in enumerate(names):
        for row, (suffix, _, _) in enumerate(windows):
            a = axes[row, j]
            a.set_title(f"{name}{suffix}", fontsize=10)
            a.set_ylabel(f"{name} ({unit})")
            a.set_xlabel("t (s)")
            a.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, path)


def tracking_errors(results: Sequence[RunResult], path: Path | str, *, title: str = "",
                    labels: Sequence[str] | None = None, zoom_after: float | None = None) -> Path:
    """e_x, e_y (and e_z on a spatial arm) against time (paper Figs. 4, 6, 8, 12, 15); a zoomed
    row after the transient."""
    names = ("e_x", "e_y", "e_z")[:max(2, max(r.e.shape[1] for r in results))]
    return _series_pair(results, path, series="e", names=names, unit="m",
                        title=title or "Tracking error", labels=labels, zoom_after=zoom_after)


def joint_torques(results: Sequence[RunResult], path: Path | str, *, title: str = "",
                  labels: Sequence[str] | None = None, zoom_after: float | None = None,
                  detail: float | None = DETAIL_S) -> Path:
    """tau_1, tau_2 (every joint of another arm) against time (paper Figs. 5, 7, 9, 13, 16); a
    row after the transient and a ``detail`` s window step by step (SMC's torque is a solid
    band at full scale)."""
    joints = max(2, max(r.tau.shape[1] for r in results))
    names = tuple(f"tau_{j + 1}" for j in range(joints))
    return _series_pair(results, path, series="tau", names=names, unit="N m",
                        title=title or "Joint torques", labels=labels, zoom_after=zoom_after,
                        detail=detail)


def adaptive_gains(results: Sequence[RunResult], path: Path | str, *, term: str = "rho",
                   title: str = "", labels: Sequence[str] | None = None) -> Path:
    """The fuzzy gains rho_x, rho_y against time (paper Figs. 10, 14)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.2))
    for i, r in enumerate(results):
        if term not in r.terms:
            continue
        for j in range(2):
            axes[j].plot(r.t, r.terms[term][:, j], lw=0.8, label=_label(r, labels, i))
    for j, axis in enumerate("xy"):
        axes[j].set_title(f"{term}_{axis}")
        axes[j].set_ylabel(f"{term}_{axis} (N)")
        axes[j].set_xlabel("t (s)")
        axes[j].grid(alpha=0.3)
    if axes[0].get_lines():
        axes[0].legend(fontsize=8)
    fig.suptitle(title or "Fuzzy gains")
    fig.tight_layout()
    return save(fig, path)


def memberships(rule_bases: dict[str, RuleBase], path: Path | str, *,
                fsmc_half_width: float | None = 0.5) -> Path:
    """Membership functions on s: the FSMC's Z/S pair (eq. 49-50) and each Gaussian rule base
    (eq. 57; paper Figs. 1, 11)."""
    n = len(rule_bases) + (1 if fsmc_half_width else 0)
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 3.0), squeeze=False)
    k = 0
    if fsmc_half_width:
        s = np.linspace(-1.5 * fsmc_half_width, 1.5 * fsmc_half_width, 400)
        axes[0, 0].plot(s, zmf(s, fsmc_half_width), label="A1^1 (Z)")
        axes[0, 0].plot(s, smf(s, fsmc_half_width), label="A1^2 (S)")
        axes[0, 0].set_title("FSMC, eq. (49)-(50)")
        axes[0, 0].legend(fontsize=8)
        k = 1
    for name, rb in rule_bases.items():
        c, w = rb.centres[0], rb.widths[0]
        s = np.linspace(c.min() - 2 * w.max(), c.max() + 2 * w.max(), 400)
        for j, term in enumerate(rb.terms):
            axes[0, k].plot(s, np.exp(-(((s - c[j]) / w[j]) ** 2)), label=term)
        axes[0, k].set_title(f"{name}: {rb.size} Gaussian rules")
        axes[0, k].legend(fontsize=7, ncol=2)
        k += 1
    for a in axes[0]:
        a.set_xlabel("s (m/s)")
        a.set_ylabel("membership degree (1)")
        a.grid(alpha=0.3)
    fig.tight_layout()
    return save(fig, path)
