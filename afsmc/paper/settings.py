"""The report's setup section, read from the resolved scenarios and compared with the paper.

Nothing here is written by hand: every value comes from a ``Scenario`` of the reproduction, and
each "as the paper's Table 1/2" is a comparison with ``afsmc.paper.results``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping

import numpy as np

from afsmc import metrics
from afsmc.arm.params import ArmParams
from afsmc.control.fuzzy import RuleBase
from afsmc.paper.results import PAPER_DISTURBANCE, TABLE1_NOMINAL, TABLE1_TRUE, TABLE2
from afsmc.scenario.schema import Scenario
from afsmc.tables import markdown_table

__all__ = ["controller_table", "describe_rules", "describe_trajectory", "setup_lines",
           "vec"]

ARM_UNITS = {"L1": "m", "L2": "m", "m1": "kg", "m2": "kg", "g": "m/s^2"}


def vec(value) -> str:
    """A setting as written: 170 -> "170", [170, 150] -> "(170, 150)", nested lists too."""
    if isinstance(value, (list, tuple)):
        return "(" + ", ".join(vec(v) for v in value) + ")"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _is_diagonal_scalar(m) -> bool:
    return m[0][1] == 0 and m[1][0] == 0 and m[0][0] == m[1][1]


def _field(spec, name: str) -> tuple[str, str]:
    """(name as written in a scenario, SI unit) of a law parameter, from the law's Spec."""
    field = type(spec).model_fields[name]
    extra = field.json_schema_extra if isinstance(field.json_schema_extra, dict) else {}
    return field.alias or name, str(extra.get("unit", ""))


def _setting(spec, name: str, value) -> str:
    label, unit = _field(spec, name)
    if name == "beta" and _is_diagonal_scalar(value):
        return f"beta = {value[0][0]:g} I" + (f" {unit}" if unit else "")
    return f"{label} = {vec(value)}" + (f" {unit}" if unit else "")


def describe_rules(spec) -> str:
    """A rule base as built for the controller: count, centres, spacing and width (m/s)."""
    rules = RuleBase.from_spec(spec)
    c, w = rules.centres[0], rules.widths[0]
    steps = sorted({round(float(d), 12) for d in (c[1:] - c[:-1])})
    spacing = f"{steps[0]:g} m/s apart" if len(steps) == 1 else "unevenly spaced"
    widths = sorted({round(float(x), 12) for x in w})
    width = f"width {widths[0]:g} m/s" if len(widths) == 1 else "widths " + vec(widths) + " m/s"
    return (f"{rules.size} Gaussians ({', '.join(rules.terms)}) on s in "
            f"[{c.min():g}, {c.max():g}] m/s, {spacing}, {width}")


def _controller_settings(scn: Scenario) -> str:
    spec = scn.controller
    # the posture term and M_x's pseudo-inverse act only on an arm with a null space (n > m)
    data = spec.model_dump(exclude={"type", "feedback", "nullspace", "regularisation"})
    parts = []
    for name, value in data.items():
        if name == "rules":
            parts.append("rules: " + describe_rules(spec.rules))  # type: ignore[attr-defined]
        elif name == "eta0" and value is None:
            continue
        elif name == "eta0_gain" and data.get("eta0") is None:
            parts.append(f"eta_0 = gain c_j / max_j abs(c_j) with gain = {vec(value)} N")
        elif name == "gamma_width" and data.get("gamma_mode") != "tanh":
            continue
        elif name == "gamma_mode":
            parts.append("Gamma term: " + ("Gamma sgn(s)" if value == "sign"
                                           else "Gamma tanh(s / gamma_width)"))
        else:
            parts.append(_setting(spec, name, value))
    return "; ".join(parts)


def controller_table(scenarios: Mapping[str, Scenario]) -> str:
    """One row per run: the law and every one of its settings, as the scenario resolved them."""
    rows = [[name, scn.controller.type, _controller_settings(scn)]
            for name, scn in scenarios.items()]
    return markdown_table(["run", "law", "settings (as resolved from the scenario)"], rows)


def _grouped(values: Mapping[str, str]) -> str:
    """"V" when every run has V, else "V (runs a, b); W (run c)"."""
    groups: dict[str, list[str]] = {}
    for run, v in values.items():
        groups.setdefault(v, []).append(run)
    if len(groups) == 1:
        return next(iter(groups))
    return "; ".join(f"{v} ({'runs' if len(r) > 1 else 'run'} {', '.join(r)})"
                     for v, r in groups.items())


def _arm(arm, payload, table: ArmParams, column: str) -> str:
    text = ", ".join(f"{k} = {getattr(arm, k):g} {u}" for k, u in ARM_UNITS.items())
    differ = [f"{k} {getattr(arm, k):g} against {getattr(table, k):g}" for k in ARM_UNITS
              if not math.isclose(getattr(arm, k), getattr(table, k))]
    same = f"Table 1's {column} column" if not differ else (
        f"differs from Table 1's {column} column: " + ", ".join(differ))
    held = "" if payload is None else (
        f", holding {payload.mass:g} kg at offset {vec(payload.offset)} m")
    return f"{text}{held} ({same})"


def describe_trajectory(spec) -> str:
    if spec.type == "circle":
        return (f"a circle of radius {spec.radius:g} m about {vec(spec.centre)} m, period "
                f"{spec.period:.4g} s ({2 * math.pi / spec.period:.3g} rad/s), phase "
                f"{spec.phase:g} rad")
    if spec.type == "figure_eight":
        return (f"a figure eight about {vec(spec.centre)} m, amplitudes {vec(spec.amplitude)} m, "
                f"period {spec.period:g} s")
    if spec.type == "minimum_jerk":
        return (f"a minimum-jerk move from {vec(spec.start)} to {vec(spec.goal)} m in "
                f"{spec.move_time:g} s from t = {spec.t0:g} s")
    return f"a fixed point {vec(spec.point)} m"


def _initial(scn: Scenario) -> str:
    ini = scn.initial
    speed = "at rest" if not any(ini.qd) else f"qd = {vec(ini.qd)} rad/s"
    if ini.q is not None:
        return f"q = {vec(ini.q)} rad, {speed}"
    return (f"tip at X_d(0) + {vec(ini.tip_offset)} m ({math.hypot(*ini.tip_offset):.3g} m "
            f"off the path; elbow with sin q2 {'>' if ini.elbow > 0 else '<'} 0), {speed}")


def _disturbance(scn: Scenario) -> str:
    parts = []
    for d in scn.disturbance:
        if d.type == "sine":
            paper = (tuple(d.amplitude) == PAPER_DISTURBANCE["amplitude"]
                     and d.omega == PAPER_DISTURBANCE["omega"] and d.phase == 0)
            a = (f"{d.amplitude[0]:g}" if d.amplitude[0] == d.amplitude[1]
                 else vec(d.amplitude))
            phase = f" + {d.phase:g}" if d.phase else ""
            parts.append(f"{a} sin({d.omega:g} t{phase}) N"
                         + (" (the paper's, Table 1)" if paper else " (not the paper's)"))
        elif d.type == "step":
            parts.append(f"a step of {vec(d.value)} N at t = {d.t0:g} s")
        elif d.type == "constant":
            parts.append(f"a constant {vec(d.value)} N")
        else:
            parts.append(f"white noise of sigma {vec(d.sigma)} N")
    return " + ".join(parts) if parts else "none"


def _nonzero(model) -> dict[str, object]:
    """The fields of a pydantic model that are not zero (nested models flattened)."""
    out: dict[str, object] = {}
    for key, value in model.model_dump().items():
        if isinstance(value, dict):
            out.update({f"{key}.{k}": v for k, v in value.items() if v})
        elif value:
            out[key] = value
    return out


def _noise(scn: Scenario) -> str:
    active = _nonzero(scn.noise)
    return "none" if not active else ", ".join(
        f"{k} {'step' if k.startswith('quantization') else 'sigma'} {v:g}"
        for k, v in active.items())


#: plant fields that add effects beyond eq. (1) (the controllers' model never has them)
PLANT_EFFECTS = ("joint_damping", "joint_friction", "armature", "links", "control_delay",
                 "torque_limit")


def _plant_effects(scn: Scenario) -> str:
    """The plant's settings beyond eq. (1) that differ from the schema's defaults."""
    from afsmc.scenario.sources import PAPER_ARM

    plant = scn.plant
    defaults = {**{k: f.default for k, f in type(plant).model_fields.items()},
                **PAPER_ARM.with_defaults({})["plant"]}
    changed = [f"{k} = {vec(getattr(plant, k))}" for k in PLANT_EFFECTS
               if k in defaults and not _same(getattr(plant, k), defaults[k])]
    return "none (the plant is eq. (1))" if not changed else "; ".join(changed)


def _same(value, default) -> bool:
    """A setting equal to its default, one number for every joint read as that number on each."""
    if isinstance(value, str) or isinstance(default, str) or value is None or default is None:
        return value == default
    a, b = np.broadcast_arrays(np.asarray(value, dtype=float), np.asarray(default, dtype=float))
    return bool(np.array_equal(a, b))


def _feedback(scn: Scenario) -> str:
    if scn.controller.feedback == "sensor":
        return ("X, Xdot from a tip sensor on the true plant; J, M_x, H_x from the joint state "
                "and the nominal parameters; tau = J_hat^T F")
    return "X, Xdot from the joint state through the nominal kinematics (no tip sensor)"


def _as_lists(value):
    """Tuples (nested) as the lists a validated scenario holds."""
    return [_as_lists(v) for v in value] if isinstance(value, (list, tuple)) else value


def _table2(scenarios: Mapping[str, Scenario]) -> str:
    """Which runs use Table 2's K, lambda, beta, and where a run differs."""
    uses: list[str] = []
    differs: list[str] = []
    for name, scn in scenarios.items():
        spec = scn.controller
        diff = []
        for field in ("K", "lam", "beta"):
            if hasattr(spec, field):
                value = getattr(spec, field)
                if value != _as_lists(TABLE2[field]):
                    diff.append(_setting(spec, field, value))
        (differs if diff else uses).append(name if not diff else f"{name} ({', '.join(diff)})")
    text = f"Table 2's gains (K, lambda, beta, where the law has them) in: {', '.join(uses)}"
    if differs:
        text += f"; other values in: {'; '.join(differs)}"
    return text + "."


def _integrator(model_xml: str | None) -> str:
    if not model_xml:
        return ""
    m = re.search(r'integrator="([^"]+)"', model_xml)
    return f", integrator {m.group(1)}" if m else ""


def setup_lines(scenarios: Mapping[str, Scenario], t_transient: Mapping[str, float],
                model_xml: Mapping[str, str | None]) -> list[str]:
    """The setup bullets: arm, nominal model, disturbance, feedback, timing, path, start, noise,
    and which runs use the paper's gains; then the metric definitions."""
    from afsmc.scenario.sources import nominal_params, payload_of, true_params

    def each(describe) -> str:
        return _grouped({n: describe(s) for n, s in scenarios.items()})

    plant = {n: f"{_arm(true_params(s), payload_of(s.plant.payload), TABLE1_TRUE, 'true')}, "
                f"simulated by the {s.plant.backend} backend{_integrator(model_xml.get(n))}, "
                f"{s.plant.substeps} substep(s) per control step"
             for n, s in scenarios.items()}
    nominal = {n: _arm(nominal_params(s), payload_of(s.nominal.payload), TABLE1_NOMINAL, "hat")
               for n, s in scenarios.items()}
    timing = {n: f"dt = {s.dt * 1e3:g} ms, duration {s.duration:g} s"
              for n, s in scenarios.items()}
    late = {n: f"t >= {t_transient[n]:.4g} s" for n in scenarios if n in t_transient}
    return [
        f"- Plant (true arm, point masses): {_grouped(plant)}.",
        f"- Controller's model (nominal): {_grouped(nominal)}. The paper prints L2_hat = "
        f"{TABLE1_NOMINAL.L2:g} in kg; we read metres (docs/paper.md).",
        f"- Disturbance T_dX per axis: {each(_disturbance)}; the plant feels -T_dX at the tip "
        "(eq. 12-13; the sign reading is in docs/paper.md).",
        f"- Feedback: {each(_feedback)}. The controller "
        "works in the base frame; the paper's tip-frame closed forms (82)-(90) are a "
        "cross-check held by the tests (docs/paper.md).",
        f"- Time: {_grouped(timing)}.",
        f"- Desired path: {each(lambda s: describe_trajectory(s.trajectory))}.",
        f"- Start: {each(_initial)}.",
        f"- Measurement noise and quantization: {each(_noise)}.",
        f"- Plant effects beyond eq. (1): {each(_plant_effects)}.",
        f"- {_table2(scenarios)}",
        f"- \"After convergence\": {_grouped(late)} (the second half of each run). Chattering "
        "index, per joint, C_j = mean |tau_j[k+1] - tau_j[k]| per control step over that window; "
        f"HF power = share of the torque's power above {metrics.CHATTER_CUTOFF_HZ:g} Hz "
        "(afsmc/metrics.py).",
    ]

