"""``afsmc study dt|tune|battery|all``: run the studies into one folder and write the report.

Sizes: the full studies (``DtConfig``, ``TuneConfig``, ``BatteryConfig`` defaults) are sized for
the batch engine; ``quick=True`` gives a small version (a smoke test of the whole pipeline, a
couple of minutes on 2 cores). Layout of ``out``: dt/, tune/ (tuned/<law>.yaml), battery/,
report.md (every study run writes the report of the studies run by that invocation).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

from afsmc.study.battery import QUICK_BATTERY, BatteryConfig, run_battery
from afsmc.study.dt import QUICK_DT, DtConfig, run_dt
from afsmc.study.report import StudyResults, write_report
from afsmc.study.runner import StudyInterrupted, StudyRunner
from afsmc.study.tune import QUICK_TUNE, TuneConfig, run_tune

__all__ = ["STUDIES", "run_studies"]

STUDIES = ("dt", "tune", "battery")


def run_studies(which: str, out: Path, *, quick: bool = False, workers: int = 0,
                scheduler: str | None = None, trials: int | None = None,
                logs: bool = False, quiet: bool = False,
                configs: dict[str, object] | None = None) -> tuple[StudyResults, Path]:
    """Run ``which`` ("dt", "tune", "battery" or "all") and write ``out``/report.md.

    ``configs`` replaces a study's configuration (tests use tiny ones); ``trials`` sets the
    tuning trials per law; ``logs`` keeps the battery's MCAP logs in battery/logs.
    Raises ``StudyInterrupted`` on Ctrl-C, after writing what finished.
    """
    chosen = STUDIES if which == "all" else (which,)
    cfg: dict[str, object] = {"dt": QUICK_DT if quick else DtConfig(),
                              "tune": QUICK_TUNE if quick else TuneConfig(),
                              "battery": QUICK_BATTERY if quick else BatteryConfig()}
    cfg.update(configs or {})
    if trials is not None:
        cfg["tune"] = replace(cfg["tune"], trials=trials)  # type: ignore[type-var]
    size = "quick" if quick else "full"
    res = StudyResults(command=f"afsmc study {which}" + (" --quick" if quick else ""))
    res.notes.append(f"sizes ({size}): " + "; ".join(f"{k}: {cfg[k]}" for k in chosen))
    t0 = time.perf_counter()
    try:
        with StudyRunner(workers=workers, scheduler=scheduler, quiet=quiet) as runner:
            res.notes.append("engine: " + (scheduler or (f"a LocalCluster of {workers} "
                                                         "workers" if workers else "serial")))
            if "dt" in chosen:
                res.dt = run_dt(runner, out / "dt", cfg["dt"])  # type: ignore[arg-type]
            if "tune" in chosen:
                res.tune = run_tune(runner, out / "tune", cfg["tune"])  # type: ignore[arg-type]
            if "battery" in chosen:
                res.battery = run_battery(runner, out / "battery",
                                          cfg["battery"],  # type: ignore[arg-type]
                                          log_dir=str(out / "battery" / "logs") if logs
                                          else None)
    except StudyInterrupted:
        res.seconds = time.perf_counter() - t0
        res.notes.append("interrupted: the studies that had finished are reported")
        write_report(res, out)
        raise
    res.seconds = time.perf_counter() - t0
    return res, write_report(res, out)
