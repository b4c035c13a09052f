"""Write frames as a video, the format chosen by the file's extension.

imageio (BSD-2) writes every format here: ``.mp4`` (H.264, yuv420p, what every browser plays)
through imageio-ffmpeg, whose wheel carries its own static ffmpeg binary, so no system ffmpeg is
needed; ``.gif`` and ``.webp`` (animated) through Pillow, already installed with matplotlib.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from saytap_eval.errors import ToolError

SUFFIXES = (".mp4", ".gif", ".webp")
_MISSING = "clips need imageio and imageio-ffmpeg (dependencies of saytap-eval): pip install imageio imageio-ffmpeg"


def check_video_path(path: str | Path) -> Path:
    """``path`` when its extension is one we write, else ValueError naming the ones we do."""
    p = Path(path)
    if p.suffix.lower() not in SUFFIXES:
        raise ValueError(f"{path}: a video file must end in {', '.join(SUFFIXES)}")
    return p


def write_video(path: str | Path, frames: list[np.ndarray] | np.ndarray, fps: float) -> int:
    """Write ``frames`` ((H, W, 3) uint8 each) to ``path``; returns the file's size in bytes."""
    p = check_video_path(path)
    try:
        import imageio.v2 as iio
    except ImportError:
        raise ToolError(_MISSING) from None
    frames = [np.ascontiguousarray(f, dtype=np.uint8) for f in frames]
    if p.suffix.lower() == ".mp4":
        try:
            import imageio_ffmpeg  # noqa: F401  (imageio's ffmpeg plugin needs it)
        except ImportError:
            raise ToolError(_MISSING) from None
        # -movflags +faststart: the index first, so a browser starts playing before the whole file arrived
        with iio.get_writer(p, format="FFMPEG", mode="I", fps=fps, codec="libx264", pixelformat="yuv420p",
                            quality=6, macro_block_size=16, ffmpeg_log_level="error",
                            output_params=["-movflags", "+faststart", "-preset", "veryfast"]) as w:
            for f in frames:
                w.append_data(f)
    else:
        duration_ms = 1000.0 / fps
        kwargs = {"loop": 0}
        if p.suffix.lower() == ".webp":
            kwargs.update(quality=70)
        iio.mimwrite(p, frames, format=p.suffix.lower().lstrip(".").upper(), duration=duration_ms, **kwargs)
    return p.stat().st_size
