"""Every float literal a Python user writes is a number in a scenario file and in ``--set``
(PyYAML's YAML 1.1 reads 1e-6 as a string), and what afsmc writes reads back as it was."""

from __future__ import annotations

import pytest

from afsmc import log as mcaplog
from afsmc.cli import main
from afsmc.scenario.files import load_scenario, parse_overrides, scenario_from_dict, to_yaml
from afsmc.scenario.yaml_io import load_yaml

FORMS = ["1e-6", "1E3", ".5", "5.", "-2.5e+2", "+3E-2", "1.0e6", "1_000.5", "-.25", "7.5"]


@pytest.mark.parametrize("literal", FORMS)
def test_a_python_float_literal_is_a_float_in_a_scenario_file(literal, tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(f"name: s\ncontroller: {{type: smc36}}\ninitial: {{tip_offset: [{literal}, "
                    f"0.0]}}\nnominal: {{m1: {literal.lstrip('+-')}}}\n")
    scn = load_scenario(path)
    assert scn.initial.tip_offset[0] == float(literal)
    assert scn.nominal.m1 == abs(float(literal))


@pytest.mark.parametrize("literal", FORMS)
def test_a_python_float_literal_is_a_float_in_a_set_override(literal, tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("name: s\ncontroller: {type: smc36}\n")
    overrides = parse_overrides([f"initial.tip_offset=[{literal}, 0]",
                                 f"nominal.m2={literal.lstrip('+-')}"])
    scn = load_scenario(path, overrides)
    assert scn.initial.tip_offset[0] == float(literal)
    assert scn.nominal.m2 == abs(float(literal))


def test_a_run_of_a_duration_written_with_an_exponent_has_that_many_steps(tmp_path, capsys):
    out = tmp_path / "short.mcap"
    assert main(["run", "step1_smc", "--set", "duration=5e-3", "--set", "dt=1E-3", "--out",
                 str(out), "--quiet"]) == 0, capsys.readouterr().err
    t = mcaplog.read(out).result.t
    assert len(t) == 6 and t[-1] == pytest.approx(5e-3)  # t = 0, 1, ..., 5 ms


def test_words_and_integers_keep_their_types_and_a_string_like_a_float_round_trips():
    assert load_yaml("[e5, 1e, 1.2.3, 12, 0x1F, .inf, 1_0, abc]") == [
        "e5", "1e", "1.2.3", 12, 31, float("inf"), 10, "abc"]
    scn = scenario_from_dict({"name": "s", "description": "1e-6", "controller": {"type": "smc36"}})
    again = scenario_from_dict(load_yaml(to_yaml(scn)))
    assert again.description == "1e-6" and again == scn
