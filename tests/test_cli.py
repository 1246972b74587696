"""The command line: exit codes, one-line errors, no half-written files."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from afsmc import log as mcaplog
from afsmc.cli import main
from afsmc.scenario.shipped import scenario_path

BAD = sorted((Path(__file__).parent / "bad_scenarios").glob("*.yaml"))
ROOT = Path(__file__).parents[1]


def test_each_bad_scenario_is_refused_for_a_reason_of_its_own(tmp_path, capsys):
    """A fixture that broke in an unintended way (a YAML typo, a missing field) would be refused
    with another fixture's message and test nothing new: the reasons must all differ."""
    reasons = {}
    for path in BAD:
        assert main(["run", str(path), "--out", str(tmp_path / "run.mcap"), "--quiet"]) == 2
        reasons[path.name] = capsys.readouterr().err.strip().split(": ", 2)[2]
    assert len(set(reasons.values())) == len(BAD), reasons


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_a_bad_scenario_gives_one_line_naming_the_file_exit_2_and_no_log(path, tmp_path, capsys):
    out = tmp_path / "run.mcap"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert err.startswith(f"afsmc: error: {path.name}: ")
    assert "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, needle", [
    (["--set", "nominal.m1=-2"], "nominal.m1: must be > 0"),
    (["--set", "controller.type=pid"], "controller: unknown type 'pid'"),
    (["--set", "nominal"], "expected key=value"),
    (["--set", "disturbance.7.omega=2"], "no such list item"),
    (["--set", "duration=[1, 2"], "not valid YAML"),
    (["--set", "dt=0.5"], "dt: must be <= 0.01"),
])
def test_a_bad_set_override_is_refused_with_the_field(args, needle, tmp_path, capsys):
    out = tmp_path / "run.mcap"
    scn = str(scenario_path("paper/step1_smc.yaml"))
    assert main(["run", scn, "--out", str(out), "--quiet", *args]) == 2
    assert needle in capsys.readouterr().err
    assert not out.exists()


def test_a_missing_scenario_file_is_exit_2(tmp_path, capsys):
    assert main(["run", str(tmp_path / "nope.yaml")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_run_writes_the_log_and_prints_a_summary(tmp_path, capsys):
    out = tmp_path / "a.mcap"
    code = main(["run", str(scenario_path("paper/step3_2_afsmc80.yaml")), "--out", str(out),
                 "--set", "duration=0.5", "--set", "controller.Gamma=[1.0, 1.0]"])
    assert code == 0
    text = capsys.readouterr().out
    assert "max |e|" in text and str(out) in text
    data = mcaplog.read(out)
    assert data.result.steps == 1001
    assert "Gamma: [1.0, 1.0]" in data.scenario_yaml  # the resolved scenario is what is logged


def test_a_diverged_run_exits_1_with_a_finalized_log(tmp_path):
    out = tmp_path / "div.mcap"
    code = main(["run", str(scenario_path("baselines/computed_torque.yaml")), "--out", str(out),
                 "--quiet", "--set", "controller.Kp=[0.001, 0.001]",
                 "--set", "controller.Kd=[0.001, 0.001]", "--set", "nominal.m1=0.5",
                 "--set", "nominal.m2=0.5", "--set", "max_error=0.05"])
    assert code == 1
    data = mcaplog.read(out)
    assert data.metadata["afsmc.run"]["status"] == "failed"
    assert "tracking error" in data.metadata["afsmc.run"]["message"]
    assert data.result.events[-1].kind == "status" and data.result.events[-1].level == "error"


def test_compare_prints_a_table_and_writes_plots(tmp_path, capsys):
    logs = []
    for name in ("paper/step1_smc.yaml", "paper/step2_fsmc.yaml"):
        out = tmp_path / (Path(name).stem + ".mcap")
        assert main(["run", str(scenario_path(name)), "--out", str(out), "--quiet",
                     "--set", "duration=0.4"]) == 0
        logs.append(str(out))
    capsys.readouterr()
    assert main(["compare", *logs, "--plots", str(tmp_path / "plots")]) == 0
    text = capsys.readouterr().out
    assert "step1_smc" in text and "step2_fsmc" in text and "max|e_x|" in text
    assert {p.name for p in (tmp_path / "plots").iterdir()} >= {"tip_path.png", "errors.png",
                                                                "torques.png"}


@pytest.mark.parametrize("content, needle", [
    (b"", "not a readable MCAP log"),
    (b"hello\n", "not a readable MCAP log"),  # shorter than the MCAP magic
    (b"this is not mcap at all" * 10, "not a readable MCAP log"),
])
def test_compare_refuses_a_file_that_is_not_a_log(content, needle, tmp_path, capsys):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(content)
    assert main(["compare", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and len(err.splitlines()) == 1


def test_compare_refuses_a_truncated_log(tmp_path, capsys):
    out = tmp_path / "a.mcap"
    main(["run", str(scenario_path("paper/step1_smc.yaml")), "--out", str(out), "--quiet",
          "--set", "duration=0.2"])
    data = out.read_bytes()
    out.write_bytes(data[: len(data) // 2])
    assert main(["compare", str(out)]) == 2
    assert "MCAP log" in capsys.readouterr().err


def test_check_model_passes_on_the_shipped_arm(capsys):
    assert main(["check-model", "--samples", "50"]) == 0
    assert "ok" in capsys.readouterr().out


@pytest.mark.parametrize("buffered", [True, False], ids=["buffered", "unbuffered"])
@pytest.mark.parametrize("args", [["laws"], ["laws", "afsmc80"], ["scenarios"]],
                         ids=" ".join)
def test_a_closed_output_pipe_ends_a_command_quietly_as_unix_tools_do(args, buffered):
    """``afsmc laws | head``: the reader is gone before afsmc writes (a pipe closed at once:
    no race), with stdout block-buffered (the flush at exit meets the pipe) or not."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}
    env["PYTHONPATH"] = str(ROOT)
    if not buffered:
        env["PYTHONUNBUFFERED"] = "1"
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        done = subprocess.run([sys.executable, "-m", "afsmc.cli", *args], stdout=write_end,
                              stderr=subprocess.PIPE, text=True, env=env, timeout=120)
    finally:
        os.close(write_end)
    assert done.stderr == ""
    assert done.returncode == 141  # 128 + SIGPIPE, as the shell reports a tool it ended
