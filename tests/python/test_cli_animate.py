"""`rapidadapt animate`: a GIF or MP4 of the world and Bel(B), the same for a seed; mp4 without
imageio is a clear error."""
import sys

import numpy as np
import pytest
from PIL import Image

from rapidadapt.cli import main
from rapidadapt.commands import animate_command


def test_gif_frames_and_determinism(tmp_path, capsys):
    args = ["animate", "policy_static", "--duration", "2", "--fps", "5", "--seed", "2"]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--out", str(tmp_path / "b")]) == 0
    assert "10 frames" in capsys.readouterr().out
    gif = tmp_path / "a" / "policy_static.gif"
    assert gif.stat().st_size > 0
    assert gif.read_bytes() == (tmp_path / "b" / "policy_static.gif").read_bytes()
    with Image.open(gif) as im:
        assert im.n_frames == 10  # 2 s at 5 frames a second
        assert im.info["duration"] == 200  # plays in real time
        width, height = im.size
    assert height > width  # the world above the Bel(B) bars


def test_the_bars_show_belief():
    strip = animate_command.panel(300, np.array([1.0, 0.0, 0.5]), 1.5, 0, 0, "x")
    assert strip.dtype == np.uint8 and strip.shape[1] == 300
    blue, orange, green = (np.all(strip == c, axis=2).sum() for c in animate_command.COLORS[:3])
    assert blue > 0 and orange == 0 and 0.4 * blue < green < 0.6 * blue


def test_mp4_is_written(tmp_path, capsys):
    assert main(["animate", "policy_static", "--duration", "2", "--fps", "5", "--format", "mp4",
                 "--out", str(tmp_path / "m")]) == 0
    data = (tmp_path / "m" / "policy_static.mp4").read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 2000  # an MP4 container with frames in it
    import imageio.v2 as imageio

    with imageio.get_reader(tmp_path / "m" / "policy_static.mp4") as reader:
        assert sum(1 for _ in reader) == 10


def test_mp4_without_imageio_is_a_clear_error(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # import now fails as if not installed
    assert main(["animate", "policy_static", "--format", "mp4", "--out", str(tmp_path / "m")]) == 2
    err = capsys.readouterr().err
    assert "pip install imageio imageio-ffmpeg" in err and "gif" in err
    assert not (tmp_path / "m").exists()


def test_bad_input(tmp_path, capsys):
    assert main(["animate", "nope", "--out", str(tmp_path / "x")]) == 2
    assert "preference_corridor" in capsys.readouterr().err
    assert main(["animate", "policy_static", "--fps", "50", "--out", str(tmp_path / "x")]) == 2
    assert "control rate" in capsys.readouterr().err
    a_file = tmp_path / "f"
    a_file.write_text("")
    assert main(["animate", "policy_static", "--duration", "1", "--out", str(a_file)]) == 2
    assert "is a file" in capsys.readouterr().err
    for bad in (["--fps", "0"], ["--duration", "-2"], ["--format", "avi"], ["--seed", "x"]):
        with pytest.raises(SystemExit) as e:
            main(["animate", "policy_static", "--out", str(tmp_path / "x"), *bad])
        assert e.value.code == 2
    with pytest.raises(SystemExit) as e:
        main(["animate", "--help"])
    assert e.value.code == 0
