"""The scenario and sweep files shipped with the package (the MJCF models: ``afsmc.arm.mjcf``).

They live in ``models/`` and ``scenarios/`` at the top of the source tree and are installed as
the packages ``afsmc._models`` and ``afsmc._scenarios``, so they are found the same way whether
afsmc is installed editable or not, and never relative to the working directory.

``resolve(arg, kind=...)`` turns what a user types into a file: a real file always wins; else
the shipped file of that name, with or without ``.yaml``, its folder or a leading
``scenarios/`` (``step1_smc``, ``paper/step1_smc``, ``scenarios/paper/step1_smc.yaml``).
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Literal

from afsmc.errors import UserError
from afsmc.scenario.yaml_io import load_yaml

__all__ = [
    "ARM_SCENARIOS",
    "ShippedFile",
    "baseline_scenarios",
    "law_scenarios",
    "paper_scenarios",
    "resolve",
    "scenario_path",
    "scenarios_dir",
    "shipped_files",
]

#: The one table of the shipped runs of the paper's section 7: paper step -> (law, scenario).
#: Everything that lists the paper steps or their laws derives from it (a test holds each file's
#: controller.type equal to its law).
PAPER_STEPS: dict[str, tuple[str, str]] = {
    "1": ("smc36", "paper/step1_smc.yaml"),
    "2": ("fsmc", "paper/step2_fsmc.yaml"),
    "3-1": ("afsmc61", "paper/step3_1_afsmc61.yaml"),
    "3-2": ("afsmc80", "paper/step3_2_afsmc80.yaml"),
    "3-3": ("shahnazi", "paper/step3_3_shahnazi.yaml"),
}
#: The shipped baselines: law -> scenario (each file is named after its law).
BASELINES: dict[str, str] = {law: f"baselines/{law}.yaml" for law in
                             ("smc19", "smc_boundary", "computed_torque", "super_twisting")}
#: The built-in laws that are neither the paper's nor in its reproduction: law -> scenario
#: (on the paper's arm and path, as the baselines).
OTHER_LAWS: dict[str, str] = {"osc": "baselines/osc.yaml"}
#: The shipped scenario of each shipped arm from an MJCF (``afsmc study --arm NAME`` runs it);
#: the paper's two_link_elbow has the paper steps.
ARM_SCENARIOS: dict[str, str] = {
    "three_link": "arms/three_link_circle.yaml",
    "puma560": "arms/puma_circle.yaml",
    "ur5e": "arms/ur5e_grasp.yaml",
}
SWEEPS_FOLDER = "sweeps"

Kind = Literal["scenario", "sweep"]


def scenarios_dir() -> Path:
    """``scenarios/`` of the source tree that is imported (an editable install made from another
    checkout must not hide its files), else the installed package ``afsmc._scenarios``."""
    source = Path(__file__).resolve().parents[2] / "scenarios"
    if (source / "__init__.py").is_file() and (source / "paper").is_dir():
        return source
    return Path(str(resources.files("afsmc._scenarios")))


def scenario_path(relative: str) -> Path:
    """A shipped scenario, e.g. ``scenario_path("paper/step1_smc.yaml")``."""
    return scenarios_dir() / relative


def paper_scenarios() -> list[Path]:
    """The five paper steps, in the paper's order."""
    return [scenario_path(relative) for _, relative in PAPER_STEPS.values()]


def baseline_scenarios() -> list[Path]:
    return [scenario_path(relative) for relative in BASELINES.values()]


def law_scenarios() -> dict[str, str]:
    """Every built-in law's shipped scenario: law -> scenario (the paper's steps, the
    baselines, the other laws)."""
    return {**{law: relative for law, relative in PAPER_STEPS.values()}, **BASELINES,
            **OTHER_LAWS}


@dataclass(frozen=True)
class ShippedFile:
    """One shipped file: ``name`` (its stem), ``relative`` path (``paper/step1_smc.yaml``),
    ``kind``, and from the file the ``controller`` type (sweeps: the base) and ``description``."""

    name: str
    relative: str
    path: Path
    kind: Kind
    controller: str
    description: str


def _kind_of(relative: Path) -> Kind:
    return "sweep" if relative.parts[0] == SWEEPS_FOLDER else "scenario"


def _first_comment(text: str) -> str:
    """The first sentence of a file's leading comment (sweep files have no description)."""
    for line in text.splitlines():
        if line.startswith("#"):
            return line.lstrip("# ").split(": ")[0].rstrip(".:")
    return ""


def shipped_files(kind: Kind | None = None) -> list[ShippedFile]:
    """Every shipped scenario (or sweep), sorted by path."""
    root = scenarios_dir()
    out = []
    order = {"paper": 0, "baselines": 1}  # the paper first, then the baselines, then the rest
    for path in sorted(root.rglob("*.yaml"),
                       key=lambda p: (order.get(p.relative_to(root).parts[0], 2), p)):
        rel = path.relative_to(root)
        k = _kind_of(rel)
        if kind is not None and k != kind:
            continue
        text = path.read_text(encoding="utf-8")
        raw = load_yaml(text) or {}
        if k == "sweep":
            grid = raw.get("grid", {})
            what = ", ".join(grid.get("controller.type", [])) or str(raw.get("base", ""))
        else:
            what = str((raw.get("controller") or {}).get("type", ""))
        out.append(ShippedFile(name=path.stem, relative=rel.as_posix(), path=path, kind=k,
                               controller=what,
                               description=str(raw.get("description") or _first_comment(text))))
    return out


def resolve(arg: str | Path, *, kind: Kind = "scenario") -> Path:
    """The file ``arg`` names: itself if it exists, else the shipped ``kind`` file it names.

    Raises ``UserError`` (``arg: no such file ...``) when neither exists.
    """
    given = Path(arg)
    if given.exists():
        return given
    text = given.as_posix().removeprefix("./").removeprefix("scenarios/")
    if kind == "sweep":
        text = text.removeprefix(f"{SWEEPS_FOLDER}/")
        text = f"{SWEEPS_FOLDER}/{text}"
    candidates = [text] if text.endswith((".yaml", ".yml")) else [f"{text}.yaml", text]
    root = scenarios_dir()
    for rel in candidates:
        path = root / rel
        if path.is_file():  # of the other kind, the file's reader says so
            return path
    if "/" not in given.as_posix():  # a bare name: look in every folder
        stem = given.name.removesuffix(".yaml").removesuffix(".yml")
        every = [f for f in shipped_files() if f.name == stem]
        hits = [f for f in every if f.kind == kind] or every
        if len(hits) == 1:
            return hits[0].path
        if len(hits) > 1:
            names = ", ".join(f.relative for f in hits)
            raise UserError(f"{arg}: ambiguous, several shipped {kind}s: {names}")
    raise UserError(f"{arg}: no such file, nor a shipped {kind} of that name "
                    "(afsmc scenarios lists them)")
