"""Frame rendering and animation files: GIF with Pillow, MP4 through an ffmpeg pipe.

:class:`FrameRenderer` draws the still parts of a figure once and, for every
frame, only the artists that change (blitting on the Agg canvas): tick labels
and legends are not laid out again for each frame.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np

from ._load import ExportError

__all__ = ["FrameRenderer", "GifSink", "Mp4Sink", "ffmpeg_available", "sink_for"]


class FrameRenderer:
    """Render ``fig`` as RGB frames, redrawing only ``moving`` artists each time."""

    def __init__(self, fig, moving: list, dpi: int) -> None:
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        fig.set_dpi(dpi)
        self.fig = fig
        self.canvas = FigureCanvasAgg(fig)
        self.moving = list(moving)
        for a in self.moving:
            a.set_animated(True)
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(fig.bbox)

    def render(self) -> np.ndarray:
        """The current state as an ``(h, w, 3)`` uint8 image."""
        self.canvas.restore_region(self.background)
        for a in self.moving:
            self.fig.draw_artist(a)
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


class GifSink:
    """Frames collected and saved as one looping GIF by Pillow."""

    def __init__(self, path: Path, fps: int) -> None:
        self.path, self.fps = Path(path), int(fps)
        self.images: list = []

    def add(self, rgb: np.ndarray) -> None:
        from PIL import Image

        img = Image.fromarray(rgb)
        self.images.append(img.quantize(colors=128, method=Image.Quantize.FASTOCTREE))

    def close(self) -> None:
        first, *rest = self.images
        duration = max(1, round(1000 / self.fps))
        first.save(self.path, save_all=True, append_images=rest, duration=duration, loop=0)

    def abort(self) -> None:
        self.images.clear()


def ffmpeg_available() -> bool:
    """Whether matplotlib finds an ffmpeg executable (needed for MP4)."""
    from matplotlib import animation

    return bool(animation.writers.is_available("ffmpeg"))


class Mp4Sink:
    """Raw RGB frames piped to ffmpeg (H.264, yuv420p; odd sizes padded by one pixel)."""

    def __init__(self, path: Path, fps: int) -> None:
        self.path, self.fps = Path(path), int(fps)
        self.proc: subprocess.Popen | None = None

    def _start(self, h: int, w: int) -> subprocess.Popen:
        import matplotlib

        cmd = [
            str(matplotlib.rcParams["animation.ffmpeg_path"]),
            "-y", "-loglevel", "error",
            "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{w}x{h}", "-r", str(self.fps),
            "-i", "-",
            "-an", "-vcodec", "libx264", "-pix_fmt", "yuv420p",
            "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            str(self.path),
        ]  # fmt: skip
        return subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)

    def add(self, rgb: np.ndarray) -> None:
        if self.proc is None:
            self.proc = self._start(*rgb.shape[:2])
        self.proc.stdin.write(np.ascontiguousarray(rgb).tobytes())

    def close(self) -> None:
        if self.proc is None:
            raise ExportError(f"{self.path}: no frame to write")
        self.proc.stdin.close()
        err = self.proc.stderr.read().decode(errors="replace").strip()
        if self.proc.wait() != 0:
            last = err.splitlines()[-1] if err else f"exit code {self.proc.returncode}"
            raise ExportError(f"{self.path}: ffmpeg failed ({last})")

    def abort(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()


def sink_for(out: Path, scratch: Path, fps: int) -> GifSink | Mp4Sink:
    """The sink for ``out``'s type, writing to ``scratch``."""
    suffix = out.suffix.lower()
    if suffix == ".gif":
        return GifSink(scratch, fps)
    if suffix == ".mp4":
        if not ffmpeg_available():
            raise ExportError(
                f"{out}: --out: an MP4 needs ffmpeg, which is not installed; use .gif"
            )
        return Mp4Sink(scratch, fps)
    raise ExportError(f"{out}: --out: unknown animation type; end the name in .gif or .mp4")
