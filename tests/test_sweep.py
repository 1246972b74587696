"""Sweeps: Dask and serial give the same rows; failures are rows; sweep files are validated."""

from __future__ import annotations

import csv
import signal
import sys
from pathlib import Path

import pytest

from afsmc.cli import main
from afsmc.sweep.execute import run_sweep
from afsmc.sweep.file import expand, load_sweep

from .test_reliability import _default_sigint, _interrupt

BAD = sorted((Path(__file__).parent / "bad_sweeps").glob("*.yaml"))

TINY = """
name: tiny
base: paper/step3_2_afsmc80.yaml
set: {duration: 0.3}
grid:
  controller.type: [smc36, afsmc80]
random:
  nominal.m1: {uniform: [4.0, 6.0]}
  controller.lambda: {choice: [[35.0, 70.0], [20.0, 40.0]]}
samples: 3
seed: 1
"""


def _sweep_file(tmp_path: Path, text: str = TINY) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(text)
    return path


def _comparable(rows):
    return [{k: v for k, v in r.items() if k != "wall_s"} for r in rows]


def test_a_two_worker_local_cluster_gives_the_same_rows_as_a_serial_run(tmp_path):
    spec, bases = load_sweep(_sweep_file(tmp_path))
    samples = list(expand(spec, bases))
    assert len(samples) == 6
    serial, _ = run_sweep(samples, workers=0)
    dask, interrupted = run_sweep(samples, workers=2)
    assert not interrupted
    assert _comparable(serial) == _comparable(dask)
    assert [r["run_id"] for r in dask] == list(range(6))
    assert {r["controller"] for r in dask} == {"smc36", "afsmc80"}
    assert all(r["status"] == "ok" for r in dask)


def test_every_grid_point_meets_the_same_random_draws(tmp_path):
    spec, bases = load_sweep(_sweep_file(tmp_path))
    samples = list(expand(spec, bases))
    smc = [s.values["nominal.m1"] for s in samples if s.values["controller.type"] == "smc36"]
    afsmc = [s.values["nominal.m1"] for s in samples if s.values["controller.type"] == "afsmc80"]
    assert smc == afsmc and len(set(smc)) == 3
    again = [s.values for s in expand(*load_sweep(_sweep_file(tmp_path)))]
    assert again == [s.values for s in samples]  # draws come from the sweep seed only


def test_a_failing_sample_is_a_row_and_does_not_stop_the_sweep(tmp_path):
    text = TINY.replace("nominal.m1: {uniform: [4.0, 6.0]}",
                        "nominal.m1: {choice: [4.5, -1.0]}").replace("samples: 3", "samples: 6")
    text += "\n"
    spec, bases = load_sweep(_sweep_file(tmp_path, text))
    rows, _ = run_sweep(list(expand(spec, bases)), workers=0)
    statuses = {r["status"] for r in rows}
    assert "invalid" in statuses and "ok" in statuses
    bad = next(r for r in rows if r["status"] == "invalid")
    assert "nominal.m1: must be > 0" in bad["message"]


def test_the_sweep_command_writes_results_summary_and_plots(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["sweep", str(_sweep_file(tmp_path)), "--workers", "0", "--out", str(out),
                 "--logs"]) == 0
    with (out / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6
    assert {"run_id", "controller.type", "nominal.m1", "status", "max_abs_e_x", "max_abs_e_y",
            "rms_e", "max_abs_tau", "chattering_1", "chattering_2", "wall_s"} <= set(rows[0])
    summary = (out / "summary.md").read_text()
    assert "| afsmc80 | 3 | 100.0 % |" in summary
    assert (out / "error_vs_nominal_m1.png").is_file()
    assert len(list((out / "logs").glob("*.mcap"))) == 6


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_a_bad_sweep_file_gives_one_line_exit_2_and_writes_nothing(path, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--workers", "0", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith(f"afsmc: error: {path.name}: ")
    assert not out.exists()


def test_the_shipped_robustness_sweep_has_at_least_200_runs():
    from afsmc.scenario.shipped import scenario_path

    spec, bases = load_sweep(scenario_path("sweeps/robustness.yaml"))
    samples = list(expand(spec, bases))
    assert len(samples) >= 200
    assert {s.values["controller.type"] for s in samples} == {"smc36", "fsmc", "afsmc61",
                                                             "afsmc80", "shahnazi"}
    m1 = [s.values["nominal.m1"] for s in samples]
    assert min(m1) >= 4.0 and max(m1) <= 6.0  # +-20 % of the true 5 kg


def test_an_interrupted_sweep_keeps_its_finished_rows(tmp_path):
    # long enough (400 runs of 2 s, about 10 s on the batch engine) and in small batches, so
    # the signal lands while the sweep runs, after its first rows
    sweep = _sweep_file(tmp_path, TINY.replace("samples: 3", "samples: 200")
                        .replace("duration: 0.3", "duration: 2.0"))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "afsmc.cli", "sweep", str(sweep), "--workers", "0",
           "--batch", "4", "--out", str(out), "--quiet"]
    code, _, err = _interrupt(cmd, signal.SIGINT, out / "results.csv", tmp_path)
    assert code == 130, err
    with (out / "results.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert 1 <= len(rows) < 400
    assert "(interrupted)" in (out / "summary.md").read_text()


def test_an_unreachable_scheduler_is_one_line_exit_2_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["sweep", str(_sweep_file(tmp_path)), "--scheduler", "tcp://127.0.0.1:9",
                 "--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "--scheduler tcp://127.0.0.1:9: cannot connect" in err
    assert not out.exists()


def test_a_ctrl_c_to_the_whole_process_group_stops_a_dask_sweep_cleanly(tmp_path):
    """A terminal's Ctrl-C reaches the driver and every worker process: the driver keeps its
    rows and exits 130, and no worker prints a traceback."""
    import os
    import subprocess
    import time

    sweep = _sweep_file(tmp_path, TINY.replace("samples: 3", "samples: 200"))
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "afsmc.cli", "sweep", str(sweep), "--workers", "2", "--out",
         str(out), "--quiet"], cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        start_new_session=True, preexec_fn=_default_sigint)
    csv_path = out / "results.csv"
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and not (
            csv_path.exists() and len(csv_path.read_text().splitlines()) >= 3):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err.decode()
    assert "Traceback" not in err.decode()
    with csv_path.open() as f:
        assert 2 <= len(list(csv.DictReader(f))) < 400
    assert "(interrupted)" in (out / "summary.md").read_text()


def test_a_ctrl_c_that_lands_as_a_batch_finishes_still_stops_the_sweep(tmp_path, monkeypatch):
    """Python raises a Ctrl-C only when a compiled chunk returns: if every run of the batch had
    finished by then, the engine flags its results, and the sweep must stop, not go on."""
    import afsmc.sim.batch as batch
    from afsmc.sim.outcome import LATE_INTERRUPT
    from afsmc.sweep.execute import run_samples

    spec, bases = load_sweep(_sweep_file(tmp_path))
    samples = list(expand(spec, bases))[:4]
    real = batch.batch_rows

    def finished_then_interrupted(runs, **kw):
        results = real(runs, **kw)
        for r, _ in results:
            r.info[LATE_INTERRUPT] = True
        return results

    monkeypatch.setattr(batch, "batch_rows", finished_then_interrupted)
    with pytest.raises(KeyboardInterrupt):
        run_samples(samples)
    rows, interrupted = run_sweep(samples, workers=0)
    assert interrupted and rows == []
