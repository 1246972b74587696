"""The paper's open choices are declared once (afsmc/paper/choices.py): docs/paper.md lists
exactly that declaration, our readings are what the shipped paper scenarios run, and every
value a search may take is a valid, reachable scenario that leaves the paper's stated values
alone."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from afsmc.paper.choices import CHOICES, DOC_BEGIN, DOC_END, markdown, overrides, readings
from afsmc.scenario.files import apply_overrides, scenario_from_dict
from afsmc.scenario.runs import check_scenario as preflight
from afsmc.study.shared import PAPER_LAWS, paper_raw

DOC = Path(__file__).parents[1] / "docs" / "paper.md"


def test_docs_paper_lists_every_open_choice_as_declared():
    text = DOC.read_text(encoding="utf-8")
    generated = text.split(DOC_BEGIN, 1)[1].split(DOC_END, 1)[0].strip()
    assert generated == markdown(), (
        "docs/paper.md is stale: run python -c 'from afsmc.paper.choices import update_doc; "
        "update_doc()'")
    for c in CHOICES:
        assert f"(`{c.key}`)" in generated and c.range_why.replace("|", "\\|") in generated


@pytest.mark.parametrize("law", PAPER_LAWS)
def test_our_readings_are_what_the_shipped_paper_scenarios_run(law):
    shipped = scenario_from_dict(paper_raw(law)).model_dump()
    read = scenario_from_dict(apply_overrides(paper_raw(law),
                                              list(overrides(law, readings()).items())))
    assert read.model_dump() == shipped


def test_every_searched_choice_has_a_range_that_contains_our_reading():
    for name, value in readings().items():
        c = next(c for c in CHOICES if c.key == name.split(".")[-1])
        assert c.range_why and c.why
        if c.options:
            assert value in c.options, name
        else:
            assert c.low is not None and c.high is not None and c.low <= value <= c.high, name


def test_no_open_choice_touches_a_value_the_paper_states():
    stated = ("plant.", "nominal.", "controller.K", "controller.lambda", "controller.beta",
              "controller.rules.count", "controller.half_width", "disturbance.0.omega")
    for law in PAPER_LAWS:
        for key in overrides(law, readings()):
            assert not key.startswith(stated) or key == "plant.substeps", key


def _limits(key: str) -> tuple[float, float]:
    c = next(c for c in CHOICES if c.key == key)
    assert c.low is not None and c.high is not None
    return c.low, c.high


def test_every_circle_and_start_in_the_declared_ranges_is_reachable_away_from_the_singularity():
    corners = itertools.product(*(_limits(k) for k in ("centre_x", "centre_y", "radius",
                                                        "offset_x", "offset_y")))
    for cx, cy, r, ox, oy in corners:
        values = dict(readings(), centre_x=cx, centre_y=cy, radius=r, offset_x=ox, offset_y=oy)
        raw = apply_overrides(paper_raw("afsmc80"), list(overrides("afsmc80", values).items()))
        preflight(scenario_from_dict(raw))  # raises UserError when unreachable or singular
