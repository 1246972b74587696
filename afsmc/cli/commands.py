"""The commands of ``afsmc``: one ``_cmd_<name>`` per command; each calls the layers below with
plain values and prints. ``afsmc.cli.parser`` maps the command line to them."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from afsmc.errors import UserError

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
EXIT_PIPE_CLOSED = 141  # 128 + SIGPIPE: the output pipe was closed (afsmc laws | head)



def _cmd_check_model(args: argparse.Namespace) -> int:
    import mujoco

    from afsmc.arm.mjcf import model_path
    from afsmc.arm.params import TABLE1_TRUE, InvalidParameter
    from afsmc.check.model_check import compare_model, sample_states

    if args.arm:
        return _check_arm_model(args)
    path = Path(args.model) if args.model else model_path()
    if not path.is_file():
        raise UserError(f"{path}: no such model file")
    try:
        model = mujoco.MjModel.from_xml_path(str(path))
    except ValueError as exc:
        raise UserError(f"{path}: {str(exc).splitlines()[0]}") from None
    try:
        params = TABLE1_TRUE.replace(
            **{k: v for k in ("L1", "L2", "m1", "m2", "g") if (v := getattr(args, k)) is not None}
        )
    except InvalidParameter as exc:
        raise UserError(f"--{exc.field}: {exc.reason}") from None
    dev = compare_model(model, params, sample_states(args.samples, seed=args.seed))
    print(f"{path.name}: {dev.states} seeded states, analytic model {params}")
    for name, value in dev.rows():
        print(f"  {name:<18} max relative deviation {value:.3e}")
    verdict = "ok" if dev.ok(args.tolerance) else "FAIL"
    print(f"  worst {dev.worst:.3e} (tolerance {args.tolerance:.0e}): {verdict}")
    return EXIT_OK if dev.ok(args.tolerance) else EXIT_FAILED


def _check_arm_model(args: argparse.Namespace) -> int:
    """``check-model --arm``: MuJoCo against Pinocchio on random states of any arm."""
    from afsmc.arm.chain import SHIPPED_ARMS, Chain, arm_source
    from afsmc.arm.estimate import arm_spec
    from afsmc.arm.mjcf import exact_xml
    from afsmc.check.pinocchio_model import PINOCCHIO_TOLERANCE, PinocchioArm

    given = args.arm if args.arm in SHIPPED_ARMS else {"mjcf": args.arm, "tool": args.tool}
    source = arm_source(given)
    spec = arm_spec(source)
    try:
        model = spec.compile()
    except ValueError as exc:
        raise UserError(f"{source.mjcf}: {' '.join(str(exc).split())}") from None
    arm = PinocchioArm.build(exact_xml(spec), Chain.of(model, source.tool, where=source.name))
    res = arm.compare(states=args.samples, seed=args.seed)
    tolerance = min(args.tolerance, PINOCCHIO_TOLERANCE)
    print(f"{source.name}: {args.samples} seeded states, MuJoCo against Pinocchio "
          f"({len(arm.chain.joints)} joints, tool {source.tool!r})")
    for name, value in res.items():
        print(f"  {name:<18} max relative deviation {value:.3e}")
    worst = max(res.values())
    ok = worst <= tolerance
    print(f"  worst {worst:.3e} (tolerance {tolerance:.0e}): {'ok' if ok else 'FAIL'}")
    return EXIT_OK if ok else EXIT_FAILED


class _Progress:
    """A one-line progress bar on stderr, shown only on a terminal and for long runs."""

    def __init__(self, enabled: bool, label: str) -> None:
        import time

        self.enabled = enabled and sys.stderr.isatty()
        self.label = label
        self.start = time.monotonic()
        self.shown = False

    def __call__(self, k: int, n: int) -> None:
        import time

        if not self.enabled or (time.monotonic() - self.start < 0.5 and k < n):
            return
        width = 30
        done = int(width * k / max(n, 1))
        sys.stderr.write(f"\r{self.label} [{'#' * done}{'.' * (width - done)}] {100 * k // n:3d}%")
        sys.stderr.flush()
        self.shown = True
        if k >= n:
            sys.stderr.write("\n")


def _install_sigterm() -> None:
    import signal

    def handler(signum, frame):  # SIGTERM ends a run like Ctrl-C: finalize the log, exit 130
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, handler)


def _axes(m: dict[str, float]) -> list[str]:
    """The task axes a metrics row has (x, y, z on a spatial arm, rx, ry, rz on a pose)."""
    return [a for a in ("x", "y", "z", "rx", "ry", "rz", "ru", "rv") if f"max_abs_e_{a}" in m]


def _joints(m: dict[str, float]) -> list[int]:
    """The joints a metrics row has (1 .. n)."""
    n = 1
    while f"max_abs_tau_{n + 1}" in m:
        n += 1
    return list(range(1, n + 1))


def _cmd_run(args: argparse.Namespace) -> int:
    from afsmc.log import serve_run
    from afsmc.log.logged_run import default_log_path, run_and_log
    from afsmc.scenario.files import parse_overrides
    from afsmc.scenario.runs import load_checked
    from afsmc.scenario.shipped import resolve

    overrides = parse_overrides(args.set or [])
    scn = load_checked(resolve(args.scenario, kind="scenario"), overrides)
    out = Path(args.out) if args.out else default_log_path(scn)
    _install_sigterm()
    # a port in use (or --hold without --live) fails before the run
    with serve_run(live=args.live, host=args.host, port=args.port, speed=args.speed,
                   hold=args.hold, wait_for_client=args.wait_for_client) as write:
        logged = run_and_log(scn, out, progress=_Progress(not args.quiet, scn.name),
                             backend=args.backend, write=write)
    r, m = logged.result, logged.metrics
    if not args.quiet:
        from afsmc.tables import text_table

        print(f"{scn.name}: {r.controller} on {r.info.get('backend')}, {r.steps} steps of "
              f"{r.dt * 1e3:g} ms, status {r.status}" + (f" ({r.message})" if r.message else ""))
        if m:
            axes, joints = _axes(m), _joints(m)
            turns = [a for a in axes if a.startswith("r")]  # a pose's or a pointed axis's
            unit = f"m; rad for {', '.join(turns)}" if turns else "m"
            print(text_table(["task axis", *axes], [
                [f"max |e| after t = {m['t_transient']:g} s ({unit})",
                 *(m[f"max_abs_e_{a}"] for a in axes)],
                [f"rms e after the transient ({unit})", *(m[f"rms_e_{a}"] for a in axes)]]))
            print(text_table(["joint", *(str(j) for j in joints)], [
                ["max |tau| (N m)", *(m[f"max_abs_tau_{j}"] for j in joints)],
                ["chattering C_j, mean |dtau_j| per step (N m)",
                 *(m[f"chattering_{j}"] for j in joints)]]))
            if "max_e" in m:
                point = [a for a in axes if not a.startswith("r")]
                turn = (f"; max orientation error |e_o| {m['max_e_o']:.3g} rad"
                        if "max_e_o" in m else "")
                print(f"max |e| (Euclidean, {len(point)} axes) after the transient: "
                      f"{m['max_e']:.3g} m{turn}; max |tau| over {len(joints)} joints: "
                      f"{m['max_abs_tau']:.3g} N m")
        size = logged.path.stat().st_size / 1e6 if logged.path else 0.0
        print(f"log: {logged.path} ({size:.1f} MB, written in {logged.write_seconds:.2f} s)")
    if r.status == "interrupted":
        return EXIT_INTERRUPTED
    return EXIT_OK if r.ok else EXIT_FAILED


def _cmd_compare(args: argparse.Namespace) -> int:
    from afsmc.view.compare import compare_logs, format_comparison

    pairs = compare_logs([Path(p) for p in args.logs])
    print(format_comparison([row for row, _ in pairs]))
    if args.plots:
        from afsmc.view import plots

        results = [d.result for _, d in pairs]
        names = [str(row["log"]) for row, _ in pairs]
        out = Path(args.plots)
        written = [
            plots.tip_path(results, out / "tip_path.png", labels=names),
            plots.tracking_errors(results, out / "errors.png", labels=names,
                                  zoom_after=0.5 * float(results[0].t[-1])),
            plots.joint_torques(results, out / "torques.png", labels=names),
        ]
        if any("rho" in r.terms for r in results):
            written.append(plots.adaptive_gains(results, out / "adaptive_gains.png", labels=names))
        print("plots: " + ", ".join(str(p) for p in written))
    return EXIT_OK


def _cmd_validate(args: argparse.Namespace) -> int:
    from afsmc.check.validate import validate_log

    code = EXIT_OK
    for log in args.logs:
        report = validate_log(log, trajectory=not args.no_rerun,
                              imports=tuple(args.allow_import or ()))
        print(report.table())
        code = max(code, EXIT_OK if report.ok else EXIT_FAILED)
    return code


def _cmd_reproduce(args: argparse.Namespace) -> int:
    import shutil

    from afsmc.paper.reproduce import reproduce

    out = Path(args.out)
    print(f"afsmc reproduce: the paper's five steps, 4 baselines, 2 payload experiments -> {out}")
    rep = reproduce(out, duration=args.duration, validate=not args.no_validate)
    if args.docs:
        docs = Path(args.docs)
        docs.mkdir(parents=True, exist_ok=True)
        for key in ("fig12_errors_step3-2.png", "fig05_torques_step1.png",
                    "fig07_torques_step2.png", "payload_errors.png"):
            shutil.copy(rep.out / "figures" / key, docs / key)
    failed = [n for n, v in rep.validations.items() if not v.ok]
    print(f"report: {rep.out / 'report.md'} ({len(rep.figures)} figures, {rep.seconds:.0f} s)")
    if failed:
        print(f"validation FAILED for: {', '.join(failed)}")
    return EXIT_FAILED if failed else EXIT_OK


def _cmd_sweep(args: argparse.Namespace) -> int:
    from afsmc.cli.sweep_command import sweep_command

    return sweep_command(args, _install_sigterm)


def _cmd_bench(args: argparse.Namespace) -> int:
    from afsmc.bench.suite import format_table, run_bench, write_json

    def say(msg: str) -> None:
        if not args.quiet:
            print(f"  measuring: {msg}", file=sys.stderr, flush=True)

    res = run_bench(quick=args.quick, ivp_budget_s=args.ivp_budget, progress=say)
    print(format_table(res))
    if args.json:
        print(f"wrote: {write_json(res, args.json)}")
    return EXIT_OK


def _cmd_layout(args: argparse.Namespace) -> int:
    from afsmc.view.layouts import write_layout_for

    print(f"layout: {write_layout_for(args.log, args.out)} (Foxglove: Layout > Import from file)")
    return EXIT_OK


def _cmd_animate(args: argparse.Namespace) -> int:
    from afsmc.view.animate import animate_log

    a = animate_log(args.log, args.out, fps=args.fps, speed=args.speed)
    print(f"animation: {a.path} ({a.frames} frames, {a.size[0]}x{a.size[1]} px, "
          f"{a.path.stat().st_size / 1e6:.2f} MB)")
    return EXIT_OK


def _cmd_scenarios(args: argparse.Namespace) -> int:
    from afsmc.scenario.shipped import scenarios_dir, shipped_files

    for kind, title, what in (("scenario", "scenarios (afsmc run NAME)", "controller"),
                              ("sweep", "sweeps (afsmc sweep NAME)", "controllers")):
        rows = [["name", "path", what, "description"]]
        rows += [[f.name, f.relative, f.controller, f.description]
                 for f in shipped_files(kind)]  # type: ignore[arg-type]
        widths = [max(len(r[i]) for r in rows) for i in range(3)]
        print(f"shipped {title}:")
        for row in rows:
            print("  " + "  ".join(c.ljust(w) for c, w in zip(row, widths, strict=False))
                  + "  " + row[3])
        print()
    print(f"in {scenarios_dir()}; a file of the same path in the current folder wins")
    return EXIT_OK


def _cmd_laws(args: argparse.Namespace) -> int:
    from afsmc.control.registry import REGISTRY, UnknownLaw, resolve_law
    from afsmc.control.spec import describe
    from afsmc.tables import text_table

    for name in args.names or list(REGISTRY):
        try:  # named on the command line: chosen, so an import path is imported
            law: Any = resolve_law(name, imports=True)
        except UnknownLaw as exc:
            raise UserError(f"{name}: {exc}") from None
        doc = (law.__doc__ or "").strip().splitlines()[0]
        print(f"{name} ({law.__module__}.{law.__name__}): {doc}")
        print("runs on: every arm (the paper's two-link arm and any arm from an MJCF, "
              "plant.arm); a gain is one number or one per task axis")
        paper = not args.arm
        rows = [[r["name"], r["unit"] or "-", json.dumps(r["default"]),
                 *([json.dumps(r["paper"])] if paper else []),
                 "-" if r["tune"] is None else f"{r['tune'][0]:g} .. {r['tune'][1]:g}",
                 r["doc"]] for r in describe(law.Spec)]
        print(text_table(["parameter", "unit", "default",
                          *(["on the paper's arm"] if paper else []), "tuning range",
                          "meaning"], rows))
        print()
    return EXIT_OK


def _cmd_study(args: argparse.Namespace) -> int:
    import os

    from afsmc.scenario.shipped import resolve
    from afsmc.study.report import count_table
    from afsmc.study.shared import StudyInterrupted
    from afsmc.study.suite import run_studies

    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    if workers < 0:
        raise UserError("--workers: must be >= 0")
    if args.trials is not None and args.trials < 1:
        raise UserError("--trials: must be >= 1")
    laws = None
    if args.laws is not None:
        laws = tuple(n.strip() for n in args.laws.split(",") if n.strip())
        if not laws:
            raise UserError("--laws: name at least one law")
    scenario = None
    if args.scenario is not None:
        try:
            scenario = str(resolve(args.scenario))
        except UserError as exc:
            raise UserError(f"--scenario {exc}") from None
    out = Path(args.out)
    _install_sigterm()
    try:
        res, report = run_studies(args.which, out, quick=args.quick, workers=workers,
                                  scheduler=args.scheduler, trials=args.trials,
                                  logs=args.logs, quiet=args.quiet, laws=laws,
                                  scenario=scenario, arm=args.arm)
    except StudyInterrupted:
        print(f"interrupted: finished results and {out / 'report.md'} kept", file=sys.stderr)
        return EXIT_INTERRUPTED
    if res.arm is not None:
        print(f"the paper's claims, judged on {res.arm}'s runs:")
    print(count_table(res.conditions))
    if res.match is not None:
        from afsmc.study.match_report import match_lines

        for line in match_lines(res.match):
            print(f"- {line}")
    print(f"report: {report} ({res.seconds:.0f} s)")
    return EXIT_OK
