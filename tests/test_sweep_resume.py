"""Sweeps that survive a kill: rows on disk as they arrive, --resume runs only what is missing
and ends with the rows of one uninterrupted run; a changed sweep file refuses to resume."""

from __future__ import annotations

import csv
import io
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from afsmc.cli import main
from afsmc.sweep.progress import Progress
from afsmc.sweep.resume import done_rows

SWEEP = """
name: resumable
base: paper/step3_2_afsmc80.yaml
set: {duration: 0.3}
grid:
  controller.type: [smc36, afsmc80]
random:
  nominal.m1: {uniform: [4.0, 6.0]}
  plant.payload.mass: {uniform: [0.0, 2.0]}
samples: 12
seed: 3
"""


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


def _lines(path: Path) -> int:
    return path.read_bytes().count(b"\n") if path.exists() else 0


def _kill_when(cmd: list[str], csv_path: Path, lines: int, cwd: Path) -> None:
    """Start ``cmd``, SIGKILL it once results.csv has ``lines`` lines (or it ends)."""
    proc = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while proc.poll() is None and time.monotonic() < deadline and _lines(csv_path) < lines:
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)


def test_a_sweep_killed_at_random_points_and_resumed_gives_the_uninterrupted_rows(tmp_path):
    sweep = tmp_path / "resumable.yaml"
    sweep.write_text(SWEEP)
    whole = tmp_path / "whole"
    assert main(["sweep", str(sweep), "--workers", "0", "--out", str(whole), "--quiet"]) == 0
    out = tmp_path / "killed"
    cmd = [sys.executable, "-m", "afsmc.cli", "sweep", str(sweep), "--workers", "0",
           "--batch", "2", "--quiet"]
    rng = random.Random(32)
    first, second = sorted(rng.sample(range(2, 24), 2))
    _kill_when([*cmd, "--out", str(out)], out / "results.csv", first, tmp_path)
    kept = _lines(out / "results.csv")
    assert 0 < kept < 25  # killed mid-way: some rows on disk, not all
    _kill_when([*cmd, "--resume", str(out)], out / "results.csv", max(second, kept + 1),
               tmp_path)
    assert main(["sweep", str(sweep), "--workers", "0", "--resume", str(out), "--quiet"]) == 0
    assert _rows(out / "results.csv") == _rows(whole / "results.csv")
    assert len(_rows(whole / "results.csv")) == 24


def test_resuming_a_finished_sweep_runs_nothing_and_keeps_its_rows(tmp_path, capsys):
    sweep = tmp_path / "resumable.yaml"
    sweep.write_text(SWEEP.replace("samples: 12", "samples: 2"))
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--workers", "0", "--out", str(out), "--quiet"]) == 0
    before = _rows(out / "results.csv")
    capsys.readouterr()
    assert main(["sweep", str(sweep), "--workers", "0", "--resume", str(out), "--quiet"]) == 0
    assert "0 runs" in capsys.readouterr().out
    assert _rows(out / "results.csv") == before


@pytest.mark.parametrize(("change", "field"), [
    (("samples: 12", "samples: 13"), "samples"),
    (("seed: 3", "seed: 4"), "seed"),
    (("{uniform: [4.0, 6.0]}", "{uniform: [4.0, 7.0]}"), "random"),
])
def test_a_changed_sweep_file_refuses_to_resume_in_one_line(tmp_path, capsys, change, field):
    sweep = tmp_path / "resumable.yaml"
    sweep.write_text(SWEEP.replace("samples: 12", "samples: 1"))
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--workers", "0", "--out", str(out), "--quiet"]) == 0
    before = (out / "results.csv").read_bytes()
    sweep.write_text(SWEEP.replace("samples: 12", "samples: 1").replace(
        change[0].replace("12", "1"), change[1].replace("13", "2")))
    capsys.readouterr()
    assert main(["sweep", str(sweep), "--workers", "0", "--resume", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"sweep file's {field} changed" in err, err
    assert (out / "results.csv").read_bytes() == before


def test_resume_needs_a_sweeps_output_folder(tmp_path, capsys):
    sweep = tmp_path / "resumable.yaml"
    sweep.write_text(SWEEP)
    assert main(["sweep", str(sweep), "--resume", str(tmp_path / "nothing")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "sweep.json" in err
    assert not (tmp_path / "nothing").exists()


def test_a_row_cut_short_by_a_kill_is_dropped_and_its_sample_counts_as_missing(tmp_path):
    path = tmp_path / "results.csv"
    path.write_bytes(b"run_id,status,x\r\n0,ok,1.5\r\n2,ok,2.5\r\n2,ok,2.5\r\n1,o")
    assert done_rows(path, ["run_id", "status", "x"], 3) == {0, 2}
    assert path.read_bytes() == b"run_id,status,x\r\n0,ok,1.5\r\n2,ok,2.5\r\n"


def test_the_progress_line_says_done_rate_time_left_and_failures():
    stream = io.StringIO()
    p = Progress(already=10, stream=stream, enabled=True)
    p.t0 -= 2.0  # two seconds in
    p.update({"status": "ok"}, 1, 5)
    p.update({"status": "failed"}, 2, 5)
    p._shown = 0.0
    p.update({"status": "ok"}, 3, 5)
    line = stream.getvalue().split("\r")[-1]
    assert line.startswith("  13/15 runs, 1.5 runs/s, 1 s left, 1 not ok")
    quiet = io.StringIO()
    Progress(stream=quiet).update({"status": "ok"}, 1, 1)  # not a terminal: nothing
    assert quiet.getvalue() == ""
