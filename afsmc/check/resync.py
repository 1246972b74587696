"""The rerun restarted from each logged state: the check that a chattering closed loop leaves.

The analytic rerun (``afsmc.check.rerun``) runs the scenario from t = 0 and compares it with the
log at every logged row. MuJoCo and the analytic plant agree to the last bit or so per step; a
closed loop that amplifies such a difference (a control period too long for the boundary layer
to hold s, so that the law's gain K / phi drives a limit cycle) carries it up to the
tolerances: the two trajectories part although the log is right (issue 23: 1e-16 to 1e-8 rad in
about 160 control steps, ~10x per 30 steps).

The synced rerun removes the amplification without trusting the log: the same closed loop (the
scenario's law, noise, quantization, delay, torque limits, payload events) runs on the analytic
plant, but at each logged row the plant is put back on the logged state, so the controller sees
exactly the measurement the logged run's controller saw. Each row then checks one stretch of
``log.every`` control steps: the torque the law computes there against the logged one, and the
state the analytic plant reaches from the previous row against the logged state. Nothing carries
from one row to the next but the law's own state, which the law computes itself (adaptive states
integrate the measured s; they do not amplify), so a genuine log agrees at every row to a few
steps of arithmetic, and a log with a wrong torque, state or model fails at the row it is wrong.
Row 0 is not checked here (its state is the logged one by construction): the rerun from t = 0
checks it.
"""

from __future__ import annotations

import math

import numpy as np

from afsmc.check.checks import Check
from afsmc.check.rerun import COMPARED, rerun_checks, rerun_residuals
from afsmc.check.tolerances import TOLERANCES
from afsmc.sim.plant import AnalyticPlant, Observation
from afsmc.sim.result import RunResult

__all__ = ["SyncedPlant", "parted_rerun_checks", "synced_residuals"]


class SyncedPlant:
    """An analytic plant put back on the logged state at each logged row (control steps 0,
    ``every``, 2 ``every``, ...); ``reached_q[i]``, ``reached_x[i]``: where it had got to at row
    i before that (NaN at row 0 and at rows not reached)."""

    def __init__(self, plant: AnalyticPlant, log: RunResult, *, every: int) -> None:
        self._plant, self._log, self._every = plant, log, every
        self._k = -1
        self.reached_q = np.full((log.steps, 2), math.nan)
        self.reached_x = np.full((log.steps, 2), math.nan)

    @property
    def true_params(self):
        return self._plant.true_params

    @property
    def payload(self):
        return self._plant.payload

    @property
    def timestep(self) -> float:
        return self._plant.timestep

    def reset(self, q: np.ndarray, qd: np.ndarray) -> None:
        self._plant.reset(q, qd)
        self._k = -1

    def observe(self) -> Observation:
        """The plant's state; at a logged row, the logged one (the plant is put back on it)."""
        self._k += 1
        row, off = divmod(self._k, self._every)
        log = self._log
        if off or row >= log.steps:
            return self._plant.observe()
        if row > 0:
            reached = self._plant.observe()
            self.reached_q[row], self.reached_x[row] = reached.q, reached.x
        self._plant.reset(log.q[row], log.qd[row])
        return Observation(log.q[row].copy(), log.qd[row].copy(), log.x[row].copy(),
                           log.xd[row].copy())

    def generalized_force(self, F_ext: np.ndarray) -> np.ndarray:
        return self._plant.generalized_force(F_ext)

    def step(self, tau: np.ndarray, tau_ext: np.ndarray) -> None:
        self._plant.step(tau, tau_ext)

    def set_payload(self, payload) -> None:
        self._plant.set_payload(payload)


def synced_residuals(scn, log: RunResult, *, every: int) -> dict[str, np.ndarray]:
    """Per logged row, |synced rerun - log| of q (rad), x (m) and tau (N m), max over the two
    components (``{"q": (n,), "x": (n,), "tau": (n,)}``; q and x are 0 at row 0, and every
    residual is inf at a row the synced rerun does not reach)."""
    from afsmc.scenario.build import build
    from afsmc.sim.simulate import simulate

    setup = build(scn.model_copy(update={"plant": scn.plant.model_copy(
        update={"backend": "analytic"})}))
    if not isinstance(setup.plant, AnalyticPlant):  # pragma: no cover - make_plant's contract
        raise TypeError(f"the analytic backend built a {type(setup.plant).__name__}")
    synced = SyncedPlant(setup.plant, log, every=every)
    setup.plant = synced
    rerun = simulate(**setup.simulate_kwargs(), engine="readable")
    at = np.arange(log.steps) * every
    reached = at < rerun.steps
    res = {"q": np.abs(synced.reached_q - log.q).max(axis=1),
           "x": np.abs(synced.reached_x - log.x).max(axis=1),
           "tau": np.full(log.steps, math.inf)}
    res["tau"][reached] = np.abs(rerun.tau[at[reached]] - log.tau[reached]).max(axis=1)
    res["q"][0] = res["x"][0] = 0.0
    for key in ("q", "x"):
        res[key][~np.isfinite(res[key]) | ~reached] = math.inf
    return res


def parted_rerun_checks(scn, log: RunResult, rerun: RunResult, *, every: int, parted: int
                        ) -> tuple[list[Check], list[str]]:
    """The rerun checks of a log from which the rerun from t = 0 parts at logged row ``parted``
    (> 0): that rerun before it, and the synced rerun at every row; the note says where the
    comparison from t = 0 stopped, why, and what the synced rerun found."""
    res = synced_residuals(scn, log, every=every)
    step = parted * every
    checks, notes = rerun_checks(log, rerun, every=every, before_step=step, synced=res)
    _, free = rerun_residuals(log, rerun, every=every)
    over = ", ".join(f"{name} {free[key][parted]:.3g} > {TOLERANCES[name]:g}"
                     for name, key in COMPARED.items() if free[key][parted] > TOLERANCES[name])
    t = float(rerun.t[step])
    worst = {name: float(res[key].max()) for name, key in COMPARED.items()}
    found = (f"q {worst['trajectory_q']:.2g} rad, tip {worst['trajectory_tip']:.2g} m, tau "
             f"{worst['trajectory_tau']:.2g} N m")
    if all(c.ok for c in checks):
        why = (f"the rerun from t = 0 parts from the log at t = {t:.6g} s ({over}), while the "
               f"rerun restarted at every logged state agrees with it at every row ({found}): "
               "the closed loop amplifies the last-bit differences between MuJoCo and the "
               f"analytic plant, so the rerun from t = 0 is compared before t = {t:.6g} s and "
               "the restarted rerun at every row")
    else:
        bad = np.flatnonzero(np.maximum.reduce([res[key] / TOLERANCES[name]
                                                for name, key in COMPARED.items()]) > 1.0)
        at = f"first at t = {log.t[bad[0]]:.6g} s" if len(bad) else "before it"
        why = (f"the rerun from t = 0 parts from the log at t = {t:.6g} s ({over}), and the "
               f"rerun restarted at every logged state disagrees with it too ({at}; {found}): "
               "the log is not this scenario's closed loop")
    return checks, [*notes, why]
