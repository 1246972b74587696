"""afsmc reproduce, end to end on shortened runs."""

from __future__ import annotations

from afsmc.cli import main
from afsmc.paper.results import PAPER_RESULTS


def test_reproduce_writes_the_report_figures_and_valid_logs(tmp_path, capsys):
    out = tmp_path / "paper"
    assert main(["reproduce", "--out", str(out), "--duration", "0.5"]) == 0
    report = (out / "report.md").read_text()
    for pr in PAPER_RESULTS:  # the paper's numbers stand beside ours
        assert f"| {pr.step} | {pr.controller} |" in report
    assert "reconstruction" in report.lower()
    assert "docs/paper.md" in report and "NOTES" not in report
    assert "## Validation against the analytic model" in report and "FAIL" not in report
    assert "us per call" in report
    figures = {p.name for p in (out / "figures").iterdir()}
    assert {"fig03_tip_path.png", "fig05_torques_step1.png", "fig11_memberships.png",
            "fig14_rho_step3-2.png", "fig16_torques_step3-3.png"} <= figures
    for line in report.splitlines():
        if line.startswith("![") and "](" in line:
            assert (out / line.split("](")[1].rstrip(")")).is_file()
    logs = sorted(p.name for p in (out / "logs").iterdir())
    assert "step3_2_afsmc80.mcap" in logs and len(logs) == 11
    assert "report:" in capsys.readouterr().out
