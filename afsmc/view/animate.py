"""The planar arm drawn from a log, as a GIF (Pillow) or an MP4 (imageio-ffmpeg, optional).

Each frame shows the links, the elbow and the measured point, the desired path, a fading trail
of the measured point (the last 2 s), the time, the current tracking error and the payload
held. Frames are drawn on matplotlib's Agg canvas; a GIF quantizes every frame to one shared
palette (taken from a frame that shows every element), which keeps it small.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from afsmc.arm.kinematics import link_points
from afsmc.arm.params import ArmParams, Payload
from afsmc.errors import UserError
from afsmc.sim.events import changes_from_records, payload_per_row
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
    result = mcaplog.read(log).result
    if result.steps < 2 or "arm" not in result.info:
        raise UserError(f"{log}: no run to draw (fewer than 2 steps or no scenario attached)")
    arm = ArmParams(**{k: float(v) for k, v in result.info["arm"].items()})  # type: ignore[attr-defined]
    p0 = result.info.get("payload0")
    payload0 = None if not p0 else Payload(float(p0["mass"]), tuple(p0["offset"]))  # type: ignore[index]
    frames = _render(result, arm, payload0, fps=fps, speed=speed, size_in=size_in, dpi=dpi)
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix.lower() == ".gif":
        _save_gif(frames, out, fps)
    else:
        _save_mp4(frames, out, fps)
    return Animation(out, len(frames), (frames[0].shape[1], frames[0].shape[0]))


def _render(result: RunResult, arm: ArmParams, payload0: Payload | None, *, fps: float,
            speed: float, size_in: float, dpi: int) -> list[np.ndarray]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.collections import LineCollection

    times = frame_times(float(result.t[-1]), fps=fps, speed=speed)
    rows = np.minimum(np.searchsorted(result.t, times - 1e-9), result.steps - 1)
    elbow, tip = link_points(result.q[rows], arm)
    held = payload_per_row(result.t[rows], payload0, changes_from_records(result.events))
    x, x_des, e = result.x, result.x_des, result.e
    xlim, ylim = _limits([x_des, elbow, tip, x])
    trail_rows = max(2, round(_TRAIL_S / result.dt))
    trail_stride = max(1, trail_rows // 120)

    fig, ax = plt.subplots(figsize=(size_in, size_in), dpi=dpi)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)", fontsize=7)
    ax.set_ylabel("y (m)", fontsize=7)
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
        links.set_data([0, elbow[i, 0], tip[i, 0]], [0, elbow[i, 1], tip[i, 1]])
        joints.set_data([0, elbow[i, 0]], [0, elbow[i, 1]])
        point.set_data([x[k, 0]], [x[k, 1]])
        payload.set_data(([x[k, 0]], [x[k, 1]]) if held[i] is not None else ([], []))
        seg = x[max(0, k - trail_rows): k + 1: trail_stride]
        if len(seg) > 1:
            trail.set_segments(list(np.stack([seg[:-1], seg[1:]], axis=1)))
            alpha = np.linspace(0.05, 1.0, len(seg) - 1)
            trail.set_color([(0.85, 0.1, 0.1, a) for a in alpha])
        else:
            trail.set_segments([])
        text.set_text(f"t = {result.t[k]:5.2f} s\n|e| = {np.hypot(*e[k]) * 1e3:7.3f} mm\n"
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
