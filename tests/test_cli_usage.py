"""What a new user meets first: shipped scenarios by name, the help, errors that name the
flag or the kind of file, readable figures, and one chattering index everywhere."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from afsmc import __version__, metrics
from afsmc import log as mcaplog
from afsmc.cli import main
from afsmc.log.logged_run import run_and_log
from afsmc.scenario.build import run
from afsmc.scenario.shipped import resolve, scenario_path, shipped_files
from afsmc.sweep.execute import METRIC_COLUMNS
from afsmc.sweep.output import write_outputs
from afsmc.view import compare, plots
from tests.helpers import shipped

STEP1 = scenario_path("paper/step1_smc.yaml")


# -- shipped scenarios by name -------------------------------------------------------------

@pytest.mark.parametrize("spelling", ["step1_smc", "step1_smc.yaml", "paper/step1_smc",
                                      "paper/step1_smc.yaml", "scenarios/paper/step1_smc.yaml"])
def test_a_shipped_scenario_is_found_by_name_from_any_folder(spelling, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve(spelling, kind="scenario").resolve() == STEP1.resolve()


def test_a_real_file_wins_over_the_shipped_scenario_of_the_same_path(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "paper").mkdir()
    (tmp_path / "paper" / "step1_smc.yaml").write_text("name: mine\n")
    assert resolve("paper/step1_smc.yaml", kind="scenario") == Path("paper/step1_smc.yaml")


@pytest.mark.parametrize("spelling", ["robustness", "sweeps/robustness",
                                      "scenarios/sweeps/robustness.yaml"])
def test_a_shipped_sweep_is_found_by_name(spelling, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve(spelling, kind="sweep") == scenario_path("sweeps/robustness.yaml")


def test_run_by_name_in_an_empty_folder_writes_the_default_log(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "step1_smc", "--set", "duration=0.1", "--quiet"]) == 0
    assert mcaplog.read(tmp_path / "logs" / "step1_smc.mcap").result.controller == "smc36"


def test_an_unknown_name_is_one_line_exit_2_and_nothing_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "step9_pid"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("afsmc: error: step9_pid: no such file, nor a shipped scenario of that name "
                   "(afsmc scenarios lists them)")
    assert list(tmp_path.iterdir()) == []


def test_afsmc_scenarios_lists_every_shipped_file_with_its_controller(capsys):
    assert main(["scenarios"]) == 0
    lines = capsys.readouterr().out.splitlines()
    files = shipped_files()
    assert {f.relative for f in files} >= {"paper/step1_smc.yaml", "sweeps/robustness.yaml"}
    for f in files:
        row = next(line for line in lines if line.split()[:2] == [f.name, f.relative])
        assert f.controller in row and f.description in row
        assert f.description  # every shipped file says what it is
    assert next(f for f in files if f.name == "step2_fsmc").controller == "fsmc"


# -- help and version ----------------------------------------------------------------------

def test_help_says_what_the_tool_does_and_lists_every_command(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--help"])
    assert stop.value.code == 0
    text = capsys.readouterr().out
    assert "MuJoCo" in text and "examples:" in text and "afsmc run step3_2_afsmc80" in text
    assert "No logic lives here" not in text
    for command in ("run", "compare", "validate", "reproduce", "sweep", "bench", "scenarios",
                    "check-model"):
        assert any(line.split()[:1] == [command] for line in text.splitlines()), command


def test_version_prints_the_package_version(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--version"])
    assert stop.value.code == 0
    assert capsys.readouterr().out.strip() == f"afsmc {__version__}"


# -- errors name the flag or the kind of file ----------------------------------------------

@pytest.mark.parametrize("flag, expected", [
    ("durration=4", "--set durration=4: unknown key 'durration' (did you mean 'duration'?)"),
    ("controller.KK=[1, 2]", "--set controller.KK=[1, 2]: unknown key 'KK' (did you mean 'K'?)"),
    ("nominal.m1=-2", "--set nominal.m1=-2: nominal.m1: must be > 0"),
    ("disturbance.0.omga=2", "--set disturbance.0.omga=2: unknown key 'omga' "
                             "(did you mean 'omega'?)"),
])
def test_an_error_caused_by_a_set_names_the_set(flag, expected, tmp_path, capsys):
    out = tmp_path / "run.mcap"
    assert main(["run", str(STEP1), "--set", flag, "--out", str(out)]) == 2
    assert capsys.readouterr().err.strip() == f"afsmc: error: {expected}"
    assert not out.exists()


def test_an_error_of_the_file_still_names_the_file_when_a_set_is_given(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text(STEP1.read_text() + "colour: red\n")
    assert main(["run", str(bad), "--set", "duration=1", "--out", str(tmp_path / "x")]) == 2
    assert capsys.readouterr().err.strip() == "afsmc: error: bad.yaml: colour: unknown key"


def test_a_sweep_file_given_to_run_says_it_is_a_sweep_file(tmp_path, capsys):
    assert main(["run", "robustness", "--out", str(tmp_path / "x.mcap")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("afsmc: error: robustness.yaml: looks like a sweep file")
    assert err.endswith("afsmc sweep") and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_a_scenario_given_to_sweep_says_it_is_a_scenario_file(tmp_path, capsys):
    assert main(["sweep", str(STEP1), "--out", str(tmp_path / "s"), "--workers", "0"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("afsmc: error: step1_smc.yaml: looks like a scenario file")
    assert err.endswith("afsmc run") and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


# -- figures -------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def smc_run():
    return run(shipped("paper/step1_smc.yaml", duration=0.3))


@pytest.fixture
def figures(monkeypatch):
    """The matplotlib figures the plot functions save, kept open for inspection."""
    kept = []

    def keep(fig, path):
        kept.append(fig)
        return Path(path)

    monkeypatch.setattr(plots, "save", keep)
    yield kept
    for fig in kept:
        plots.plt.close(fig)


def test_every_time_series_axis_names_its_quantity_and_unit(smc_run, figures, tmp_path):
    plots.tracking_errors([smc_run], tmp_path / "e.png", zoom_after=0.15)
    plots.joint_torques([smc_run], tmp_path / "tau.png", zoom_after=0.15)
    plots.adaptive_gains([smc_run], tmp_path / "rho.png")
    units = {0: "(m)", 1: "(N m)", 2: "(N)"}
    for k, fig in enumerate(figures):
        for ax in fig.axes:
            assert ax.get_ylabel().endswith(units[k]), ax.get_ylabel()
            assert ax.get_xlabel() == "t (s)"


def test_the_desired_path_is_drawn_above_the_traces(smc_run, figures, tmp_path):
    plots.tip_path([smc_run, smc_run], tmp_path / "path.png")
    lines = figures[0].axes[0].get_lines()
    desired = next(line for line in lines if line.get_label() == "desired")
    assert all(desired.get_zorder() > line.get_zorder() for line in lines if line is not desired)


def test_the_torque_figure_has_a_row_where_single_switching_steps_show(smc_run, figures,
                                                                      tmp_path):
    plots.joint_torques([smc_run], tmp_path / "tau.png", zoom_after=0.15)
    detail = figures[0].axes[-2:]  # the last row: tau_1, tau_2
    for ax in detail:
        t = np.asarray(ax.get_lines()[0].get_xdata())
        steps = len(t)
        assert 20 <= steps <= 500  # a few pixels per control step at this figure's width
        assert math.isclose(t[1] - t[0], smc_run.dt)
        assert ax.get_lines()[0].get_drawstyle() == "steps-post"  # torque is held per step
    tau = np.asarray(detail[0].get_lines()[0].get_ydata())
    assert np.sum(np.diff(np.sign(tau - tau.mean())) != 0) > 5  # SMC switches inside it


def test_the_sweep_plot_names_the_varied_field_and_its_unit(figures, tmp_path):
    rows = [{"run_id": i, "controller": "smc36", "status": "ok", "nominal.m1": m,
             "max_abs_e_x": 1e-4 * (i + 1), "max_abs_e_y": 1e-4} for i, m in enumerate([4, 5])]
    write_outputs(tmp_path, rows, ["run_id", "nominal.m1"], ["nominal.m1"], "summary")
    assert figures[0].axes[0].get_xlabel() == "nominal.m1 (kg)"
    assert figures[0].axes[0].get_ylabel().endswith("(m)")


# -- one chattering index ------------------------------------------------------------------

def test_the_chattering_index_is_the_mean_torque_step_per_joint():
    n = 101
    square = np.where(np.arange(n) % 2 == 0, 3.0, -3.0)  # sgn switching every step: 6 N m
    ramp = 0.01 * np.arange(n)  # 0.01 N m per step
    tau = np.column_stack([square, ramp])
    assert np.allclose(metrics.chattering_index(tau), [6.0, 0.01])
    assert np.allclose(metrics.chattering_index(np.ones((n, 2))), 0.0)


def test_run_compare_and_sweep_give_the_same_per_joint_chattering(tmp_path):
    scn = shipped("paper/step1_smc.yaml", duration=0.4)
    logged = run_and_log(scn, tmp_path / "a.mcap")
    row, _ = compare.compare_logs([tmp_path / "a.mcap"])[0]
    for j in (1, 2):
        assert row[f"chattering_{j}"] == pytest.approx(logged.metrics[f"chattering_{j}"],
                                                       rel=1e-12)
        assert logged.metrics[f"chattering_{j}"] > 10.0  # SMC chatters
    assert "chattering" not in logged.metrics  # no second (summed) definition
    assert {"chattering_1", "chattering_2"} <= set(METRIC_COLUMNS)
    assert "chattering" not in METRIC_COLUMNS
    table = compare.format_comparison([row])
    assert "C_1 (Nm/step)" in table and "C_2 (Nm/step)" in table


def test_compare_gives_no_chattering_for_a_thinned_log(tmp_path, capsys):
    out = tmp_path / "thin.mcap"
    assert main(["run", str(STEP1), "--set", "duration=0.3", "--set", "log.every=10",
                 "--out", str(out), "--quiet"]) == 0
    row, _ = compare.compare_logs([out])[0]
    assert math.isnan(row["chattering_1"]) and math.isnan(row["chattering_2"])
    assert main(["compare", str(out)]) == 0
    assert "no C_j for a log that kept only every k-th step: thin (log.every = 10)" in (
        capsys.readouterr().out)
