"""A study keeps its runs on disk as they finish: one JSON line per finished run."""

from __future__ import annotations

import json

from afsmc.study.shared import StudyRunner, law_raw


def test_a_studys_finished_runs_are_on_disk_as_json_lines(tmp_path):
    journal = tmp_path / "study" / "runs.jsonl"
    items = [({"law": law}, law_raw(law, duration=0.05)) for law in ("smc36", "afsmc80")]
    seen = []
    with StudyRunner(workers=0, quiet=True, journal=journal) as runner:
        rows = runner.run(items, label="tiny",
                          on_row=lambda row, done, total: seen.append(
                              len(journal.read_text().splitlines())))
    assert seen == [1, 2]  # each row was on disk when the next step saw it
    lines = [json.loads(line) for line in journal.read_text().splitlines()]
    assert [r["law"] for r in lines] == [r["law"] for r in rows] == ["smc36", "afsmc80"]
    assert {r["study"] for r in lines} == {"tiny"}
    assert all(r["status"] == "ok" and r["max_abs_e_x"] > 0 for r in lines)
