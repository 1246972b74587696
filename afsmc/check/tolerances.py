"""The largest residual each check of ``afsmc validate`` accepts, with what was measured.

SI units unless marked relative. "measured" is the largest value over fresh 10 s logs of the
five paper scenarios (log.every 1 and 10), payload_grasp and tool_change; the docs' validation
page (docs/validation.md) shows each tolerance. Each tolerance sits one to six
orders of magnitude above what was measured and at least three below what a one-percent error
(or a 0.05 N m s/rad joint damping) produces.
"""

from __future__ import annotations

__all__ = ["TOLERANCES"]

TOLERANCES = {
    # model: the attached MuJoCo model against the analytic model
    "model": 1e-8,  # relative: M, bias, J, tip (measured: <= 3.9e-10, the 1e-9 kg m^2 inertias)
    "forward_dynamics": 1e-8,  # relative unexplained force (measured: <= 6.0e-10)
    # log: the log's rows through the analytic kinematics
    "tip_sensor": 1e-12,  # m (measured: <= 6.7e-16)
    "tau_ext": 1e-9,  # N m (measured: <= 4.4e-15)
    # dynamic: the logged motion against eq. (1)
    "replay_q": 1e-12,  # rad per control step (measured: <= 5.8e-15)
    "replay_qd": 1e-9,  # rad/s per control step (measured: <= 2.3e-11)
    "trajectory_t": 1e-9,  # s, logged times against the rerun's (measured: 0)
    "trajectory_q": 1e-8,  # rad over the run (measured: <= 7.6e-12)
    "trajectory_tip": 1e-8,  # m over the run (measured: <= 1.1e-11)
    "trajectory_tau": 1e-5,  # N m over the run (measured: <= 3.5e-7)
}
