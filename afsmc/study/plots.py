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
    "joint_torques",
    "memberships",
    "save",
    "tip_path",
    "tracking_errors",
]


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
    """Desired vs actual tip path in the task plane (paper Fig. 3)."""
    fig, ax = plt.subplots(figsize=(5.5, 5))
    ax.plot(results[0].x_des[:, 0], results[0].x_des[:, 1], "k--", lw=1.5, label="desired")
    for i, r in enumerate(results):
        ax.plot(r.x[:, 0], r.x[:, 1], lw=1, label=_label(r, labels, i))
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title or "Tip path")
    return save(fig, path)


def _series_pair(results: Sequence[RunResult], path: Path | str, *, series: str,
                 names: tuple[str, str], title: str, labels: Sequence[str] | None,
                 zoom_after: float | None) -> Path:
    """Two panels (one per axis or joint) of ``series`` against time, and a zoomed row after
    ``zoom_after`` s; the first run drawn a little stronger."""
    rows = 2 if zoom_after is not None else 1
    fig, axes = plt.subplots(rows, 2, figsize=(10, 3.2 * rows), squeeze=False)
    for i, r in enumerate(results):
        values = r.series[series]
        style = {"lw": 0.8, "alpha": 0.9 if i == 0 else 0.75}
        for j in range(2):
            axes[0, j].plot(r.t, values[:, j], label=_label(r, labels, i), **style)
            if zoom_after is not None:
                late = r.t >= zoom_after
                axes[1, j].plot(r.t[late], values[late, j], **style)
    for j, name in enumerate(names):
        axes[0, j].set_title(name)
        if zoom_after is not None:
            axes[1, j].set_title(f"{name}, t >= {zoom_after:g} s")
        for a in axes[:, j]:
            a.set_xlabel("t (s)")
            a.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return save(fig, path)


def tracking_errors(results: Sequence[RunResult], path: Path | str, *, title: str = "",
                    labels: Sequence[str] | None = None, zoom_after: float | None = None) -> Path:
    """e_x, e_y against time (paper Figs. 4, 6, 8, 12, 15); a zoomed row after the transient."""
    return _series_pair(results, path, series="e", names=("e_x (m)", "e_y (m)"),
                        title=title or "Tracking error", labels=labels, zoom_after=zoom_after)


def joint_torques(results: Sequence[RunResult], path: Path | str, *, title: str = "",
                  labels: Sequence[str] | None = None, zoom_after: float | None = None) -> Path:
    """tau_1, tau_2 against time (paper Figs. 5, 7, 9, 13, 16); a row after the transient."""
    return _series_pair(results, path, series="tau", names=("tau_1 (N m)", "tau_2 (N m)"),
                        title=title or "Joint torques", labels=labels, zoom_after=zoom_after)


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
        axes[j].set_title(f"{term}_{axis} (N)")
        axes[j].set_xlabel("t (s)")
        axes[j].grid(alpha=0.3)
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
        a.grid(alpha=0.3)
    fig.tight_layout()
    return save(fig, path)
