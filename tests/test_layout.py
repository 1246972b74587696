"""Foxglove layouts: made for each law's log, every path resolves; titles, units, heights."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from afsmc.cli import main
from afsmc.log.logged_run import run_and_log
from afsmc.view.layouts import FLOATING_LEGEND_MAX, generic_layout, layout_for_log, message_paths

from .helpers import ALL_CONTROLLER_SCENARIOS, shipped

_STEP = re.compile(r"\.([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]")


def resolve(path: str, first_messages: dict) -> float:
    """The value a Foxglove message path like /task.e[0] names in a decoded message."""
    topic = "/" + re.split(r"[.\[]", path[1:], maxsplit=1)[0]
    rest = path[len(topic):]
    value = first_messages[topic]
    pos = 0
    for m in _STEP.finditer(rest):
        assert m.start() == pos, f"{path}: cannot parse at {rest[pos:]!r}"
        value = getattr(value, m.group(1)) if m.group(1) else value[int(m.group(2))]
        pos = m.end()
    assert pos == len(rest), path
    return float(value)


def first_messages(path: Path) -> dict:
    out: dict = {}
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, decoded in reader.iter_decoded_messages():
            out.setdefault(channel.topic, decoded)
    return out


def leaf_shares(node, share: float = 100.0, out: dict | None = None) -> dict[str, float]:
    out = {} if out is None else out
    if isinstance(node, str):
        out[node] = share
        return out
    p = node.get("splitPercentage", 50.0)
    leaf_shares(node["first"], share * p / 100, out)
    leaf_shares(node["second"], share * (100 - p) / 100, out)
    return out


@pytest.fixture(scope="module")
def law_logs(tmp_path_factory):
    root = tmp_path_factory.mktemp("layout_logs")
    return {law: run_and_log(shipped(rel, duration=0.01), root / f"{law}.mcap").path
            for law, rel in ALL_CONTROLLER_SCENARIOS.items()}


@pytest.mark.parametrize("law", sorted(ALL_CONTROLLER_SCENARIOS))
def test_every_message_path_of_a_laws_layout_resolves_in_its_log(law, law_logs):
    layout = layout_for_log(law_logs[law])
    messages = first_messages(law_logs[law])
    paths = message_paths(layout)
    assert len(paths) == len(set(paths))  # no series twice
    for path in paths:
        resolve(path, messages)
    data = messages["/control"]
    terms = [f.name for f in data.DESCRIPTOR.fields][3:]
    assert all(f"/control.{name}[0]" in paths for name in terms)  # the law's own terms
    labels = [f.name for f in messages["/adaptation"].state.DESCRIPTOR.fields]
    assert all(f"/adaptation.state.{label}" in paths for label in labels)


def test_the_adaptive_laws_get_their_state_plotted_and_the_others_no_empty_plot(law_logs):
    afsmc80 = message_paths(layout_for_log(law_logs["afsmc80"]))
    smc = message_paths(layout_for_log(law_logs["smc36"]))
    assert any(p.startswith("/adaptation.state.eta_") for p in afsmc80)
    assert not any(p.startswith(("/adaptation", "/control.rho")) for p in smc)


@pytest.mark.parametrize("make", [generic_layout, lambda: None], ids=["generic", "afsmc80"])
def test_plots_have_titles_both_apps_show_units_and_equal_heights(make, law_logs):
    layout = make() or layout_for_log(law_logs["afsmc80"])
    plots = {k: v for k, v in layout["configById"].items() if k.startswith("Plot!")}
    for config in plots.values():
        assert config["foxglovePanelTitle"] == config["lichtblickPanelTitle"]
        assert config["yAxisLabel"] and config["xAxisLabel"] == "t (s)"
    assert plots["Plot!torque"]["foxglovePanelTitle"].endswith("(N m)")
    assert plots["Plot!torque"]["yAxisLabel"] == "N m"
    columns: dict[float, list[float]] = {}
    shares = leaf_shares(layout["layout"]["second"])
    column_of = _columns(layout["layout"]["second"])
    for pid, share in shares.items():
        columns.setdefault(column_of[pid], []).append(share)
    for heights in columns.values():
        assert max(heights) == pytest.approx(min(heights))


def _columns(node, index: int = 0, out: dict | None = None) -> dict[str, int]:
    """Panel id -> the index of its plot column (columns split in rows, plots in columns)."""
    out = {} if out is None else out
    if isinstance(node, str):
        out[node] = index
    elif node["direction"] == "row":
        _columns(node["first"], index, out)
        _columns(node["second"], index + 1, out)
    else:
        _columns(node["first"], index, out)
        _columns(node["second"], index, out)
    return out


def test_the_shipped_layout_is_the_generic_one_and_the_command_writes_it(tmp_path):
    shipped_file = Path(__file__).parents[1] / "foxglove" / "layout.json"
    assert json.loads(shipped_file.read_text()) == generic_layout()
    assert main(["layout", "--out", str(tmp_path / "g.json")]) == 0
    assert json.loads((tmp_path / "g.json").read_text()) == generic_layout()


def test_layout_of_a_log_writes_beside_it_and_a_missing_log_is_one_line(law_logs, tmp_path,
                                                                       capsys):
    out = tmp_path / "l.json"
    assert main(["layout", str(law_logs["shahnazi"]), "--out", str(out)]) == 0
    assert "/control.pi[0]" in message_paths(json.loads(out.read_text()))
    assert main(["layout", str(tmp_path / "none.mcap")]) == 2
    assert "no such log file" in capsys.readouterr().err


@pytest.mark.parametrize("law", ["afsmc80", "shahnazi", "smc36"])
def test_a_legend_floats_over_a_plot_only_when_short_and_a_long_one_sits_beside_it(law, law_logs):
    plots = [c for k, c in layout_for_log(law_logs[law])["configById"].items()
             if k.startswith("Plot!")]
    for config in plots:
        labels = [p["label"] for p in config["paths"]]
        if config["legendDisplay"] == "floating":
            assert len(labels) <= FLOATING_LEGEND_MAX, config["foxglovePanelTitle"]
        else:
            assert config["legendDisplay"] == "left"  # beside the plot, not over it
            assert config["sidebarDimension"] >= 70 + 8 * max(map(len, labels))  # labels fit
    if law != "smc36":
        adaptation = layout_for_log(law_logs[law])["configById"]["Plot!adaptation"]
        assert len(adaptation["paths"]) >= 10 and adaptation["legendDisplay"] == "left"


def test_the_3d_panel_preloads_the_transforms_as_the_viewer_recommends(law_logs):
    for layout in (generic_layout(), layout_for_log(law_logs["afsmc80"])):
        assert layout["configById"]["3D!arm"]["scene"]["transforms"]["enablePreloading"] is True


def test_a_spatial_arms_3d_view_looks_at_its_workspace_and_the_paper_arms_stays_as_it_was(
        law_logs, tmp_path):
    import numpy as np

    from afsmc.log import read
    from afsmc.scenario.files import read_yaml
    from afsmc.scenario.schema import validate_scenario as validate_any
    from afsmc.scenario.shipped import scenario_path

    raw = read_yaml(scenario_path("arms/ur5e_grasp.yaml"))
    raw["duration"], raw["plant"]["events"] = 0.2, []
    log = tmp_path / "ur5e.mcap"
    run_and_log(validate_any(raw), log)
    view = layout_for_log(log)["configById"]["3D!arm"]
    path = read(log).result.x_des
    centre = 0.5 * (path.min(axis=0) + path.max(axis=0))
    camera = view["cameraState"]
    assert view["foxglovePanelTitle"] == "arm (3-D)"
    assert np.allclose(camera["targetOffset"], 0.5 * centre, atol=1e-3)  # base to path
    assert camera["distance"] >= 2 * np.linalg.norm(centre)  # both in sight
    assert view["scene"]["transforms"]["showLabel"] is False
    paper = layout_for_log(next(iter(law_logs.values())))["configById"]["3D!arm"]
    assert paper["foxglovePanelTitle"] == "arm (x-z plane)"
    assert paper["cameraState"]["targetOffset"] == [0.8, 0.0, 0.3]
