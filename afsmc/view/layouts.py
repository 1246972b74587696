"""Foxglove layouts: one made for a log from its own channels and fields, and the generic one.

The classic layout format, which the Foxglove app imports and Lichtblick (the open Foxglove
Studio fork) uses: ``configById`` (panel id "<Type>!<name>" -> config) and ``layout``, a
react-mosaic tree whose nodes give their ``first`` child ``splitPercentage`` percent. Panel
titles are written under both keys the apps read (``foxglovePanelTitle``,
``lichtblickPanelTitle``), with the unit; the Foxglove Plot also shows ``yAxisLabel``. A plot of
more than ``FLOATING_LEGEND_MAX`` series (the adaptive state) has its legend beside it.
Each plot column is a right-nested chain of splits that gives every plot the same height.
"""

from __future__ import annotations

import copy
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from google.protobuf.descriptor_pb2 import FileDescriptorSet

from afsmc.errors import UserError
from afsmc.log import contract as S

__all__ = [
    "FLOATING_LEGEND_MAX",
    "Plot",
    "generic_layout",
    "layout_for_log",
    "legend_width",
    "make_layout",
    "message_paths",
    "spatial_view",
    "write_layout",
    "write_layout_for",
]

_ARM_3D: dict[str, Any] = {
    "foxglovePanelTitle": "arm (x-z plane)", "lichtblickPanelTitle": "arm (x-z plane)",
    "cameraState": {"distance": 4.0, "perspective": True, "phi": 80.0, "thetaOffset": 0.0,
                    "targetOffset": [0.8, 0.0, 0.3], "target": [0, 0, 0],
                    "targetOrientation": [0, 0, 0, 1], "fovy": 45, "near": 0.01, "far": 100},
    "followMode": "follow-none", "followTf": "world",
    # enablePreloading: the transforms of the whole log, what the viewer asks for ("Transform
    # topics detected, preloading recommended") so a seek draws the arm at once
    "scene": {"enableStats": False, "transforms": {"showLabel": True, "axisScale": 0.5,
                                                   "enablePreloading": True}},
    "transforms": {}, "topics": {S.SCENE: {"visible": True}},
    "layers": {"grid": {"visible": True, "frameLocked": True, "label": "Grid",
                        "instanceId": "grid", "layerId": "foxglove.Grid", "size": 4,
                        "divisions": 8, "lineWidth": 1, "color": "#248eff40",
                        "position": [0, 0, 0], "rotation": [90, 0, 0], "frameId": "world"}},
    "imageMode": {},
}
_EVENTS = {"foxglovePanelTitle": "events", "lichtblickPanelTitle": "events",
           "searchTerms": [], "minLogLevel": 1, "topicToRender": S.EVENTS}


#: a plot with more series than this has its legend beside it (``left``), not over it
FLOATING_LEGEND_MAX = 4


@dataclass(frozen=True)
class Plot:
    """A Plot panel: ``series`` are (message path, legend label) pairs, ``unit`` of the y axis
    ("" when the quantity has none the log knows)."""

    key: str
    title: str
    unit: str
    series: tuple[tuple[str, str], ...]


def legend_width(labels: list[str]) -> int:
    """Pixels of a legend beside a plot that shows ``labels`` whole: Lichtblick cut 8-character
    labels at 104 px; about 9 px a character and 80 for the swatch and the margins."""
    return min(280, 80 + 9 * max(map(len, labels), default=0))


def _plot_config(plot: Plot) -> dict[str, Any]:
    title = f"{plot.title} ({plot.unit})" if plot.unit else plot.title
    beside = len(plot.series) > FLOATING_LEGEND_MAX  # a floating one would cover the plot
    return {
        "foxglovePanelTitle": title, "lichtblickPanelTitle": title,
        "paths": [{"value": path, "enabled": True, "timestampMethod": "receiveTime",
                   "label": label} for path, label in plot.series],
        "yAxisLabel": plot.unit or plot.title, "xAxisLabel": "t (s)",
        "showXAxisLabels": True, "showYAxisLabels": True, "showLegend": True,
        "legendDisplay": "left" if beside else "floating", "showPlotValuesInLegend": False,
        "isSynced": True, "xAxisVal": "timestamp",
        "sidebarDimension": legend_width([label for _, label in plot.series]) if beside else 240,
    }


def _equal(ids: list[Any], direction: str) -> Any:
    """``ids`` side by side with equal shares: node i gives ``first`` 100 / (N - i) percent."""
    if len(ids) == 1:
        return ids[0]
    return {"direction": direction, "first": ids[0], "second": _equal(ids[1:], direction),
            "splitPercentage": 100.0 / len(ids)}


def spatial_view(path_points: Any) -> dict[str, Any]:
    """The 3D panel for a spatial arm: the camera on the midpoint between its base (the world
    origin) and the middle of its tool path (m, (N, 3)), far enough to see both; no frame
    labels (six or more bodies' names cover the arm)."""
    import numpy as np

    pts = np.asarray(path_points, dtype=float)
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    reach = max(float(np.linalg.norm(centre)), float(np.ptp(pts, axis=0).max()), 0.3)
    view = copy.deepcopy(_ARM_3D)
    view["foxglovePanelTitle"] = view["lichtblickPanelTitle"] = "arm (3-D)"
    view["cameraState"].update(distance=round(2.5 * reach, 3),
                               targetOffset=[round(float(v), 3) for v in 0.5 * centre])
    view["scene"]["transforms"]["showLabel"] = False
    return view


def make_layout(columns: list[list[Plot]], *, view: dict[str, Any] | None = None
                ) -> dict[str, Any]:
    """The 3D view (``view``: another arm's, ``spatial_view``) over the event log on the left,
    then one column of equal plots per entry of ``columns`` (empty columns are left out)."""
    config: dict[str, Any] = {"3D!arm": view or _ARM_3D, "RosOut!events": _EVENTS}
    stacks = []
    for plots in (c for c in columns if c):
        ids = [f"Plot!{p.key}" for p in plots]
        config.update({pid: _plot_config(p) for pid, p in zip(ids, plots, strict=True)})
        stacks.append(ids)
    right = _equal([_equal(ids, "column") for ids in stacks], "row")
    left = {"direction": "column", "first": "3D!arm", "second": "RosOut!events",
            "splitPercentage": 75}
    return {"configById": config, "globalVariables": {}, "userNodes": {},
            "linkedGlobalVariables": [],
            "playbackConfig": {"speed": 1.0, "messageOrder": "receiveTime"},
            "layout": {"direction": "row", "first": left, "second": right,
                       "splitPercentage": 100.0 / (1 + len(stacks))}}


def _pair(path: str, name: str, axes: int = 2) -> tuple[tuple[str, str], ...]:
    """One series per task axis (x, y; x, y, z for a spatial arm)."""
    return tuple((f"{path}[{i}]", f"{name}_{'xyz'[i]}") for i in range(axes))


def _joint_pair(path: str, name: str, joints: int = 2) -> tuple[tuple[str, str], ...]:
    return tuple((f"{path}[{i}]", f"{name}_{i + 1}") for i in range(joints))


def _turns(path: str, name: str, turns: tuple[str, ...]) -> tuple[tuple[str, str], ...]:
    """One series per orientation axis of a pose (rx, ry, rz) or a pointed axis (ru, rv),
    after the tool point's three."""
    return tuple((f"{path}[{3 + i}]", f"{name}_{axis}") for i, axis in enumerate(turns))


def _common(axes: int = 2, joints: int = 2, turns: tuple[str, ...] = ()) -> list[Plot]:
    """The plots every afsmc log has (no series twice: torque is /control.tau only); ``axes``
    and ``joints`` of an arm from an MJCF; ``turns``: the orientation axes of a pose or
    pointing task (their error and sliding variable, rad and rad/s)."""
    plots = [
        Plot("error", "tracking error e", "m", _pair("/task.e", "e", axes)),
        Plot("sliding", "sliding variable s", "m/s", _pair("/task.s", "s", axes)),
        *([Plot("orientation_error", "orientation error e_o", "rad",
                _turns("/task.e", "e", turns)),
           Plot("orientation_sliding", "sliding variable s of the turn", "rad/s",
                _turns("/task.s", "s", turns))] if turns else []),
        Plot("torque", "joint torque tau", "N m", _joint_pair("/control.tau", "tau", joints)),
        Plot("disturbance", "disturbance at the tool point F_ext", "N",
             _pair("/disturbance.F_ext", "F", axes)),
    ]
    if (axes, joints) != (2, 2):
        plots.append(Plot("joints", "joint angles q", "rad", tuple(
            (f"/joint_states.joints[{i}].position", f"q_{i + 1}") for i in range(joints))))
    return plots


def generic_layout() -> dict[str, Any]:
    """The layout for any afsmc log: the plots every law's log has (the shipped one)."""
    return make_layout([_common()])


def law_plots(term_names: tuple[str, ...], labels: tuple[str, ...], axes: int = 2,
              joints: int = 2) -> list[Plot]:
    """One plot per named term of the law, and one of its adaptive state (an arm's posture
    term ``nullspace`` is a joint torque)."""
    units = {f.name: f.unit for f in S.control_fields(term_names)}
    plots = [Plot(f"term_{name}", f"law term {name}", "N m" if name == "nullspace" else
                  units[name], _joint_pair(f"/control.{name}", name, joints)
                  if name == "nullspace" else _pair(f"/control.{name}", name, axes))
             for name in term_names]
    if labels:
        plots.append(Plot("adaptation", "adaptive state", "", tuple(
            (f"/adaptation.state.{label}", label) for label in labels)))
    return plots


def _fields_in_file(schema_data: bytes, message: str) -> tuple[list[str], list[str]]:
    """(fields of ``message``, fields of its nested State) in a FileDescriptorSet."""
    for file in FileDescriptorSet.FromString(schema_data).file:
        for msg in file.message_type:
            if f"{file.package}.{msg.name}" == message:
                nested = [f.name for m in msg.nested_type if m.name == "State" for f in m.field]
                return [f.name for f in msg.field], nested
    return [], []


def layout_for_log(path: Path | str) -> dict[str, Any]:
    """A layout for the log at ``path``, from the fields its /control and /adaptation schemas
    declare: the common plots, the law's terms and its adaptive state."""
    from mcap.reader import make_reader

    p = Path(path)
    if not p.is_file():
        raise UserError(f"{p}: no such log file")
    try:
        with p.open("rb") as f:
            summary = make_reader(f).get_summary()
    except Exception as exc:  # untrusted input
        raise UserError(f"{p}: not a readable MCAP log ({type(exc).__name__}: {exc})") from None
    if summary is None:
        raise UserError(f"{p}: not a complete MCAP log (no summary: truncated?)")
    schemas = {ch.topic: summary.schemas.get(ch.schema_id) for ch in summary.channels.values()}
    if schemas.get(S.TASK) is None:
        raise UserError(f"{p}: missing topic {S.TASK} (not an afsmc log?)")
    terms: tuple[str, ...] = ()
    labels: tuple[str, ...] = ()
    if (control := schemas.get(S.CONTROL)) is not None:
        fields, _ = _fields_in_file(control.data, S.SCHEMA_NAMES[S.CONTROL])
        own = {f.name for f in S.control_fields(())}
        terms = tuple(name for name in fields if name not in own)
    if (adaptation := schemas.get(S.ADAPTATION)) is not None:
        labels = tuple(_fields_in_file(adaptation.data, S.SCHEMA_NAMES[S.ADAPTATION])[1])
    axes, joints, turns = _arm_shape(p)
    view = None
    if axes == 3:  # a spatial arm: the camera on its workspace, not on the paper's x-z plane
        from afsmc.log import read

        view = spatial_view(read(p).result.x_des[:, :3])  # a pose's: its point
    return make_layout([_common(axes, joints, turns), law_plots(terms, labels, axes, joints)],
                       view=view)


def _arm_shape(path: Path) -> tuple[int, int, tuple[str, ...]]:
    """(the tool point's task axes, joints, the orientation axes' names) of an arm from an
    MJCF, from the log's run metadata; (2, 2, ()) for the paper's arm."""
    import json

    from afsmc.log import read_summary
    from afsmc.metrics import axis_names

    run = read_summary(path)[1].get(S.METADATA_RUN, {})
    if "joints" not in run:
        return 2, 2, ()
    m = {"pose": 6, "pointing": 5}.get(run.get("task", "position"), 0)
    return (len(json.loads(run["task_axes"])), len(json.loads(run["joints"])),
            axis_names(m)[3:] if m else ())


def message_paths(layout: dict[str, Any]) -> list[str]:
    """Every message path the layout's plots draw."""
    return [p["value"] for cfg in layout["configById"].values() for p in cfg.get("paths", [])]


def write_layout(layout: dict[str, Any], out: Path | str) -> Path:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(layout, indent=2) + "\n")
    return out


def write_layout_for(log: Path | str | None, out: Path | str | None) -> Path:
    """``afsmc layout``: the layout for ``log`` (None: the generic one) written to ``out``
    (default: beside the log as LOG.layout.json, else layout.json)."""
    if log is not None:
        return write_layout(layout_for_log(log), out or Path(log).with_suffix(".layout.json"))
    return write_layout(generic_layout(), out or "layout.json")
