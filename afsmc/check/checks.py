"""One check's result, and the report that turns a list of them into a verdict.

A check either ran (its largest residual against its tolerance: ok or FAIL) or did not run, and
then says why: "n/a" (not applicable: the log cannot support it, e.g. a per-step replay of a
thinned log) or "skipped" (the user asked, e.g. ``--no-rerun``). Each check has a kind:

- ``model``: the attached MuJoCo model against the analytic model (no motion involved);
- ``log``: the log's rows against themselves through the analytic kinematics (tip sensor,
  tau_ext = J^T F_ext);
- ``dynamic``: the logged motion against eq. (1) (per-step replay, analytic rerun).

Verdicts: ``FAIL`` when any check that ran failed; otherwise ``incomplete`` when no dynamic
check ran (the model and the log's kinematics agree, but nothing shows that the logged motion
obeys eq. (1)); otherwise ``ok``. Only ``ok`` passes (``afsmc validate`` exits 0); ``FAIL``
and ``incomplete`` exit 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from afsmc.tables import text_table

__all__ = ["DYNAMIC", "KINDS", "Check", "ValidationReport"]

KINDS = ("model", "log", "dynamic")
DYNAMIC = "dynamic"
NOT_APPLICABLE, SKIPPED = "n/a", "skipped"


@dataclass(frozen=True)
class Check:
    """``value``: the largest residual (SI units, or relative; NaN when the check did not run);
    ``p99``: its 99th percentile where it has one; ``not_run``: "" when it ran, else "n/a" or
    "skipped", with ``why``."""

    name: str
    kind: str
    value: float
    p99: float | None
    tolerance: float
    detail: str = ""
    not_run: str = ""
    why: str = ""

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise ValueError(f"check kind must be one of {KINDS}, got {self.kind!r}")

    @classmethod
    def not_applicable(cls, name: str, kind: str, tolerance: float, why: str,
                       detail: str = "") -> Check:
        return cls(name, kind, math.nan, None, tolerance, detail, NOT_APPLICABLE, why)

    @classmethod
    def skipped(cls, name: str, kind: str, tolerance: float, why: str,
                detail: str = "") -> Check:
        return cls(name, kind, math.nan, None, tolerance, detail, SKIPPED, why)

    @property
    def ran(self) -> bool:
        return not self.not_run

    @property
    def ok(self) -> bool:
        return self.ran and math.isfinite(self.value) and self.value <= self.tolerance

    @property
    def result(self) -> str:
        """"ok", "FAIL", "n/a" or "skipped"."""
        if not self.ran:
            return self.not_run
        return "ok" if self.ok else "FAIL"

    @property
    def what(self) -> str:
        if self.ran:
            return self.detail
        reason = "not applicable" if self.not_run == NOT_APPLICABLE else "skipped"
        return f"{reason}: {self.why}"


@dataclass
class ValidationReport:
    log: str
    checks: list[Check]
    notes: list[str]

    @property
    def failed(self) -> list[Check]:
        return [c for c in self.checks if c.ran and not c.ok]

    @property
    def dynamic_ran(self) -> list[Check]:
        return [c for c in self.checks if c.kind == DYNAMIC and c.ran]

    @property
    def verdict(self) -> str:
        """"FAIL", "incomplete" (no dynamic check ran) or "ok"."""
        if self.failed:
            return "FAIL"
        return "ok" if self.dynamic_ran else "incomplete"

    @property
    def ok(self) -> bool:
        return self.verdict == "ok"

    def check(self, name: str) -> Check:
        return next(c for c in self.checks if c.name == name)

    def value(self, name: str) -> float:
        return self.check(name).value

    def verdict_line(self) -> str:
        verdict = self.verdict
        if verdict == "FAIL":
            why = "failed: " + ", ".join(c.name for c in self.failed)
        elif verdict == "incomplete":
            by_reason: dict[str, list[str]] = {}
            for c in self.checks:
                if c.kind == DYNAMIC:
                    by_reason.setdefault(c.what, []).append(c.name)
            why = ("no dynamic check ran: " + "; ".join(
                f"{', '.join(names)} {what}" for what, names in by_reason.items())
                + ". The model and the log's kinematics agree with the analytic model, "
                "but nothing shows that the logged motion obeys eq. (1)")
        else:
            ran = [c for c in self.checks if c.ran]
            why = (f"all {len(ran)} checks that ran passed, {len(self.dynamic_ran)} of them "
                   "dynamic")
        return f"verdict: {verdict} ({why})"

    def table(self) -> str:
        rows = [[c.name, c.kind, c.value if c.ran else "-",
                 "-" if c.p99 is None else c.p99, c.tolerance, c.result, c.what]
                for c in self.checks]
        text = text_table(["check", "kind", "max", "p99", "tolerance", "result", "what"], rows)
        ran = [c.name for c in self.checks if c.ran]
        not_run = [c.name for c in self.checks if not c.ran]
        lines = [f"{self.log}:", text, *self.notes, "ran: " + (", ".join(ran) or "nothing")]
        if not_run:
            lines.append("did not run: " + ", ".join(not_run) + " (see 'what')")
        return "\n".join([*lines, self.verdict_line()])
