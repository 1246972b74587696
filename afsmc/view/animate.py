"""The arm drawn from a log, as a GIF (Pillow) or an MP4 (imageio-ffmpeg, optional).

The paper's arm from its parameters; any other arm from the log's own model.xml (MuJoCo's
body origins from the base to the tool), in its plane, or from the side (world x-z) for a
spatial arm.

Each frame shows the links, the elbow and the measured point, the desired path, a fading trail
of the measured point (the last 2 s), the time, the current tracking error and the payload
held. Frames are drawn on matplotlib's Agg canvas; a GIF quantizes every frame to one shared
palette (taken from a frame that shows every element), which keeps it small.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from afsmc.arm.params import Payload
from afsmc.errors import UserError
from afsmc.sim.result import RunResult

__all__ = ["Animation", "animate_log", "frame_times"]

_TRAIL_S = 2.0


@dataclass(frozen=True)
class Animation:
    path: Path
    frames: int
    size: tuple[int, int]  # pixels (width, height)


def frame_times(duration: float, *, fps: float, speed: float) -> np.ndarray:
    """Simulation times (s) of the frames: ``speed`` s of run per s of video, from 0 to
    ``duration`` inclusive (where it falls on a frame)."""
    step = speed / fps
    return np.arange(int(np.floor(duration / step + 1e-9)) + 1) * step


def _limits(points: list[np.ndarray]) -> tuple[tuple[float, float], tuple[float, float]]:
    allp = np.vstack([*points, np.zeros((1, 2))])
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = 0.08 * float(max(hi - lo))
    centre, half = 0.5 * (lo + hi), 0.5 * float(max(hi - lo)) + pad
    return (centre[0] - half, centre[0] + half), (centre[1] - half, centre[1] + half)


def _payload_text(p: Payload | None) -> str:
    return "no payload" if p is None else f"holding {p.mass:g} kg"


def animate_log(log: Path | str, out: Path | str | None = None, *, fps: float = 30.0,
                speed: float = 1.0, size_in: float = 4.0, dpi: int = 80) -> Animation:
    """Draw the log at ``log`` into ``out`` (.gif or .mp4; default LOG.gif)."""
    from afsmc import log as mcaplog

    out = Path(out) if out is not None else Path(log).with_suffix(".gif")
    if out.suffix.lower() not in (".gif", ".mp4"):
        raise UserError(f"--out {out}: must end in .gif or .mp4")
    if not fps > 0 or not speed > 0:
        raise UserError("--fps and --speed: must be > 0")
    data = mcaplog.read(log)
    result = data.result
    raw = yaml.safe_load(data.scenario_yaml or "{}") or {}
    if result.steps < 2:
        raise UserError(f"{log}: no run to draw (fewer than 2 steps)")
    if not data.model_xml:
        raise UserError(f"{log}: no model.xml attached to draw the arm by (a log written before "
                        "every arm was drawn from its model: run the scenario again)")
    frames = _render(result, *_any_arm(result, data.model_xml, raw), fps=fps, speed=speed,
                     size_in=size_in, dpi=dpi)
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix.lower() == ".gif":
        _save_gif(frames, out, fps)
    else:
        _save_mp4(frames, out, fps)
    return Animation(out, len(frames), (frames[0].shape[1], frames[0].shape[0]))


def _any_arm(result: RunResult, model_xml: str, raw: dict):
    """(links, held_at) of an arm: the origins of the bodies from the base to the tool, then
    the grasp frame (the paper arm's link-2 tip, another arm's tool), from MuJoCo on the log's
    model, in the task plane of a planar arm and in the world x-z plane (a side view) of a
    spatial one."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(model_xml)
    joints: tuple[str, ...] = tuple(result.info.get("joints") or ())  # type: ignore[arg-type]
    axes = [0, 2] if result.x.shape[1] == 3 else None
    data = mujoco.MjData(model)
    qpos = np.array([model.jnt_qposadr[model.joint(j).id] for j in joints])
    bodies = sorted({int(model.jnt_bodyid[model.joint(j).id]) for j in joints})
    arm = raw.get("plant", {}).get("arm")
    tool = result.info.get("grasp_frame") or (arm.get("tool", "tool") if isinstance(arm, dict)
                                              else "tool")
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, str(tool))
    if axes is None:  # planar: the two world axes the tool moves in
        data.qpos[qpos] = result.q[0]
        mujoco.mj_kinematics(model, data)
        spread = np.ptp(np.array([data.xpos[b] for b in bodies] + [data.xpos[0]]), axis=0)
        axes = sorted(np.argsort(spread)[1:].tolist()) if len(bodies) > 1 else [0, 2]

    def links(q: np.ndarray) -> np.ndarray:
        out = []
        for row in q:
            data.qpos[qpos] = row
            mujoco.mj_kinematics(model, data)
            tip = data.site_xpos[site] if site >= 0 else data.xpos[bodies[-1]]
            out.append([data.xpos[b][axes] for b in bodies] + [tip[axes]])
        return np.array(out)

    p0 = raw.get("plant", {}).get("payload")
    marks = [(ev.t, ev.kind == "grasp", float((ev.data or {}).get("mass", 0.0)))  # type: ignore[arg-type]
             for ev in result.events if ev.kind in ("grasp", "release")]

    def held_at(ts: np.ndarray) -> list[Payload | None]:
        out: list[Payload | None] = []
        for t in ts:  # the payload text shows its mass; the offset is in the tool frame
            now = None if not p0 else Payload(float(p0["mass"]), (0.0, 0.0))
            for t_ev, grasp, mass in marks:
                if t_ev <= t + 1e-12:
                    now = Payload(mass, (0.0, 0.0)) if grasp else None
            out.append(now)
        return out

    return links, held_at


def _render(result: RunResult, links_of, held_at, *, fps: float,
            speed: float, size_in: float, dpi: int) -> list[np.ndarray]:
    """``links_of(q rows)``: (frames, points, 2) polylines; ``held_at(times)``: the payload
    held (or None) at each frame."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    times = frame_times(float(result.t[-1]), fps=fps, speed=speed)
    rows = np.minimum(np.searchsorted(result.t, times - 1e-9), result.steps - 1)
    chain = links_of(result.q[rows])  # (frames, points, 2)
    held = held_at(result.t[rows])
    x, x_des, e = result.x, result.x_des, result.e
    if x.shape[1] == 3:  # a spatial arm, seen from the side (world x-z)
        x, x_des, e = x[:, ::2], x_des[:, ::2], result.e
    xlim, ylim = _limits([x_des, x, *np.moveaxis(chain, 1, 0)])
    trail_rows = max(2, round(_TRAIL_S / result.dt))
    trail_stride = max(1, trail_rows // 120)

    fig, ax = plt.subplots(figsize=(size_in, size_in), dpi=dpi)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)", fontsize=7)
    ax.set_ylabel("z (m)" if result.x.shape[1] == 3 else "y (m)", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.plot(x_des[:, 0], x_des[:, 1], "--", color="orange", lw=1, label="desired path")
    trail = LineCollection([], linewidths=1.5)
    ax.add_collection(trail)
    (links,) = ax.plot([], [], "-", lw=3, color="tab:blue", solid_capstyle="round")
    (joints,) = ax.plot([], [], "o", ms=5, color="0.15")
    (point,) = ax.plot([], [], "o", ms=6, color="tab:red")
    (payload,) = ax.plot([], [], "o", ms=10, color="purple", alpha=0.7)
    text = ax.text(0.03, 0.97, "", transform=ax.transAxes, fontsize=7, va="top",
                   family="monospace")
    ax.set_title(f"{result.name} ({result.controller})", fontsize=8)
    fig.tight_layout()

    def draw(i: int) -> np.ndarray:
        k = int(rows[i])
        links.set_data(chain[i, :, 0], chain[i, :, 1])
        joints.set_data(chain[i, :-1, 0], chain[i, :-1, 1])
        point.set_data([x[k, 0]], [x[k, 1]])
        payload.set_data(([x[k, 0]], [x[k, 1]]) if held[i] is not None else ([], []))
        seg = x[max(0, k - trail_rows): k + 1: trail_stride]
        if len(seg) > 1:
            trail.set_segments(list(np.stack([seg[:-1], seg[1:]], axis=1)))
            alpha = np.linspace(0.05, 1.0, len(seg) - 1)
            trail.set_color([(0.85, 0.1, 0.1, a) for a in alpha])
        else:
            trail.set_segments([])
        text.set_text(f"t = {result.t[k]:5.2f} s\n|e| = {np.linalg.norm(e[k]) * 1e3:7.3f} mm\n"
                      f"{_payload_text(held[i])}")
        fig.canvas.draw()
        return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()  # type: ignore[attr-defined]

    try:
        return [draw(i) for i in range(len(times))]
    finally:
        plt.close(fig)


def _save_gif(frames: list[np.ndarray], out: Path, fps: float) -> None:
    from PIL import Image

    # one palette for every frame, from a late frame (the trail and every element drawn)
    palette = Image.fromarray(frames[(3 * len(frames)) // 4]).quantize(
        colors=32, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE)
              for f in frames]
    images[0].save(out, save_all=True, append_images=images[1:], duration=round(1000 / fps),
                   loop=0, optimize=False, disposal=1)


def _save_mp4(frames: list[np.ndarray], out: Path, fps: float) -> None:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise UserError(f"--out {out}: MP4 needs imageio-ffmpeg "
                        "(pip install 'afsmc[video]'), or write a .gif") from None
    h, w = frames[0].shape[:2]
    writer = imageio_ffmpeg.write_frames(str(out), (w, h), fps=fps, codec="libx264",
                                         pix_fmt_out="yuv420p", macro_block_size=2,
                                         output_params=["-crf", "28"])
    writer.send(None)
    for f in frames:
        writer.send(np.ascontiguousarray(f))
    writer.close()
