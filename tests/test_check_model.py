"""The static model check sees every force outside eq. (1): the full forward dynamics.

M, bias, J and the tip alone cannot see joint damping, springs, friction loss or gravity
compensation; MuJoCo's qacc under applied torques, against the analytic M^-1 (u - h), can.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from afsmc.arm.mjcf import build_spec
from afsmc.arm.params import TABLE1_TRUE, Payload
from afsmc.check.model_check import TOLERANCE, compare_model, sample_states
from afsmc.cli import main


def _damping(spec):
    spec.joint("q1").damping = [0.05, 0.0, 0.0]  # N m s/rad (linear term)


def _armature(spec):
    spec.joint("q2").armature = 0.01  # kg m^2


def _frictionloss(spec):
    spec.joint("q1").frictionloss = 0.1  # N m


def _stiffness(spec):
    spec.joint("q2").stiffness = [0.5, 0.0, 0.0]  # N m/rad, spring to q2 = 0 (linear term)


def _gravcomp(spec):
    spec.body("link2").gravcomp = 0.01  # 1 % of link 2's weight compensated


def _gear(spec):
    spec.actuator("tau1").gear[0] = 1.001


EXTRA_FORCES = {"joint damping": _damping, "armature": _armature,
                "friction loss": _frictionloss, "joint spring": _stiffness,
                "gravity compensation": _gravcomp, "actuator gear": _gear}


def _edited_model(edit=None, payload=None) -> mujoco.MjModel:
    spec = build_spec(TABLE1_TRUE, payload=payload)
    if edit is not None:
        edit(spec)
    return spec.compile()


def test_the_shipped_arm_passes_the_forward_dynamics_comparison():
    dev = compare_model(_edited_model(), TABLE1_TRUE, sample_states(100, seed=4))
    assert dev.torques == 100
    assert dev.forward_dynamics <= TOLERANCE / 5, dev


def test_a_grasped_payload_passes_the_forward_dynamics_comparison():
    payload = Payload(2.0, (0.1, -0.05))
    dev = compare_model(_edited_model(payload=payload), TABLE1_TRUE, sample_states(50, seed=5),
                        payload=payload)
    assert dev.forward_dynamics <= TOLERANCE / 5, dev


@pytest.mark.parametrize("edit", EXTRA_FORCES.values(), ids=EXTRA_FORCES.keys())
def test_a_small_force_outside_eq1_fails_the_forward_dynamics_comparison(edit):
    dev = compare_model(_edited_model(edit), TABLE1_TRUE, sample_states(30, seed=6))
    assert dev.forward_dynamics > 1e3 * TOLERANCE, dev
    assert not dev.ok()


@pytest.mark.parametrize("edit", [_damping, _frictionloss, _stiffness, _gravcomp],
                         ids=["joint damping", "friction loss", "joint spring",
                              "gravity compensation"])
def test_the_eq1_terms_alone_are_blind_to_passive_forces(edit):
    """Why the forward dynamics are compared: M, bias, J and tip pass these models."""
    assert compare_model(_edited_model(edit), TABLE1_TRUE, sample_states(30, seed=6)).terms \
        <= TOLERANCE


def test_the_logged_torques_are_tried_as_well_as_random_ones():
    states = sample_states(10, seed=8)
    torques = [(np.array([50.0, -40.0]), np.array([-3.0, 2.0])) for _ in states]
    dev = compare_model(_edited_model(), TABLE1_TRUE, states, torques=torques)
    assert dev.torques == 20 and dev.ok()


def test_check_model_reports_the_forward_dynamics_and_fails_a_damped_model(tmp_path, capsys):
    spec = build_spec(TABLE1_TRUE)
    _damping(spec)
    spec.compile()
    path = tmp_path / "damped.xml"
    path.write_text(spec.to_xml())
    assert main(["check-model", str(path), "--samples", "20"]) == 1
    out = capsys.readouterr().out
    assert "qacc (mj_forward)" in out and "FAIL" in out
    assert main(["check-model", "--samples", "20"]) == 0
