"""One figure of a run of any arm, from its log: what a control researcher looks at first.

    python -m afsmc.view.run_figure logs/puma_circle.mcap docs/arm_puma.png

Left, in 3-D (a planar arm in its plane): the arm (the origins of its driven bodies from the
base to the tool, from MuJoCo on the log's own model.xml) at a few instants, the desired tool
path and the measured one. Right, against time: the tracking error |e| on a log scale (the
whole run: transient, convergence, grasps and releases), its components over the metrics'
window (the second half of the run, where ``afsmc run`` reports max |e|), and the applied
joint torques. Grasps and releases are marked on every time axis. A pose or pointing task
adds the tool frame drawn along the path (x red, y green, z blue; the target's z dashed) and
the orientation error's components against time.
"""

from __future__ import annotations

import io
import sys
import textwrap
from pathlib import Path

import numpy as np
import yaml
from PIL import Image

from afsmc import metrics
from afsmc.arm.chain import SHIPPED_ARMS
from afsmc.errors import UserError

__all__ = ["chain_points", "main", "run_figure"]

POSES = 4  # arm poses drawn, evenly over the run (t = 0, T/4, T/2, 3T/4)
FRAMES_ALONG = 7  # a pose's or pointing task's tool frames drawn along the path
MAX_POINTS = 1500  # samples per drawn curve (the log holds every control step)


def _tool_name(raw: dict) -> str:
    arm = (raw.get("plant") or {}).get("arm")
    if isinstance(arm, dict):
        return str(arm.get("tool", "tool"))
    return SHIPPED_ARMS.get(str(arm), ("", "tool"))[1]


def chain_points(model_xml: str, joints: tuple[str, ...], tool: str,
                 q: np.ndarray) -> np.ndarray:
    """World positions (m) of the driven joints' bodies, base first, then the tool (a site or
    a body), for each row of ``q``: shape (rows, bodies + 1, 3)."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(model_xml)
    data = mujoco.MjData(model)
    ids = [model.joint(j).id for j in joints]
    qpos = np.array([model.jnt_qposadr[j] for j in ids])
    bodies = sorted({int(model.jnt_bodyid[j]) for j in ids})
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, tool)
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, tool)
    out = []
    for row in np.atleast_2d(q):
        data.qpos[qpos] = row
        mujoco.mj_kinematics(model, data)
        end = data.site_xpos[site] if site >= 0 else data.xpos[body if body >= 0 else bodies[-1]]
        out.append(np.array([data.xpos[0], *(data.xpos[b] for b in bodies), end]))  # copies
    return np.array(out, dtype=float)


def _events(ax, events) -> None:
    for ev in events:
        if ev.kind in ("grasp", "release"):
            ax.axvline(ev.t, color="purple" if ev.kind == "grasp" else "0.5", lw=0.8, ls=":")


def _frames_along(ax3, r, count: int) -> None:
    """The measured tool frame (x red, y green, z blue) at ``count`` times along the path,
    and the target's z axis (dashed) beside it."""
    from afsmc.arm.orientation import matrix_of_quat

    span = np.ptp(r.x_des[:, :3], axis=0).max()
    size = 0.3 * float(span) if span > 0 else 0.05
    for k in np.linspace(0, r.steps - 1, count).round().astype(int):
        R, R_d = (matrix_of_quat(r.series[key][k]) for key in ("orientation", "orientation_des"))
        for i, colour in enumerate(("tab:red", "tab:green", "tab:blue")):
            ax3.quiver(*r.x[k, :3], *(size * R[:, i]), color=colour, lw=1.2,
                       arrow_length_ratio=0.2)
        ax3.quiver(*r.x_des[k, :3], *(size * R_d[:, 2]), color="k", lw=0.8, linestyle="--",
                   arrow_length_ratio=0.2)


def run_figure(log: Path | str, out: Path | str, *, dpi: int = 85) -> Path:
    """Draw the log at ``log`` into the PNG ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    from afsmc import log as mcaplog

    data = mcaplog.read(log)
    r = data.result
    if not data.model_xml or "joints" not in r.info:
        raise UserError(f"{log}: the log has no attached model (model.xml) or no joint names")
    raw = yaml.safe_load(data.scenario_yaml or "{}") or {}
    every = max(1, r.steps // MAX_POINTS)
    axes_of_task = [int(a) for a in r.info.get("task_axes", range(r.x.shape[1]))]
    names = ["xyz"[a] for a in axes_of_task]
    p = len(axes_of_task)  # the tool point's axes; a pose's or pointed axis's turns after
    turns = metrics.axis_names(r.x.shape[1])[p:] if r.x.shape[1] > p else ()

    def world(v: np.ndarray) -> np.ndarray:  # task-space points (k, m) in the world (k, 3)
        out = np.zeros((len(v), 3))
        out[:, axes_of_task] = v
        return out

    t, e_all = r.t[::every], r.e[::every]
    e = e_all[:, :p]
    x, xdes = world(r.x[::every, :p]), world(r.x_des[::every, :p])
    joints: tuple[str, ...] = tuple(r.info["joints"])  # type: ignore[arg-type]
    rows = (np.arange(POSES) * (r.steps - 1) / POSES).round().astype(int)
    poses = chain_points(data.model_xml, joints, _tool_name(raw), r.q[rows])

    panels = 4 if turns else 3
    fig = plt.figure(figsize=(11, 5.6 + 1.6 * (panels - 3)), dpi=dpi)
    grid = fig.add_gridspec(panels, 2, width_ratios=(1.0, 1.0), hspace=0.6, wspace=0.3)
    ax3 = fig.add_subplot(grid[:, 0], projection="3d")
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.8, POSES))
    for k, pose, colour in zip(rows, poses, colours, strict=True):
        ax3.plot(*pose.T, "-o", color=colour, lw=2.5, ms=3.5, label=f"arm at t = {r.t[k]:g} s")
    ax3.plot(*xdes.T, "--", color="orange", lw=1.5, label="desired tool path")
    ax3.plot(*x.T, "-", color="tab:red", lw=0.8, label="measured tool path")
    if "orientation" in r.series:  # the tool frame along the path, its target's z dashed
        _frames_along(ax3, r, FRAMES_ALONG)
    span = np.vstack([poses.reshape(-1, 3), x])
    lo, hi = span.min(axis=0), span.max(axis=0)
    ax3.set_box_aspect(np.maximum(hi - lo, 0.3 * float(np.max(hi - lo))))
    for setter, name in ((ax3.set_xlabel, "x"), (ax3.set_ylabel, "y"), (ax3.set_zlabel, "z")):
        setter(f"{name} (m)", fontsize=8, labelpad=1)
    ax3.tick_params(labelsize=7, pad=0)
    for axis in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis.set_major_locator(MaxNLocator(4))
    ax3.view_init(elev=22, azim=-58)
    ax3.legend(fontsize=7, loc="upper left")

    half = 0.5 * float(r.t[-1])
    norm = np.linalg.norm(e, axis=1) * 1e3
    late = t >= half
    axes = [fig.add_subplot(grid[k, 1]) for k in range(panels)]
    axes[0].semilogy(t, np.maximum(norm, 1e-6), color="k", lw=0.9)
    axes[0].axvspan(half, float(r.t[-1]), color="0.92", zorder=0)
    axes[0].set_ylabel("|e| (mm)")
    axes[0].set_title(f"tracking error; shaded: the metrics' window, max |e| = "
                      f"{norm[late].max():.3g} mm", fontsize=9)
    for j, name in enumerate(names):
        axes[1].plot(t[late], e[late, j] * 1e3, lw=0.9, label=f"e_{name}")
    axes[1].set_ylabel("e (mm)")
    axes[1].set_title(f"error components, t >= {half:g} s", fontsize=9)
    axes[1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.05))
    if turns:
        turn = e_all[:, p:]
        for j, name in enumerate(turns):
            axes[2].plot(t, turn[:, j], lw=0.9, label=f"e_{name}")
        axes[2].set_ylabel("e_o (rad)")
        axes[2].set_title(f"orientation error; max |e_o| = "
                          f"{np.linalg.norm(turn[late], axis=1).max():.3g} rad, "
                          f"t >= {half:g} s", fontsize=9)
        axes[2].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.05))
    tau = r.tau[::every]
    for j, name in enumerate(joints):
        axes[-1].plot(t, tau[:, j], lw=0.8, label=str(name))
    axes[-1].set_ylabel("tau (N m)")
    axes[-1].set_title("applied joint torques", fontsize=9)
    axes[-1].legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.1))
    for a in axes:
        _events(a, r.events)
        a.grid(alpha=0.3)
        a.tick_params(labelsize=7)
        a.set_xlim(float(r.t[0]), float(r.t[-1]))
    axes[-1].set_xlabel("t (s)")
    marks = [f"{ev.kind} at {ev.t:g} s" for ev in r.events if ev.kind in ("grasp", "release")]
    head = f"{r.name} ({r.controller})" + (f"; dotted: {', '.join(marks)}" if marks else "")
    about = textwrap.fill(str(raw.get("description") or ""), 125)
    fig.suptitle(f"{head}\n{about}" if about else head, fontsize=9, y=1.0)
    fig.subplots_adjust(top=0.84)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    buffer = io.BytesIO()
    fig.savefig(buffer, dpi=dpi, bbox_inches="tight")
    plt.close(fig)
    # a palette of 128 colours keeps every line's colour and makes the file a third the size
    Image.open(buffer).convert("RGB").quantize(
        colors=128, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE).save(
        out, format="PNG", optimize=True)
    return out


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 2:
        print("usage: python -m afsmc.view.run_figure LOG.mcap OUT.png", file=sys.stderr)
        return 2
    try:
        print(run_figure(args[0], args[1]))
    except UserError as exc:
        print(exc, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
