"""afsmc animate: the arm drawn from a log, with the expected frames and size."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from afsmc.cli import main
from afsmc.log.logged_run import run_and_log
from afsmc.view.animate import frame_times

from .helpers import shipped


@pytest.fixture(scope="module")
def grasp_log(tmp_path_factory):
    scn = shipped("payload_grasp.yaml", duration=0.6, **{
        "plant.events": [{"t": 0.3, "grasp": {"mass": 2.0, "offset": [0.1, 0.0]}}]})
    return run_and_log(scn, tmp_path_factory.mktemp("anim") / "grasp.mcap").path


def test_frame_times_cover_the_run_at_fps_and_speed():
    np.testing.assert_allclose(frame_times(1.0, fps=10, speed=1.0), np.arange(11) / 10)
    assert len(frame_times(10.0, fps=30, speed=2.0)) == 151  # 5 s of video at 30 fps


def test_a_gif_has_one_frame_per_fps_of_run_time_and_the_figure_size(grasp_log, tmp_path):
    out = tmp_path / "arm.gif"
    assert main(["animate", str(grasp_log), "--out", str(out), "--fps", "10",
                 "--speed", "0.5"]) == 0
    with Image.open(out) as gif:
        assert gif.size == (320, 320)  # 4 in at 80 dpi
        assert gif.n_frames == 13  # 0.6 s of run at 0.5x is 1.2 s of video, 10 fps
        assert gif.info["duration"] == 100
        gif.seek(0)
        first = np.asarray(gif.convert("RGB")).astype(int)
        gif.seek(12)
        last = np.asarray(gif.convert("RGB")).astype(int)
    assert np.abs(first - last).sum() > 0  # the arm moved


def test_an_mp4_where_imageio_ffmpeg_is_installed(grasp_log, tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    out = tmp_path / "arm.mp4"
    assert main(["animate", str(grasp_log), "--out", str(out), "--fps", "10"]) == 0
    assert out.stat().st_size > 1000


def test_another_suffix_is_one_line_and_exit_2(grasp_log, tmp_path, capsys):
    assert main(["animate", str(grasp_log), "--out", str(tmp_path / "arm.png")]) == 2
    assert ".gif or .mp4" in capsys.readouterr().err
