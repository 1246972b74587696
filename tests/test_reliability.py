"""Reliability: interruption, determinism, the singularity, bad logs."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.writer import Writer

from afsmc import log as mcaplog
from afsmc.cli import main
from afsmc.log.logged_run import run_and_log
from afsmc.scenario.build import run
from afsmc.scenario.shipped import scenario_path

from .helpers import shipped


def _payloads(path: Path) -> list[tuple[str, int, bytes]]:
    with open(path, "rb") as f:
        return [(c.topic, m.log_time, m.data) for _, c, m in make_reader(f).iter_messages()]


def test_the_same_scenario_and_seed_give_identical_message_payloads(tmp_path):
    kw = {"duration": 0.5, "seed": 7, "noise.tip_position": 1e-5,
          "disturbance": [{"type": "noise", "sigma": [1.0, 1.0]}]}
    a = run_and_log(shipped("paper/step3_2_afsmc80.yaml", **kw), tmp_path / "a.mcap")
    b = run_and_log(shipped("paper/step3_2_afsmc80.yaml", **kw), tmp_path / "b.mcap")
    pa, pb = _payloads(a.path), _payloads(b.path)
    assert len(pa) > 5000 and pa == pb
    c = run_and_log(shipped("paper/step3_2_afsmc80.yaml", **{**kw, "seed": 8}), tmp_path / "c.mcap")
    assert _payloads(c.path) != pa  # the draws come from the seed


@pytest.mark.parametrize("q2", [2e-3, 0.0])
def test_a_start_next_to_the_elbow_singularity_never_emits_nan_or_unbounded_torque(q2, tmp_path):
    scn = shipped("paper/step3_2_afsmc80.yaml", duration=1.0, **{"initial.q": [0.4, q2]})
    logged = run_and_log(scn, tmp_path / "sing.mcap")
    r = logged.result
    assert r.status == "failed"
    assert "singular" in r.message or "unbounded torque" in r.message
    back = mcaplog.read(logged.path).result
    assert np.all(np.isfinite(back.tau))
    assert back.steps == 0 or np.abs(back.tau).max() <= 1e5


def test_torque_limits_too_tight_diverge_cleanly():
    r = run(shipped("paper/step3_2_afsmc80.yaml", duration=10.0,
                    **{"plant.torque_limit": [20.0, 5.0]}))
    assert r.status == "failed" and "tracking error" in r.message


def _default_sigint() -> None:
    """In the child: Ctrl-C acts as at a terminal, even when the test runner was started
    where SIGINT is ignored (a background job of a non-interactive shell passes that on)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _interrupt(cmd: list[str], sig: int, wait_for: Path | None, tmp_path: Path):
    """Run ``cmd``, signal it once ``wait_for`` holds a finished row (or after 4 s), and return
    (exit code, stdout, stderr). The sweep test uses it (tests/test_sweep.py)."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen(cmd, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=env, preexec_fn=_default_sigint)
    deadline = time.monotonic() + 60
    if wait_for is not None:  # wait until the sweep has written a finished row
        while time.monotonic() < deadline and not (
                wait_for.exists() and len(wait_for.read_text().splitlines()) >= 2):
            time.sleep(0.2)
    else:
        time.sleep(4.0)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=120)
    return proc.returncode, out.decode(), err.decode()


#: runs the CLI and touches a marker file once the closed loop is running (its first progress
#: call, k = 0), so the signal lands inside the run, never during the imports or the build
RUN_WITH_MARKER = """
import pathlib, sys
import afsmc.cli.commands as commands
from afsmc.cli import main
marker = pathlib.Path(sys.argv[1])
original = commands._Progress.__call__
def progress(self, k, n):
    marker.touch()
    return original(self, k, n)
commands._Progress.__call__ = progress
sys.exit(main(sys.argv[2:]))
"""


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_an_interrupted_run_finalizes_a_readable_log_and_exits_130(sig, tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    marker = tmp_path / "running"
    out = work / "long.mcap"
    cmd = [sys.executable, "-c", RUN_WITH_MARKER, str(marker), "run",
           str(scenario_path("paper/step1_smc.yaml")), "--set", "duration=120", "--out", str(out),
           "--quiet"]
    proc = subprocess.Popen(cmd, cwd=work, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=dict(os.environ, PYTHONUNBUFFERED="1"),
                            preexec_fn=_default_sigint)
    deadline = time.monotonic() + 120
    while not marker.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert marker.exists(), "the run never started"
    time.sleep(0.5)  # some steps into the run
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    err = err.decode()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert [p.name for p in work.iterdir()] == ["long.mcap"]  # no temporary or half file
    data = mcaplog.read(out)  # the README's promise: the log so far, finalized and readable
    meta = data.metadata["afsmc.run"]
    assert meta["status"] == "interrupted" and "interrupted at t = " in meta["message"]
    assert 0 < data.result.steps < 240_001
    assert data.result.events[-1].kind == "status"
    assert np.all(np.isfinite(data.result.tau))


def test_a_log_missing_a_topic_is_refused(tmp_path, capsys):
    path = tmp_path / "partial.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        sid = w.register_schema("afsmc.Task", "jsonschema", b"{}")
        cid = w.register_channel("/task", "json", sid)
        w.add_message(cid, 0, b'{"t": 0}', 0)
        w.finish()
    assert main(["compare", str(path)]) == 2
    assert "missing topic" in capsys.readouterr().err
    assert main(["validate", str(path)]) == 2


def test_corrupted_and_truncated_logs_are_refused_in_one_line_never_with_a_traceback(
        tmp_path, capsys):
    good = tmp_path / "good.mcap"
    assert main(["run", str(scenario_path("paper/step3_2_afsmc80.yaml")), "--set",
                 "duration=0.1", "--out", str(good), "--quiet"]) == 0
    data = good.read_bytes()
    rng = np.random.default_rng(5)
    cases = [data[:cut] for cut in (0, 5, 8, 40, *rng.integers(0, len(data), 8))]  # 12
    for _ in range(24):  # flipped bytes: chunk data, records, summary, attachments
        corrupt = bytearray(data)
        for pos in rng.integers(0, len(corrupt), 2):
            corrupt[pos] ^= 0x5A
        cases.append(bytes(corrupt))
    reference = mcaplog.read(good).result
    truncations = 12
    refused = {"compare": 0, "validate": 0}
    for i, content in enumerate(cases):
        path = tmp_path / f"case{i}.mcap"
        path.write_bytes(content)
        for command in ("compare", "validate"):
            code = main([command, str(path), *(["--no-rerun"] if command == "validate" else [])])
            err = capsys.readouterr().err.strip()
            if code == 2:
                refused[command] += 1
                assert len(err.splitlines()) == 1 and err.startswith("afsmc: error: "), err
                continue
            # read: never a truncated file; its numbers are the original ones, unless validate
            # says they are not (exit 1)
            assert i >= truncations, (i, command, "a truncated log was accepted")
            back = mcaplog.read(path).result
            same = all(np.array_equal(getattr(back, key), getattr(reference, key)) for key in
                       ("q", "qd", "x", "xd", "s", "F", "tau", "tau_ext", "x_des", "F_ext"))
            assert (code, same) in ((0, True), *([(1, False)] if command == "validate" else [])), (
                i, command, code, err)
    flips = len(cases) - truncations
    for command, count in refused.items():  # every truncation and nearly every flip refused
        assert count >= truncations + 0.75 * flips, (command, refused)
