"""Pictures of a run: record frames of a World and write them as an animated GIF (Pillow) or MP4.

    import rapidadapt as ra
    from rapidadapt.video import record, write_video
    world = ra.World("static_obstacle")
    frames = record(world, ra.PolicyTeacher(), seconds=60)
    write_video(frames, "avoid.gif", fps=10)
"""
from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, List, Optional, Sequence, Union

import numpy as np

Controller = Union[Callable[[float, Any], Optional[int]], Any]


def _behavior(controller: Controller, world: Any) -> Optional[int]:
    command = getattr(controller, "command", None)
    return command(world.time, world) if command is not None else controller(world.time, world)


def record(world: Any, controller: Controller, seconds: float, rate_hz: float = 20.0, fps: float = 10.0,
           default: int = 0, scale: float = 60.0, **render_options: Any) -> List[np.ndarray]:
    """Drives ``world`` for ``seconds`` at ``rate_hz`` and returns frames rendered ``fps`` times a second.

    ``controller`` is a Teacher (its ``command(t, world)`` is used; ``episode_over`` restarts the
    world) or any function ``f(t, world) -> behavior | None``; ``None`` applies ``default``.
    """
    if not (seconds >= 0 and np.isfinite(seconds)):
        raise ValueError(f"record: seconds must be finite and >= 0, got {seconds}")
    if not (rate_hz > 0 and fps > 0 and np.isfinite(rate_hz) and np.isfinite(fps)):
        raise ValueError(f"record: rate_hz and fps must be finite and > 0, got {rate_hz}, {fps}")
    dt = 1.0 / rate_hz
    every = max(1, int(round(rate_hz / fps)))
    frames = [world.render(scale=scale, **render_options)]
    ticks = int(round(seconds * rate_hz))
    over = getattr(controller, "episode_over", None)
    for k in range(1, ticks + 1):
        b = _behavior(controller, world)
        world.apply(default if b is None else b)
        world.advance(dt)
        if over is not None and over(world.time, world):
            world.restart()
        if k % every == 0:
            frames.append(world.render(scale=scale, **render_options))
    return frames


def write_video(frames: Sequence[np.ndarray], path: Union[str, Path], fps: float = 10.0) -> Path:
    """Writes RGB frames (H, W, 3) uint8 as ``.gif`` (Pillow) or ``.mp4`` (imageio with ffmpeg)."""
    path = Path(path)
    if len(frames) == 0:
        raise ValueError("write_video: no frames")
    if not (fps > 0 and np.isfinite(fps)):
        raise ValueError(f"write_video: fps must be finite and > 0, got {fps}")
    arrays = [np.asarray(f) for f in frames]
    for i, a in enumerate(arrays):
        if a.ndim != 3 or a.shape[2] != 3 or a.dtype != np.uint8:
            raise ValueError(f"write_video: frame {i} has shape {a.shape} and dtype {a.dtype}; expected (H, W, 3) uint8")
    suffix = path.suffix.lower()
    if suffix == ".gif":
        from PIL import Image  # the 'plots' extra

        images = [Image.fromarray(a) for a in arrays]
        images[0].save(path, save_all=True, append_images=images[1:], duration=int(round(1000 / fps)), loop=0,
                       optimize=False)
    elif suffix == ".mp4":
        try:
            import imageio.v2 as imageio
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("write_video: .mp4 needs imageio and imageio-ffmpeg (pip install imageio imageio-ffmpeg); "
                              "or write a .gif") from e
        with imageio.get_writer(path, fps=fps, codec="libx264", macro_block_size=1) as writer:
            for a in arrays:
                writer.append_data(a)
    else:
        raise ValueError(f"write_video: unknown format '{suffix}' of {path}; allowed .gif, .mp4")
    return path


def save_run(world: Any, controller: Controller, seconds: float, path: Union[str, Path], rate_hz: float = 20.0,
             fps: float = 10.0, **options: Any) -> Path:
    """record() then write_video(): one call from a world and a controller to an animation file."""
    return write_video(record(world, controller, seconds, rate_hz=rate_hz, fps=fps, **options), path, fps=fps)
