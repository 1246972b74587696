"""The ``scipy.integrate.solve_ivp`` alternatives that ``afsmc bench`` compares ``simulate()``
with: the closed loop as one continuous ODE, and the same sampled-data loop with a plant that
integrates each control period by one solve_ivp call. Both reuse the plant (measurement,
disturbance mapping, eq. (1)), the controller's own pieces and the runner: nothing of the loop
is written again here."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

__all__ = ["SolveIvpPlant", "solve_ivp_closed_loop", "solve_ivp_per_period"]


class _OverBudget(Exception):
    pass


def _deterministic_disturbance(scn):
    """T_dX(t) at any t from the scenario's own disturbance terms (no noise terms)."""
    from afsmc.scenario.build import make_disturbances
    from afsmc.sim.disturbances import WhiteNoise

    terms = make_disturbances(scn.disturbance, 2)
    if any(isinstance(d, WhiteNoise) for d in terms):
        raise ValueError("solve_ivp_closed_loop: the disturbance must be deterministic")
    rng = np.random.default_rng(0)
    return lambda t: sum((d.T_dX(np.array([t]), rng)[0] for d in terms), np.zeros(2))


def solve_ivp_closed_loop(scn, *, rtol: float = 1e-6, atol: float = 1e-9,
                          budget_s: float | None = None) -> dict[str, Any]:
    """The same closed loop as one continuous ODE y = (q, qd, state), integrated by
    ``scipy.integrate.solve_ivp`` (RK45) on the analytic plant: the plant measures and maps the
    disturbance, the controller's own pieces (model, sliding, force, rate) give the law inside
    the right-hand side.

    A sgn(s) law makes this ODE discontinuous on s = 0 (a Filippov system): RK45 keeps
    rejecting steps across the switching surface and crawls. ``budget_s`` stops it after that
    many seconds of wall time. Returns {finished, t_reached, seconds, nfev, q_end, sol}.
    """
    from scipy.integrate import solve_ivp

    from afsmc.scenario.build import build
    from afsmc.sim.plant import AnalyticPlant

    setup = build(scn)
    ctrl, traj = setup.controller, setup.trajectory
    plant = AnalyticPlant(setup.plant.true_params, timestep=scn.dt)
    T_dX = _deterministic_disturbance(scn)
    ns = ctrl.state.size
    reached = [0.0, 0]
    t0 = time.perf_counter()

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        reached[0], reached[1] = max(reached[0], t), reached[1] + 1
        if budget_s is not None and time.perf_counter() - t0 > budget_s:
            raise _OverBudget
        plant.reset(y[0:2], y[2:4])
        ctrl.state = y[4:]
        obs = plant.observe()
        x_d, xd_d, xdd_d = (a[0] for a in traj.sample(np.array([t])))
        model = ctrl.model(obs.q, obs.qd)
        sl = ctrl.sliding(model, obs.x, obs.xd, x_d, xd_d, xdd_d)
        F, _ = ctrl.force(sl, model)
        tau = model.J.T @ F + plant.generalized_force(-T_dX(t))
        return np.concatenate([obs.qd, plant.acceleration(obs.q, obs.qd, tau),
                               ctrl.rate(sl) if ns else np.zeros(0)])

    y0 = np.concatenate([setup.q0, setup.qd0, ctrl.state])
    try:
        sol = solve_ivp(rhs, (0.0, scn.duration), y0, method="RK45", rtol=rtol, atol=atol)
    except _OverBudget:
        return {"finished": False, "t_reached": reached[0], "nfev": reached[1],
                "seconds": time.perf_counter() - t0, "q_end": None, "sol": None}
    return {"finished": sol.status == 0, "t_reached": float(sol.t[-1]), "nfev": int(sol.nfev),
            "seconds": time.perf_counter() - t0, "q_end": sol.y[0:2, -1], "sol": sol}


class SolveIvpPlant:
    """The analytic plant with each step integrated by one ``solve_ivp`` (RK45, rtol 1e-6)
    call instead of RK4: ``simulate()`` runs it like any plant (the readable loop)."""

    def __init__(self, true_params, *, timestep: float, payload=None) -> None:
        from afsmc.sim.plant import AnalyticPlant

        self._plant = AnalyticPlant(true_params, timestep=timestep, payload=payload)
        self.nfev = 0

    def __getattr__(self, name: str):
        return getattr(self._plant, name)

    def step(self, tau: np.ndarray, tau_ext: np.ndarray) -> None:
        from scipy.integrate import solve_ivp

        p = self._plant
        u = tau + tau_ext
        sol = solve_ivp(lambda _t, y: np.concatenate([y[2:], p.acceleration(y[:2], y[2:], u)]),
                        (0.0, p.timestep), np.concatenate([p.q, p.qd]), method="RK45",
                        rtol=1e-6, atol=1e-9)
        self.nfev += int(sol.nfev)
        p.reset(sol.y[:2, -1], sol.y[2:, -1])


def solve_ivp_per_period(scn) -> dict[str, Any]:
    """``simulate()`` of the scenario on a ``SolveIvpPlant`` (the same sampled-data loop, one
    RK45 solve per control period). Returns {seconds, nfev, q}: q (N, 2) at the control
    instants."""
    from afsmc.scenario.build import build
    from afsmc.sim.simulate import simulate

    setup = build(scn)
    plant = SolveIvpPlant(setup.plant.true_params, timestep=scn.dt, payload=setup.plant.payload)
    t0 = time.perf_counter()
    result = simulate(**{**setup.simulate_kwargs(), "plant": plant})
    return {"seconds": time.perf_counter() - t0, "nfev": plant.nfev, "q": result.q}
