"""``afsmc sweep FILE [--resume OUT]``: run a sweep, its rows on disk as they arrive.

Every finished row is a line of OUT/results.csv as soon as it arrives (flushed, synced at
least once a second): a kill of the sweep, a worker or the machine loses only the runs in
flight. ``--resume OUT`` runs only the samples with no row there (``afsmc.sweep.resume``) and
ends with the results.csv an uninterrupted run writes. At the end results.csv is put in
run-id order, and summary.md, the parquet file and the plots are made from it.
"""

from __future__ import annotations

import argparse
import csv
import os
import sys
import time
from pathlib import Path

from afsmc.errors import UserError

__all__ = ["sweep_command"]

EXIT_OK, EXIT_INTERRUPTED = 0, 130


def sweep_command(args: argparse.Namespace, install_sigterm) -> int:
    from afsmc.scenario.shipped import resolve
    from afsmc.sweep.execute import metric_columns, run_sweep
    from afsmc.sweep.file import Samples, load_sweep
    from afsmc.sweep.output import CsvRows, columns_for, sort_rows, summarize, write_outputs
    from afsmc.sweep.progress import Progress
    from afsmc.sweep.resume import Pick, check_manifest, done_rows, manifest, write_manifest

    spec, bases = load_sweep(resolve(args.sweep, kind="sweep"))
    samples = Samples(spec, bases)
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 0:
        raise UserError("--workers: must be >= 0")
    resume = getattr(args, "resume", None)
    if resume and args.out and Path(args.out) != Path(resume):
        raise UserError("--out: not with --resume (the sweep goes on in the folder it names)")
    out = Path(resume or args.out or f"reports/sweeps/{spec.name}")
    columns = columns_for(spec.varied, metric_columns(samples.representatives()))
    about = manifest(spec, bases, columns, len(samples))
    done: set[int] = set()
    if resume:
        check_manifest(out, about)
        done = done_rows(out / "results.csv", columns, len(samples))
    todo = Pick(samples, done)
    live = CsvRows(out / "results.csv", columns, append=bool(done),
                   on_create=lambda: write_manifest(out, about))
    log_dir = str(out / "logs") if args.logs else None
    engine = (args.scheduler or (f"a LocalCluster of {workers} worker processes" if workers
                                 else "this process (serial)"))
    print(f"sweep {spec.name}: {len(todo)} runs on {engine} -> {out}"
          + (f" ({len(done)} of {len(samples)} already done)" if resume else ""))
    install_sigterm()
    t0 = time.perf_counter()
    progress = Progress(already=len(done), enabled=False if args.quiet else None)

    def on_row(row, n_done, total):
        live.add(row)
        progress.update(row, n_done, total)

    interrupted = False
    try:
        if len(todo):
            _, interrupted = run_sweep(todo, workers=workers, scheduler=args.scheduler,
                                       log_dir=log_dir, on_row=on_row, batch=args.batch,
                                       keep=False)
    finally:
        live.close()
        progress.close()
    minutes = (time.perf_counter() - t0) / 60.0
    if not (out / "results.csv").is_file():  # no row finished: the header alone
        write_manifest(out, about)
        with (out / "results.csv").open("w", newline="", encoding="utf-8") as f:
            csv.writer(f).writerow(columns)
    rows = sort_rows(out / "results.csv", keep=[  # what the summary and the plots read
        "run_id", "controller", "status", "message", *spec.varied,
        "max_abs_e_x", "max_abs_e_y", "max_abs_e_z"])
    rate = (len(rows) - len(done)) / minutes if minutes > 0 else float("nan")
    summary = summarize(rows, title=spec.name, interrupted=interrupted, total=len(samples),
                        throughput=rate, workers=engine)
    written = write_outputs(out, rows, columns, spec.varied, summary, rows_written=True)
    print(summary.split("\n", 2)[2].strip())
    print("wrote: " + ", ".join(str(p) for p in written))
    if not args.quiet and not sys.stderr.isatty() and interrupted:
        print(f"interrupted: afsmc sweep {args.sweep} --resume {out} goes on", file=sys.stderr)
    return EXIT_INTERRUPTED if interrupted else EXIT_OK
