"""A sweep on a real Dask cluster (``dask scheduler`` and ``dask worker`` processes on
127.0.0.1, started here and torn down) gives the serial run's rows, also when one of its
workers is killed mid-way: Dask runs the lost tasks again on the other."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from afsmc.cli import main

SWEEP = """
name: on_dask
base: paper/step3_2_afsmc80.yaml
set: {duration: 0.3}
grid:
  controller.type: [smc36, afsmc80]
random:
  nominal.m1: {uniform: [4.0, 6.0]}
samples: 10
seed: 5
"""
DASK = Path(sys.executable).parent / "dask"


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="", encoding="utf-8") as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


def _wait(what, seconds: float = 60.0) -> None:
    deadline = time.monotonic() + seconds
    while not what():
        if time.monotonic() > deadline:
            raise TimeoutError
        time.sleep(0.1)


@pytest.fixture
def cluster(tmp_path):
    """A scheduler and two single-threaded workers (no nanny: a killed worker stays dead)."""
    info = tmp_path / "scheduler.json"
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    procs = [subprocess.Popen([str(DASK), "scheduler", "--host", "127.0.0.1", "--port", "0",
                               "--no-dashboard", "--scheduler-file", str(info)], cwd=tmp_path,
                              env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        _wait(info.exists)
        for i in range(2):
            procs.append(subprocess.Popen(
                [str(DASK), "worker", "--scheduler-file", str(info), "--nthreads", "1",
                 "--no-nanny", "--no-dashboard", "--name", f"w{i}"], cwd=tmp_path, env=env,
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        address = json.loads(info.read_text())["address"]
        from distributed import Client

        with Client(address, timeout="10s") as client:
            client.wait_for_workers(2, timeout=60)
        yield address, procs[1:]
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


def test_a_sweep_on_a_dask_cluster_gives_the_serial_rows_even_with_a_worker_killed(
        tmp_path, cluster):
    address, workers = cluster
    sweep = tmp_path / "on_dask.yaml"
    sweep.write_text(SWEEP)
    serial = tmp_path / "serial"
    assert main(["sweep", str(sweep), "--workers", "0", "--out", str(serial), "--quiet"]) == 0
    out = tmp_path / "dask"
    rows_file = out / "results.csv"

    def kill_one() -> None:  # once the first rows are in, one worker dies under its task
        try:
            _wait(lambda: rows_file.exists() and rows_file.read_bytes().count(b"\n") >= 3)
        except TimeoutError:
            return
        workers[0].send_signal(signal.SIGKILL)

    killer = threading.Thread(target=kill_one)
    killer.start()
    code = main(["sweep", str(sweep), "--scheduler", address, "--batch", "1", "--out",
                 str(out), "--quiet"])
    killer.join()
    assert code == 0
    assert workers[0].poll() is not None  # it was killed while the sweep ran
    assert _rows(rows_file) == _rows(serial / "results.csv")
    assert {r["status"] for r in _rows(rows_file)} == {"ok"}
