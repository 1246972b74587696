"""One scenario schema for every arm: the arm's source gives its own keys and defaults, and the
keys every arm shares mean the same on each."""

from __future__ import annotations

import numpy as np
import pytest

from afsmc.errors import UserError
from afsmc.scenario.build import build, run
from afsmc.scenario.files import scenario_from_dict, to_yaml
from afsmc.scenario.sources import nominal_params
from afsmc.scenario.yaml_io import load_yaml
from tests.helpers import shipped


def test_the_paper_arm_is_the_default_arm_with_table_1_as_its_defaults():
    scn = scenario_from_dict({"name": "bare", "controller": {"type": "smc"}})
    assert scn.plant.arm == "two_link_elbow"
    assert (scn.plant.L1, scn.plant.L2, scn.plant.m1, scn.plant.m2) == (1.0, 0.8, 5.0, 4.0)
    assert (scn.nominal.L1, scn.nominal.L2, scn.nominal.m1, scn.nominal.m2) == (1.1, 0.9, 4.5,
                                                                                3.5)
    assert scn.initial.tip_offset == [0.02, -0.02]


def test_a_per_body_nominal_on_the_paper_arm_is_its_estimates_scaled():
    by_keys = shipped("paper/step3_2_afsmc80.yaml", duration=0.2,
                      **{"nominal.L1": 1.0, "nominal.m2": 4.0})
    by_bodies = shipped("paper/step3_2_afsmc80.yaml", duration=0.2,
                        **{"nominal.L1": 0.5, "nominal.m2": 2.0, "nominal.bodies":
                           {"link1": {"length_scale": 2.0}, "link2": {"mass_scale": 2.0}}})
    assert nominal_params(by_keys) == nominal_params(by_bodies)
    a, b = run(by_keys), run(by_bodies)
    np.testing.assert_array_equal(a.tau, b.tau)


def test_a_global_scale_on_the_paper_arm_scales_every_estimate():
    scn = shipped("paper/step1_smc.yaml", **{"nominal.mass_scale": 0.5,
                                              "nominal.length_scale": 2.0})
    hat = nominal_params(scn)
    assert (hat.m1, hat.m2, hat.L1, hat.L2) == pytest.approx((2.25, 1.75, 2.2, 1.8))


@pytest.mark.parametrize("key, value, needle", [
    ("nominal.inertia_scale", 2.0, "point masses"),
    ("nominal.bodies", {"link3": {"mass_scale": 2.0}}, "nominal.bodies.link3"),
    ("trajectory.manipulability_margin", 0.05, "singularity_margin"),
])
def test_the_paper_arm_refuses_what_its_model_cannot_hold(key, value, needle):
    with pytest.raises(UserError, match=needle):
        shipped("paper/step1_smc.yaml", **{key: value})


@pytest.mark.parametrize("key, value, needle", [
    ("plant.m2", 3.0, "plant.m2: a key of the paper's two_link_elbow arm"),
    ("nominal.L1", 1.0, "nominal.L1: a key of the paper's"),
    ("initial.elbow", -1, "initial.elbow"),
    ("trajectory.singularity_margin", 0.1, "trajectory.singularity_margin"),
])
def test_an_mjcf_arm_refuses_the_paper_arms_own_keys(key, value, needle):
    with pytest.raises(UserError, match=needle):
        shipped("arms/puma_circle.yaml", **{key: value})


def test_an_mjcf_arm_keeps_its_own_defaults():
    scn = shipped("arms/three_link_circle.yaml")
    raw = load_yaml(to_yaml(scn))
    assert scn.trajectory.manipulability_margin == 0.02
    assert raw["plant"]["L1"] is None and raw["trajectory"]["singularity_margin"] is None
    assert scenario_from_dict(raw) == scn  # the resolved scenario reads back as itself


def test_the_resolved_paper_scenario_reads_back_as_itself():
    scn = shipped("payload_grasp.yaml")
    assert scenario_from_dict(load_yaml(to_yaml(scn))) == scn


def test_a_vector_of_the_wrong_dimension_names_the_field_and_the_axes():
    with pytest.raises(UserError, match=r"disturbance.0.amplitude: give 3 numbers"):
        build(shipped("arms/puma_circle.yaml", disturbance=[{"type": "sine"}]))


def test_sensor_noise_is_one_draw_of_the_seed_on_every_arm():
    """The (x, xd, q, qd) noise of a step: one row of one standard-normal draw, split by the
    arm's widths (2, 2, 2, 2 on the paper arm; 3, 3, 6, 6 on the PUMA)."""
    for name, widths in (("paper/step1_smc.yaml", (2, 2, 2, 2)),
                         ("arms/puma_circle.yaml", (3, 3, 6, 6))):
        scn = shipped(name, duration=0.01, seed=7, **{"noise.tip_position": 1.0,
                                                       "noise.joint_velocity": 1.0})
        noise = build(scn).sensor_noise
        assert tuple(a.shape[1] for a in noise) == widths
        assert not noise[1].any() and not noise[2].any()  # their sigma is 0
        assert abs(noise[0].std() - 1.0) < 0.5


def test_the_report_calls_the_paper_plant_eq_1_whichever_way_a_default_is_written():
    from afsmc.paper.settings import _plant_effects

    for changes in ({}, {"plant.joint_damping": [0.0, 0.0], "plant.links": "point"}):
        assert _plant_effects(shipped("paper/step1_smc.yaml", **changes)).startswith("none")
    rod = shipped("paper/step1_smc.yaml", **{"plant.links": "rod"})
    assert _plant_effects(rod) == "links = rod"
