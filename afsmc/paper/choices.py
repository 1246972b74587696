"""What the paper leaves open, declared once: each choice's reading, range and reasons.

A ``Choice`` is one thing the paper does not state: the value the shipped paper scenarios take
(``reading``, and ``why`` we took it), the range a search may try (``low``..``high``, or
``options``) and why that range (``range_why``), and how a value becomes scenario overrides
(``keys``). ``laws`` names the paper laws it applies to; an empty tuple: every step (a choice
shared by all five). A choice with ``searched=False`` has one value in this code (no scenario
field offers another, or varying it would move the yardstick, not the reading); it is listed
with the reason.

Every value the paper states (Table 1, Table 2, the disturbance's 5 N and 1 rad/s, the rule
counts 7 and 5, FSMC's [-0.5, 0.5]) is not here and stays fixed. docs/paper.md's table of
open choices is ``markdown()`` of this list (a test holds them equal); ``afsmc study match``
searches the choices with ``searched=True``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

from afsmc.paper.results import PAPER_DISTURBANCE, TABLE2

__all__ = ["CHOICES", "DOC_BEGIN", "DOC_END", "Choice", "markdown", "overrides", "param_name",
           "readings", "update_doc"]

ADAPTIVE = ("afsmc61", "afsmc80", "shahnazi")
_K = TABLE2["K"]
_AMP = cast("tuple[float, float]", PAPER_DISTURBANCE["amplitude"])


@dataclass(frozen=True)
class Choice:
    """One open choice (module docstring). ``low``/``high``: a float range (log-uniform when
    ``log``); ``options``: a categorical one."""

    key: str
    what: str
    reading: Any
    unit: str
    why: str
    range_why: str
    keys: Callable[[Any], dict[str, Any]]
    laws: tuple[str, ...] = ()
    low: float | None = None
    high: float | None = None
    log: bool = False
    options: tuple[Any, ...] = ()
    searched: bool = True
    shown: str = field(default="")  # the reading as the docs print it ("" : the value)

    def range_text(self) -> str:
        if not self.searched:
            return "not searched"
        if self.options:
            return " | ".join(str(o) for o in self.options)
        return f"{self.low:g} to {self.high:g}" + (" (log)" if self.log else "")


def _pair(key: str) -> Callable[[Any], dict[str, Any]]:
    return lambda v: {key: [float(v), float(v)]}


def _one(key: str) -> Callable[[Any], dict[str, Any]]:
    return lambda v: {key: v}


def _none(_: Any) -> dict[str, Any]:
    return {}


CHOICES: tuple[Choice, ...] = (
    Choice("centre_x", "trajectory: circle centre, x", 1.0, "m",
           "well inside the workspace: |X| stays in [0.82, 1.42] m and |sin q2| >= 0.79",
           "any circle in the box of centres and radii stays reachable with |sin q2| >= 0.2 "
           "(preflight; a test checks the corners)",
           _one("trajectory.centre.0"), low=0.8, high=1.2),
    Choice("centre_y", "trajectory: circle centre, y", 0.5, "m", "as centre_x", "as centre_x",
           _one("trajectory.centre.1"), low=0.3, high=0.7),
    Choice("radius", "trajectory: circle radius", 0.3, "m",
           "a path that moves both joints over a wide arc", "as centre_x",
           _one("trajectory.radius"), low=0.1, high=0.35),
    Choice("period", "trajectory: one turn per", 2 * math.pi, "s",
           "1 rad/s, the disturbance's frequency", "a factor 2 slower or faster than the "
           "disturbance", _one("trajectory.period"), low=math.pi, high=4 * math.pi, log=True,
           shown="2 pi"),
    Choice("offset_x", "initial state: tip offset from X_d(0), x", 0.02, "m",
           "at rest, 2 cm off, so each law shows a transient and then its steady state",
           "up to 5 cm either way: a start the laws pull in within the first second",
           _one("initial.tip_offset.0"), low=-0.05, high=0.05),
    Choice("offset_y", "initial state: tip offset from X_d(0), y", -0.02, "m", "as offset_x",
           "as offset_x", _one("initial.tip_offset.1"), low=-0.05, high=0.05),
    Choice("disturbance_sign_x", "disturbance: sign of T_dX on the plant", 1, "",
           "T_dX = +5 sin(t) on the left of eq. (12)-(13): the plant feels -T_dX (section 5)",
           "-1: T_dX = -5 sin(t), i.e. the printed force acting on the plant as it stands",
           lambda v: {"disturbance.0.amplitude.0": v * _AMP[0]},
           options=(1, -1)),
    Choice("disturbance_sign_y", "disturbance: sign of T_dY on the plant", 1, "",
           "as disturbance_sign_x", "as disturbance_sign_x",
           lambda v: {"disturbance.0.amplitude.1": v * _AMP[1]}, options=(1, -1)),
    Choice("disturbance_phase", "disturbance: phase of 5 sin(t + phase)", 0.0, "rad",
           "sin(t) as printed, from t = 0", "a whole period",
           _one("disturbance.0.phase"), low=0.0, high=2 * math.pi),
    Choice("feedback", "feedback: where X and Xdot come from", "sensor", "",
           "the paper's premise: the end effector is measured, the Jacobian is not known "
           "(section 6)", "the two readings the code offers",
           _one("controller.feedback"), options=("sensor", "nominal_fk")),
    Choice("control_period", "control period (= the physics step, RK4)", 5e-4, "s",
           "a sampled-data controller as on hardware, MuJoCo's step",
           "1 ms to 0.1 ms, the servo rates of robot arms; `afsmc study dt` goes further",
           lambda v: {"dt": float(v), "plant.substeps": 1}, low=1e-4, high=1e-3, log=True),
    Choice("integrator", "integrator of the adaptive states", "explicit Euler", "",
           "one Euler step per control period, after the force of that step",
           "no scenario field offers another integrator; the first-order ones differ by "
           "O(delta s Psi dt), which the control period's range spans", _none,
           searched=False),
    Choice("duration", "duration, and \"after convergence\"", 10.0, "s",
           "long enough for the adaptive laws to settle; \"after convergence\" = the second "
           "half", "fixed: it sets the window the errors are read in, the yardstick itself",
           _none, searched=False),
    Choice("half_range", "rule base: half range of the centres (7 rules for (61), 5 for "
           "(80) and [38]; width = spacing)", None, "m/s",
           "0.3 for (61), 0.2 for (80) and [38]: evenly spaced Gaussians 0.1 m/s apart",
           "a decade either side of a typical |s| in the transient (0.05 to 1 m/s)",
           _one("controller.rules.half_range"), laws=ADAPTIVE, low=0.05, high=1.0, log=True,
           shown="0.3 (61), 0.2 (80, [38])"),
    Choice("eta0_scale", "initial consequents: eta_0 = scale x K c_j / max_j |c_j|", 1.0, "",
           "rho starts as a smooth saturation of Table 2's K sgn(s), where FSMC ends",
           "from no prior (0) to twice Table 2's K",
           lambda v: {"controller.eta0_gain": [v * _K[0], v * _K[1]]}, laws=ADAPTIVE,
           low=0.0, high=2.0),
    Choice("delta", "adaptation rate delta of eq. (77), both axes", 2000.0, "N/m",
           "the loop in s stays overdamped below about 1e4; its integral corner lies above the "
           "1 rad/s disturbance", "20x below the reading to 50x above, past the overdamped "
           "limit",
           _pair("controller.delta"), laws=ADAPTIVE, low=100.0, high=1e5, log=True),
    Choice("Gamma", "robust gain Gamma of (80), both axes", 2.0, "N",
           "a small margin for the approximation error alpha of (69), about 1 % of K",
           "0.1 N to 20 N: from nothing to about 12 % of K", _pair("controller.Gamma"),
           laws=("afsmc80",), low=0.1, high=20.0, log=True),
    Choice("gamma_mode", "robust term of (80)", "sign", "",
           "Gamma sgn(s), as the proof (79) bounds it (section 7)",
           "the two readings of (62)/(79)", _one("controller.gamma_mode"), laws=("afsmc80",),
           options=("sign", "tanh")),
    Choice("premise_rate", "[38]: rates of the Gaussian centres and widths", 0.01,
           "(m/s)^2/(N m/s)", "a typical s moves a centre by about 1 % of the rule spacing "
           "per second", "a decade either side; faster rates pull the rules onto s = 0",
           lambda v: {"controller.delta_c": [v, v], "controller.delta_w": [v, v]},
           laws=("shahnazi",), low=1e-3, high=0.1, log=True),
    Choice("pi_rate", "[38]: rates of the PI gains", 100.0, "N/m^2",
           "PI gains from 0, a slow integral on s", "a decade either side",
           lambda v: {"controller.gamma_p": [v, v], "controller.gamma_i": [v, v]},
           laws=("shahnazi",), low=10.0, high=1000.0, log=True),
    Choice("torque_limits_noise", "torque limits, sensor noise", "none", "",
           "the paper mentions neither", "not searched: `afsmc study battery` measures them",
           _none, searched=False),
)

#: the reading of ``half_range`` per law (the one choice whose reading differs between laws)
_HALF_RANGE = {"afsmc61": 0.3, "afsmc80": 0.2, "shahnazi": 0.2}


def param_name(choice: Choice, law: str | None = None) -> str:
    """The search's name of a choice: ``key`` if shared, ``<law>.<key>`` per law."""
    return choice.key if not choice.laws else f"{law}.{choice.key}"


def readings() -> dict[str, Any]:
    """Our reading of every searched choice, by ``param_name``."""
    out: dict[str, Any] = {}
    for c in CHOICES:
        if not c.searched:
            continue
        for law in c.laws or (None,):
            value = _HALF_RANGE[law] if c.key == "half_range" and law else c.reading
            out[param_name(c, law)] = value
    return out


def overrides(law: str, values: dict[str, Any]) -> dict[str, Any]:
    """The dotted scenario overrides of ``law`` for the searched values (by ``param_name``)."""
    out: dict[str, Any] = {}
    for c in CHOICES:
        if c.searched and (not c.laws or law in c.laws):
            out.update(c.keys(values[param_name(c, law)]))
    return out


def _value(c: Choice) -> str:
    if c.shown:
        return c.shown
    return f"{c.reading:g}" if isinstance(c.reading, float) else str(c.reading)


def markdown() -> str:
    """The table of open choices in docs/paper.md (section 8)."""
    def row(*cells: str) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    rows = [row(f"{c.what} (`{c.key}`)", ", ".join(c.laws) if c.laws else "every step",
                _value(c) + (f" {c.unit}" if c.unit else ""), c.why, c.range_text(),
                c.range_why) for c in CHOICES]
    return "\n".join([row("not given", "applies to", "our reading", "why", "range searched",
                          "why this range"), "|---|---|---|---|---|---|", *rows])


DOC_BEGIN = "<!-- open choices: generated from afsmc/paper/choices.py -->"
DOC_END = "<!-- end of open choices -->"


def update_doc(path: Path | str = Path(__file__).parents[2] / "docs" / "paper.md") -> None:
    """Rewrite the generated table between ``DOC_BEGIN`` and ``DOC_END`` in docs/paper.md."""
    p = Path(path)
    text = p.read_text(encoding="utf-8")
    head, _, rest = text.partition(DOC_BEGIN)
    _, _, tail = rest.partition(DOC_END)
    p.write_text(f"{head}{DOC_BEGIN}\n{markdown()}\n{DOC_END}{tail}", encoding="utf-8")
