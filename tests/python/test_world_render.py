"""Pictures: render() and the animated GIF of a run."""
import numpy as np
import pytest

import rapidadapt as ra
from rapidadapt.video import record, save_run, write_video


def test_render_is_an_rgb_array():
    w = ra.World("static_obstacle")
    img = w.render()
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[2] == 3
    assert img.shape[:2] == (8 * 60 + 16, 8 * 60 + 16)
    assert (img == [40, 80, 200]).all(axis=2).sum() > 100      # the robot
    assert (img == [110, 110, 110]).all(axis=2).sum() > 3000   # the 1 m x 1 m obstacle
    small = w.render(scale=10, margin=0, rays=False, trail=False)
    assert small.shape == (80, 80, 3)


def test_render_draws_rays_near_in_red():
    w = ra.World("static_obstacle")
    w.place(4.0, 7.3, np.pi / 2)
    img = w.render()
    assert (img == [220, 40, 40]).all(axis=2).sum() > 0


def test_gif_of_a_run(tmp_path):
    pytest.importorskip("PIL")
    from PIL import Image

    w = ra.World("dynamic_obstacles")
    frames = record(w, ra.PolicyTeacher([(0, "avoid")]), seconds=3.0, fps=5, scale=20)
    assert len(frames) == 16
    path = write_video(frames, tmp_path / "run.gif", fps=5)
    with Image.open(path) as g:
        assert g.n_frames == 16
    path = save_run(ra.World("t_junction"), lambda t, world: 0, 1.0, tmp_path / "b.gif", scale=10)
    assert path.stat().st_size > 0
    with pytest.raises(ValueError, match="allowed .gif, .mp4"):
        write_video(frames, tmp_path / "run.avi")
    with pytest.raises(ValueError, match="no frames"):
        write_video([], tmp_path / "x.gif")
