"""Small helpers shared by tests: shipped scenarios, shortened and overridden."""

from __future__ import annotations

from typing import Any

from afsmc.scenario.files import apply_overrides, read_yaml, scenario_from_dict
from afsmc.scenario.schema import Scenario
from afsmc.scenario.shipped import scenario_path


def shipped(relative: str, **overrides: Any) -> Scenario:
    """A shipped scenario with dotted-key overrides, e.g. shipped("paper/step1_smc.yaml",
    duration=2.0, **{"controller.K": [1, 1]})."""
    raw = read_yaml(scenario_path(relative))
    return scenario_from_dict(apply_overrides(raw, list(overrides.items())), source=relative)


ALL_CONTROLLER_SCENARIOS = {
    "smc19": "baselines/smc19.yaml",
    "smc36": "paper/step1_smc.yaml",
    "fsmc": "paper/step2_fsmc.yaml",
    "afsmc61": "paper/step3_1_afsmc61.yaml",
    "afsmc80": "paper/step3_2_afsmc80.yaml",
    "shahnazi": "paper/step3_3_shahnazi.yaml",
    "smc_boundary": "baselines/smc_boundary.yaml",
    "computed_torque": "baselines/computed_torque.yaml",
    "super_twisting": "baselines/super_twisting.yaml",
    "osc": "baselines/osc.yaml",
}


def arm_scenario(name: str, *, events: bool = True, **changes: Any):
    """A shipped arm scenario (``scenarios/arms/NAME.yaml``) with dotted keys changed;
    ``events=False`` drops its payload events."""
    from afsmc.scenario.schema import validate_scenario

    raw = read_yaml(scenario_path(f"arms/{name}.yaml"))
    if not events:
        raw["plant"].pop("events", None)
    for key, value in changes.items():
        target = raw
        *path, last = key.split(".")
        for part in path:
            target = target.setdefault(part, {})
        target[last] = value
    return validate_scenario(raw)


def doctored_log(path, out, edit) -> Any:
    """A copy of the log at ``path`` written to ``out`` after ``edit(result)`` changed its
    series in place (a tampering the validator must catch)."""
    import copy

    from afsmc import log as mcaplog

    data = mcaplog.read(path)
    doctored = copy.deepcopy(data)
    edit(doctored.result)
    return mcaplog.write(out, doctored.result, scenario_yaml=data.scenario_yaml,
                         model_xml=data.model_xml, metrics={})


def scale_torques(result) -> None:
    """The tampering of the negative controls: every logged torque 1 % larger."""
    result.series["tau"] *= 1.01
