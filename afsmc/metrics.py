"""Metric definitions, one place, used by the report, compare, sweeps and tests.

All take arrays of shape (N, 2) (per axis or per joint) sampled every dt seconds and return
per-axis values of shape (2,), unless said otherwise.

- ``max_abs``: max |e| (m) or max |tau| (N m);
- ``rms``: sqrt(mean(e^2));
- ``total_variation``: sum_k |tau_{k+1} - tau_k| (N m);
- ``chattering_index``: per joint, C_j = 1/(N-1) sum_k |tau_j[k+1] - tau_j[k]| over N samples
  one control period apart (N m per control step) = TV / (N - 1). It is the one chattering
  number of afsmc: ``run``, ``compare``, sweep rows and the report all show C_1 and C_2 (keys
  ``chattering_1``, ``chattering_2``), never a sum or a mean over the joints. It needs every
  control step: ``chattering_index_of`` refuses a thinned series (NaN);
- ``high_frequency_power_fraction``: the share of the (mean-removed) torque's power above
  ``cutoff`` Hz (default 10 Hz, 10x the reference's frequency);
- ``control_effort``: integral of tau^2 dt (N^2 m^2 s);
- ``after``: the mask t >= t_transient that "after the transient" means (default: second half).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "CHATTER_CUTOFF_HZ",
    "after",
    "chattering_index",
    "chattering_index_of",
    "control_effort",
    "high_frequency_power_fraction",
    "max_abs",
    "rms",
    "summary",
    "total_variation",
]

CHATTER_CUTOFF_HZ = 10.0


def max_abs(x: np.ndarray) -> np.ndarray:
    return np.abs(x).max(axis=0) if len(x) else np.full(x.shape[1:], np.nan)


def rms(x: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(x * x, axis=0)) if len(x) else np.full(x.shape[1:], np.nan)


def total_variation(x: np.ndarray) -> np.ndarray:
    return np.abs(np.diff(x, axis=0)).sum(axis=0)


def chattering_index(tau: np.ndarray) -> np.ndarray:
    """C_j = mean |tau_j[k+1] - tau_j[k]| per control step (N m per step), shape (2,), for
    ``tau`` of shape (N, 2) sampled at every control step."""
    if len(tau) < 2:
        return np.zeros(tau.shape[1:])
    return total_variation(tau) / (len(tau) - 1)


def chattering_index_of(tau: np.ndarray, *, every: int = 1) -> np.ndarray:
    """``chattering_index`` of a series kept every ``every`` control steps: NaN unless
    ``every == 1``, since |Delta tau| over several steps is another quantity."""
    return chattering_index(tau) if every == 1 else np.full(tau.shape[1:], np.nan)


def high_frequency_power_fraction(
    tau: np.ndarray, dt: float, cutoff: float = CHATTER_CUTOFF_HZ
) -> np.ndarray:
    """Fraction of the torque's (mean-removed) power above ``cutoff`` Hz, per joint, in [0, 1]."""
    if len(tau) < 4:
        return np.zeros(tau.shape[1:])
    x = tau - tau.mean(axis=0)
    p = np.abs(np.fft.rfft(x, axis=0)) ** 2
    f = np.fft.rfftfreq(len(tau), dt)
    total = p.sum(axis=0)
    return np.where(total > 0, p[f > cutoff].sum(axis=0) / np.where(total > 0, total, 1), 0.0)


def control_effort(tau: np.ndarray, dt: float) -> np.ndarray:
    return (tau * tau).sum(axis=0) * dt


def after(t: np.ndarray, t_transient: float | None = None) -> np.ndarray:
    """Mask of the samples after the transient (default: the second half of the run)."""
    if t_transient is None:
        t_transient = 0.5 * (t[-1] if len(t) else 0.0)
    return t >= t_transient


#: the task axes' names: a point's x, y (z), then a pose's orientation error rx, ry, rz
POSE_AXES = ("x", "y", "z", "rx", "ry", "rz")
#: a pointed axis's (m = 5): its error across the axis, about the pointing frame's u and v
POINTING_AXES = ("x", "y", "z", "ru", "rv")


def axis_names(m: int) -> tuple[str, ...]:
    """The names of an m-axis task's axes (m = 2, 3: a point; 5: a pointed axis; 6: a pose);
    from the fourth on, the orientation's (rad)."""
    return POINTING_AXES if m == len(POINTING_AXES) else POSE_AXES[:m]


def summary(
    t: np.ndarray, e: np.ndarray, tau: np.ndarray, dt: float, t_transient: float | None = None,
    *, every: int = 1,
) -> dict[str, float]:
    """The standard metrics row (SI units) of one run of any arm (m task axes, n joints), as
    plain floats; ``every`` > 1 for samples kept every ``every`` control steps (``dt`` is then
    their spacing). Per task axis x, y (z): max |e| and RMS e after the transient, max |e| over
    the run; per joint j: max |tau_j| over the run and after the transient, chattering, the
    high-frequency power fraction and the effort (the last two of joints 1-2); ``rms_e`` and
    ``max_e``, the RMS and the largest of the Euclidean |e| after the transient. A pose task
    (m = 6): the axes rx, ry, rz too (rad; a pointed axis's, m = 5: ru, rv), ``rms_e`` and
    ``max_e`` of the tool point alone, ``max_e_o`` the largest orientation error |e_o| (rad)
    after the transient."""
    late = after(t, t_transient)
    me, re, me_all = max_abs(e[late]), rms(e[late]), max_abs(e)
    mt, ci = max_abs(tau), chattering_index_of(tau[late], every=every)
    mt_late = max_abs(tau[late])
    hf = high_frequency_power_fraction(tau[late], dt)
    eff = control_effort(tau, dt)
    row: dict[str, float] = {
        "max_abs_e_x": float(me[0]),
        "max_abs_e_y": float(me[1]),
        "rms_e_x": float(re[0]),
        "rms_e_y": float(re[1]),
        "rms_e": float(np.sqrt(np.mean(np.sum(e[late] ** 2, axis=1)))) if late.any() else np.nan,
        "max_abs_e_x_all": float(me_all[0]),
        "max_abs_e_y_all": float(me_all[1]),
        "max_abs_tau_1": float(mt[0]),
        "max_abs_tau_2": float(mt[1]),
        "max_abs_tau_1_late": float(mt_late[0]),
        "max_abs_tau_2_late": float(mt_late[1]),
        "max_abs_tau": float(mt.max()),
        "chattering_1": float(ci[0]),
        "chattering_2": float(ci[1]),
        "hf_power_1": float(hf[0]),
        "hf_power_2": float(hf[1]),
        "effort_1": float(eff[0]),
        "effort_2": float(eff[1]),
        "t_transient": float(t[late][0]) if late.any() else float("nan"),
    }
    names = axis_names(e.shape[1])
    for i in range(2, e.shape[1]):  # the third task axis; a pose's orientation error (rad)
        name = names[i]
        row[f"max_abs_e_{name}"], row[f"rms_e_{name}"] = float(me[i]), float(re[i])
    if e.shape[1] > 3:  # the Euclidean errors of the position and orientation
        point, turn = e[late][:, :3], e[late][:, 3:]
        row["rms_e"] = float(np.sqrt(np.mean(np.sum(point**2, axis=1)))) if late.any() else \
            np.nan
        row["max_e_o"] = float(np.linalg.norm(turn, axis=1).max()) if late.any() else np.nan
        e = e[:, :3]
    for j in range(2, tau.shape[1]):  # every joint beyond the second
        row[f"max_abs_tau_{j + 1}"] = float(mt[j])
        row[f"max_abs_tau_{j + 1}_late"] = float(mt_late[j])
        row[f"chattering_{j + 1}"] = float(ci[j])
    row["max_e"] = float(np.linalg.norm(e[late], axis=1).max()) if late.any() else np.nan
    return row
