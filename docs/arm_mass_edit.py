"""The negative control of the README's arm validation table: one body's mass edited by 1 % in
a log's attached model.xml must fail ``afsmc validate``.

    python docs/arm_mass_edit.py logs/puma_circle.mcap link2 [--scale 1.01]

Reads the log, multiplies the body's mass in the attached model (MuJoCo's spec, written at
full precision) by ``--scale``, validates the edited log in memory as ``afsmc validate`` does
(the rerun included) and prints the table; exit 0 when the verdict is FAIL, 1 when it is not.
Both engines read the edited file, so they agree on its M (``model`` passes): the logged motion
does not follow it (``replay_qd`` fails).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys

import mujoco

from afsmc import log as mcaplog
from afsmc.arm.mjcf import exact_xml
from afsmc.check.validate import validate_data


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("log")
    p.add_argument("body")
    p.add_argument("--scale", type=float, default=1.01)
    args = p.parse_args(argv)
    data = mcaplog.read(args.log)
    spec = mujoco.MjSpec.from_string(data.model_xml)
    body = spec.body(args.body)
    if body is None:
        p.error(f"{args.log}: the attached model has no body {args.body!r}")
    before = float(body.mass)
    body.mass = before * args.scale
    edited = dataclasses.replace(data, attachments={
        **data.attachments, "model.xml": exact_xml(spec).encode()})
    print(f"{args.log}: body {args.body!r} mass {before:g} -> {body.mass:g} kg "
          f"(x {args.scale:g}) in the attached model.xml")
    report = validate_data(edited, name=args.log)
    print(report.table())
    return 0 if report.verdict == "FAIL" else 1


if __name__ == "__main__":
    sys.exit(main())
