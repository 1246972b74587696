import math

import pytest

from afsmc.arm.params import TABLE1_NOMINAL, TABLE1_TRUE, ArmParams, InvalidParameter, Payload


def test_table1_holds_the_papers_true_and_estimated_values():
    assert TABLE1_TRUE.as_dict() == {"L1": 1.0, "L2": 0.8, "m1": 5.0, "m2": 4.0, "g": 9.8}
    assert TABLE1_NOMINAL.as_dict() == {"L1": 1.1, "L2": 0.9, "m1": 4.5, "m2": 3.5, "g": 9.8}


@pytest.mark.parametrize(
    "name, value", [("m1", 0.0), ("L2", -1.0), ("L1", math.nan), ("g", math.inf), ("m2", "4")]
)
def test_arm_params_reject_non_positive_or_non_finite_values(name, value):
    with pytest.raises(InvalidParameter) as info:
        TABLE1_TRUE.replace(**{name: value})
    assert info.value.field == name


def test_arm_params_are_frozen():
    with pytest.raises(AttributeError):
        TABLE1_TRUE.m1 = 3.0  # type: ignore[misc]


def test_payload_polar_form_places_the_contact_point_about_the_elbow():
    r, phi = Payload(1.0, (0.2, 0.0)).polar(0.8)
    assert (r, phi) == pytest.approx((1.0, 0.0))
    r, phi = Payload(1.0, (-0.8, 0.5)).polar(0.8)
    assert (r, phi) == pytest.approx((0.5, math.pi / 2))


def test_payload_rejects_negative_mass():
    with pytest.raises(InvalidParameter):
        Payload(-1.0)


def test_arm_params_accept_any_positive_arm():
    assert ArmParams(L1=2, L2=3, m1=1, m2=1).g == 9.8
