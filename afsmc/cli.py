"""The ``afsmc`` command line: parse, call, print. No logic lives here."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from afsmc.errors import UserError

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130


class _Parser(argparse.ArgumentParser):
    """argparse that reports bad options as one line and exit code 2 (its default too)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise UserError(message)


def _cmd_check_model(args: argparse.Namespace) -> int:
    import mujoco

    from afsmc.model import model_path
    from afsmc.modelcheck import compare_model, sample_states
    from afsmc.params import TABLE1_TRUE, InvalidParameter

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


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="afsmc", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("check-model", help="compare a MuJoCo model with the analytic model")
    p.add_argument("model", nargs="?", help="MJCF file (default: the shipped arm)")
    for name in ("L1", "L2", "m1", "m2", "g"):
        p.add_argument(f"--{name}", type=float, help=f"analytic {name} (default: Table 1)")
    p.add_argument("--samples", type=int, default=200, help="random states (default 200)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--tolerance", type=float, default=1e-8)
    p.set_defaults(func=_cmd_check_model)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    try:
        args = build_parser().parse_args(argv)
        return int(args.func(args))
    except UserError as exc:
        print(f"afsmc: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("afsmc: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED


if __name__ == "__main__":
    sys.exit(main())
