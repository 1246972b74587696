"""The paper arm's results are those of the round's base commit, bit for bit: each shipped
paper-arm scenario gives the q, qd, tau and metrics row recorded in
tests/data/paper_fingerprints.json (``afsmc.check.fingerprint`` says how to regenerate it)."""

from __future__ import annotations

import json
import platform
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from afsmc.check import fingerprint as fp
from afsmc.scenario.shipped import BASELINES, PAPER_STEPS

RECORDED = Path(__file__).parent / "data" / "paper_fingerprints.json"


@pytest.fixture(scope="module")
def recorded() -> dict:
    return json.loads(RECORDED.read_text())


def test_the_record_covers_the_paper_steps_the_baselines_and_the_payload_runs(recorded):
    names = set(recorded["scenarios"])
    assert {rel for _, rel in PAPER_STEPS.values()} | set(BASELINES.values()) <= names
    assert {"payload_grasp.yaml", "tool_change.yaml"} <= names
    assert names <= set(fp.paper_arm_scenarios())  # nothing recorded that is no longer shipped
    assert all(set(d) == {*fp.ARRAYS, "metrics"} for d in recorded["scenarios"].values())


def test_every_shipped_paper_arm_scenario_gives_the_recorded_arrays_and_metrics(recorded):
    if platform.machine() != recorded["machine"]:
        pytest.skip(f"recorded on {recorded['machine']}: bit-level digests hold there only")
    actual = fp.fingerprints()
    lines = fp.differences(recorded["scenarios"],
                           {k: v for k, v in actual.items() if k in recorded["scenarios"]})
    versions = fp.versions()
    moved = [f"{k} {versions[k]} here, {v} recorded" for k, v in recorded["versions"].items()
             if versions.get(k) != v]
    assert not lines, (f"differs from {recorded['commit'][:10]}: " + "; ".join(lines)
                       + (f" (dependencies: {', '.join(moved)})" if moved else "")
                       + f"; if meant, regenerate: {recorded['command']}")


def _result(tau: np.ndarray) -> SimpleNamespace:
    """What a fingerprint reads of a run: t, dt, q, qd, e, tau."""
    zeros = np.zeros_like(tau)
    return SimpleNamespace(t=np.arange(len(tau)) * 1e-3, dt=1e-3, q=zeros, qd=zeros, e=zeros,
                           tau=tau)


def test_one_bit_of_one_torque_changes_that_arrays_digest_and_is_named():
    tau = np.linspace(-1.0, 1.0, 20).reshape(10, 2)
    nudged = tau.copy()
    nudged[-1, 1] = np.nextafter(nudged[-1, 1], np.inf)  # the largest |tau|: in the row too
    before, after = fp.fingerprint(_result(tau)), fp.fingerprint(_result(nudged))
    assert before["q"] == after["q"] and before["tau"] != after["tau"]
    assert fp.differences({"s.yaml": before}, {"s.yaml": after}) == ["s.yaml: metrics differs",
                                                                     "s.yaml: tau differs"]
    assert fp.differences({"s.yaml": before}, {}) == [
        "s.yaml: recorded, but not run (no longer shipped?)"]
