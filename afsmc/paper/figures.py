"""The reproduction's figures: the counterparts of the paper's Figs. 3-16, the baselines and the
payload experiments, laid out from a ``Reproduction`` record (the drawing is ``plots``)."""

from __future__ import annotations

from pathlib import Path

from afsmc.paper.reproduction import Reproduction
from afsmc.scenario.build import make_controller
from afsmc.scenario.shipped import BASELINES
from afsmc.view import plots

__all__ = ["draw_figures"]


def draw_figures(rep: Reproduction) -> dict[str, Path]:
    d = rep.out / "figures"
    r = {name: run.result for name, run in rep.runs.items()}
    zoom = 0.5 * float(r["step1"].t[-1])
    figs: dict[str, Path] = {}

    def add(key: str, path: Path) -> None:
        figs[key] = path

    add("Fig. 3: desired and actual tip path (SMC, AFSMC 80)",
        plots.tip_path([r["step1"], r["step3-2"]], d / "fig03_tip_path.png",
                       labels=["SMC (36)", "AFSMC (80)"], title="Tip path, step 1 and step 3-2"))
    pairs = [
        ("4", "5", "step1", None, "SMC (36)"),
        ("6", "7", "step2", None, "FSMC"),
        ("8", "9", "step3-1", "step2", "AFSMC (61)"),
        ("12", "13", "step3-2", "step3-1", "AFSMC (80)"),
        ("15", "16", "step3-3", "step3-2", "Shahnazi [38] (reconstructed)"),
    ]
    label = {"step1": "SMC (36)", "step2": "FSMC", "step3-1": "AFSMC (61)",
             "step3-2": "AFSMC (80)", "step3-3": "Shahnazi [38] (reconstructed)"}
    for fe, ft, name, versus, title in pairs:
        add(f"Fig. {fe}: tracking error, {title}",
            plots.tracking_errors([r[name]], d / f"fig{int(fe):02d}_errors_{name}.png",
                                  labels=[title], zoom_after=zoom,
                                  title=f"Tracking error, {title}"))

        runs = [r[name]] + ([r[versus]] if versus else [])
        labels = [title] + ([label[versus]] if versus else [])
        add(f"Fig. {ft}: joint torques, {' vs '.join(labels)}",
            plots.joint_torques(runs, d / f"fig{int(ft):02d}_torques_{name}.png", labels=labels,
                                title=f"Joint torques, {' vs '.join(labels)}", zoom_after=zoom))
    add("Fig. 10: fuzzy gains rho, AFSMC (61)",
        plots.adaptive_gains([r["step3-1"]], d / "fig10_rho_step3-1.png", labels=["AFSMC (61)"]))
    add("Fig. 14: fuzzy gains rho, AFSMC (80)",
        plots.adaptive_gains([r["step3-2"]], d / "fig14_rho_step3-2.png", labels=["AFSMC (80)"]))
    rules = {}
    for name in ("step3-1", "step3-2", "step3-3"):
        ctrl = make_controller(rep.scenarios[name])
        rules[label[name]] = ctrl.rules if hasattr(ctrl, "rules") else None
    from afsmc.control.fuzzy import RuleBase

    add("Figs. 1 and 11: membership functions",
        plots.memberships({k: v for k, v in rules.items() if isinstance(v, RuleBase)},
                          d / "fig11_memberships.png"))
    base = [*(r[n] for n in BASELINES), r["step3-2"]]
    names = [*BASELINES, "afsmc80"]
    add("Baselines: tracking error",
        plots.tracking_errors(base, d / "baselines_errors.png", labels=names, zoom_after=zoom,
                              title="Baselines and AFSMC (80)"))
    add("Baselines: joint torques",
        plots.joint_torques(base, d / "baselines_torques.png", labels=names,
                            title="Baselines and AFSMC (80)", zoom_after=zoom))

    pay = [r["payload_grasp"], r["tool_change"]]
    add("Payload experiments: tracking error",
        plots.tracking_errors(pay, d / "payload_errors.png", labels=["payload_grasp",
                                                                     "tool_change"],
                              title="Grasp (2 kg, +0.1 m) and tool change (+0.15 m), AFSMC (80)"))
    add("Payload experiments: joint torques",
        plots.joint_torques(pay, d / "payload_torques.png", labels=["payload_grasp",
                                                                    "tool_change"]))
    return figs
