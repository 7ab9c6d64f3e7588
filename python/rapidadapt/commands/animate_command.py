"""`rapidadapt animate SCENARIO|FILE`: an animation of a run, DIR/<scenario>.gif (or .mp4).

Each frame is the world as it renders (walls, robot, its range rays and trail) above a bar chart of
Bel(B) for forward/left/right, with the simulated time, what the user demonstrated and what the
robot did. The run is the same as `rapidadapt run` with the same seed and duration (the scenario's
control loop, tick by tick); frames are taken every rate/fps ticks, and the file plays in real time."""
from __future__ import annotations

import argparse
import json
import re
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..experiments import runs
from .common import add_common, output_folder, positive_float
from .run_command import Progress, add_scenario_argument, resolve_spec, scenario_seed_help

COLORS = ((31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189))  # matplotlib's tab10
PANEL_BG = (255, 255, 255)
SCALE = 50.0  # pixels per metre of the world image


def _check_mp4() -> None:
    try:
        import imageio.v2  # noqa: F401
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        raise ValueError("--format mp4 needs imageio and imageio-ffmpeg, which are not installed: "
                         "pip install imageio imageio-ffmpeg, or use --format gif") from None


_FONT: Any = None


def _font() -> Any:
    """DejaVu Sans (the system's, else matplotlib's copy), else Pillow's default font."""
    global _FONT
    if _FONT is None:
        from PIL import ImageFont

        candidates = ["DejaVuSans.ttf"]
        try:
            import matplotlib

            candidates.append(str(Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"))
        except ImportError:  # pragma: no cover - matplotlib is the 'plots' extra
            pass
        for candidate in candidates:
            try:
                _FONT = ImageFont.truetype(candidate, 11)
                break
            except OSError:
                continue
        else:  # pragma: no cover
            _FONT = ImageFont.load_default()
    return _FONT


def _text(draw: Any, xy: tuple[int, int], text: str, fill: tuple[int, int, int] = (0, 0, 0)) -> None:
    draw.text(xy, text, fill=fill, font=_font())


def panel(width: int, belief: np.ndarray, t: float, taught: int, action: int, title: str) -> np.ndarray:
    """The strip under the world: time, demonstration and action, and one bar per behavior of Bel(B)."""
    from PIL import Image, ImageDraw

    m = len(belief)
    row, top, label_w, value_w = 18, 22, 62, 44
    height = top + m * row + 8
    strip = np.empty((height, width, 3), dtype=np.uint8)
    strip[:] = PANEL_BG
    strip[0, :] = (200, 200, 200)
    bar_x0, bar_x1 = label_w, max(label_w + 10, width - value_w)
    span = bar_x1 - bar_x0
    for j in range(m):
        y0 = top + j * row + 3
        y1 = y0 + row - 6
        strip[y0:y1, bar_x0:bar_x1] = (235, 235, 235)  # the bar's track: Bel = 1 fills it
        n = int(round(float(np.clip(belief[j], 0.0, 1.0)) * span))
        strip[y0:y1, bar_x0:bar_x0 + n] = COLORS[j % len(COLORS)]
        strip[y0:y1, bar_x0 + span // 2] = (160, 160, 160)  # 0.5
    image = Image.fromarray(strip)
    draw = ImageDraw.Draw(image)
    doing = f"robot: {runs.behavior_name(action)}" if action >= 0 else "robot: -"
    shown = f"taught: {runs.behavior_name(taught)}" if taught >= 0 else "taught: -"
    _text(draw, (6, 5), f"t = {t:.2f} s   {shown}   {doing}   {title}")
    for j in range(m):
        y = top + j * row + 3
        _text(draw, (6, y), runs.behavior_name(j))
        _text(draw, (bar_x1 + 4, y), f"{float(belief[j]):.2f}")
    return np.asarray(image, dtype=np.uint8)


def frame(world_image: np.ndarray, log: Mapping[str, np.ndarray], title: str) -> np.ndarray:
    """The world above the Bel(B) bars of the last tick in `log`."""
    belief = np.asarray(log["belief"], dtype=float)[-1]
    t = float(np.asarray(log["time"])[-1])
    taught = int(np.asarray(log["demonstrated"])[-1])
    action = int(np.asarray(log["action"])[-1])
    strip = panel(world_image.shape[1], belief, t, taught, action, title)
    return np.ascontiguousarray(np.concatenate([world_image, strip], axis=0))


def animate(spec: Mapping[str, Any], fps: float) -> tuple[list[np.ndarray], float]:
    """The frames of the run of `spec` and the frame rate they play in real time at."""
    from .. import _core as core

    rate = float(spec["rate_hz"])
    if fps > rate:
        raise ValueError(f"--fps {fps:g} is more than the control rate ({rate:g} Hz): allowed are 0 < fps <= rate")
    every = max(1, int(round(rate / fps)))
    ticks = int(round(float(spec["duration_s"]) * rate))
    scenario = core.Scenario.from_json(json.dumps(dict(spec)), str(spec.get("name", "<spec>")))
    loop, world = scenario.loop, scenario.world
    title = str(spec.get("name", ""))
    frames = []
    progress = Progress(ticks, label="animate ")
    done = 0
    try:
        while done < ticks:
            step = min(every, ticks - done)
            log = loop.run_ticks(step)
            done += step
            frames.append(frame(world.render(scale=SCALE, rays=True, trail=True), log, title))
            progress.update(done)
    finally:
        progress.close()
    return frames, rate / every


def file_name(spec: Mapping[str, Any], scenario: str) -> str:
    name = str(spec.get("name") or Path(scenario).stem)
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name) or "scenario"


def _animate(args: argparse.Namespace) -> int:
    if args.format == "mp4":
        _check_mp4()
    spec = resolve_spec(args.scenario, seed=args.seed, duration_s=args.duration)
    if args.fps > float(spec["rate_hz"]):
        raise ValueError(f"--fps {args.fps:g} is more than the scenario's control rate ({float(spec['rate_hz']):g} Hz): "
                         f"allowed are 0 < fps <= rate")
    out = output_folder(args.out)
    frames, fps = animate(spec, args.fps)
    if not frames:
        raise ValueError(f"--duration {args.duration:g} gives no frame: give at least one control tick")
    from ..video import write_video

    path = write_video(frames, out / f"{file_name(spec, args.scenario)}.{args.format}", fps=fps)
    h, w = frames[0].shape[:2]
    print(f"{len(frames)} frames ({w}x{h}) at {fps:g} fps of {spec.get('name', args.scenario)} "
          f"(seed {spec['seed']}, {float(spec['duration_s']):g} s)")
    print(f"wrote {path}")
    return 0


def add_parser(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("animate", help="an animated GIF (or MP4) of a run: the world and Bel(B)",
                       description="Runs a scenario tick by tick and writes DIR/<scenario>.gif: the world with "
                                   "its range rays above a bar chart of Bel(B), with the simulated time.")
    add_scenario_argument(p)
    add_common(p, out="results/animate", seed=None)
    scenario_seed_help(p)
    p.add_argument("--duration", type=positive_float, default=20.0, metavar="S",
                   help="simulated seconds (default 20)")
    p.add_argument("--fps", type=positive_float, default=10.0, metavar="F",
                   help="frames per simulated second, at most the control rate (default 10)")
    p.add_argument("--format", choices=("gif", "mp4"), default="gif",
                   help="gif (Pillow) or mp4 (needs imageio and imageio-ffmpeg) (default gif)")
    p.set_defaults(handler=_animate)
