"""Frames to files: an animated GIF (Pillow, already installed with matplotlib) or an MP4 (ffmpeg, when it is on
this machine). The GIF's palette is one for all frames, taken from the first frame and the overlay's colours, so
the same frames always give the same bytes; Pillow stores each frame as its change from the previous one."""

from __future__ import annotations

import io
import shutil
import subprocess
from collections.abc import Iterable
from pathlib import Path

import numpy as np
from PIL import Image

from bench.render.errors import RenderError
from bench.render.overlay import FORCE_COLOURS, TEXT_RGB, force_colour
from bench.util.atomic import write_bytes_atomic

GIF_COLOURS = 64
SUFFIXES = (".gif", ".mp4")


def check_output(path: Path) -> None:
    """RenderError before any rendering if this machine cannot write `path`'s format."""
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise RenderError(f"-o {path}: unknown format {suffix or '(no suffix)'!r} (accepted: {', '.join(SUFFIXES)})")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise RenderError(f"-o {path}: an .mp4 needs ffmpeg, which is not on this machine's PATH; write a .gif")
    if not path.parent.is_dir():
        raise RenderError(f"-o {path}: no such directory {path.parent}")


def _palette(first: np.ndarray, colours: int) -> Image.Image:
    """A palette image: the overlay's colours exactly (text, every force colour), then the first frame's
    colours reduced (median cut) to fill the rest."""
    overlay = [TEXT_RGB, *(force_colour(k) for k in range(len(FORCE_COLOURS)))]
    scene = Image.fromarray(first).quantize(
        colours - len(overlay), method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE
    )
    scene_rgb = scene.getpalette()[: 3 * (colours - len(overlay))]
    palette = Image.new("P", (1, 1))
    palette.putpalette([value for rgb in overlay for value in rgb] + scene_rgb)
    return palette


def gif_bytes(frames: Iterable[np.ndarray], fps: float, *, colours: int = GIF_COLOURS) -> bytes:
    """An animated GIF that loops, one palette for all frames, no dithering."""
    iterator = iter(frames)
    first = next(iterator, None)
    if first is None:
        raise RenderError("no frames to write")
    palette = _palette(first, colours)

    def indexed(frame: np.ndarray) -> Image.Image:
        return Image.fromarray(frame).quantize(palette=palette, dither=Image.Dither.NONE)

    images = [indexed(first), *(indexed(frame) for frame in iterator)]
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=round(1000.0 / fps), loop=0)
    return buffer.getvalue()


def _write_mp4(frames: Iterable[np.ndarray], path: Path, fps: float) -> None:
    iterator = iter(frames)
    first = next(iterator, None)
    if first is None:
        raise RenderError("no frames to write")
    height, width = first.shape[:2]
    command = [
        shutil.which("ffmpeg") or "ffmpeg",
        "-y",
        "-loglevel",
        "error",
        "-f",
        "rawvideo",
        "-pix_fmt",
        "rgb24",
        "-s",
        f"{width}x{height}",
        "-r",
        f"{fps:g}",
        "-i",
        "-",
        "-vf",
        "pad=ceil(iw/2)*2:ceil(ih/2)*2",  # H.264's 4:2:0 needs even sizes
        "-pix_fmt",
        "yuv420p",
        str(path),
    ]
    with subprocess.Popen(command, stdin=subprocess.PIPE, stderr=subprocess.PIPE) as process:
        try:
            for frame in _chain(first, iterator):
                process.stdin.write(np.ascontiguousarray(frame).tobytes())
            process.stdin.close()
        except BrokenPipeError:
            pass
        error = process.stderr.read().decode(errors="replace")
        if process.wait() != 0:
            raise RenderError(f"-o {path}: ffmpeg failed: {error.strip()[-500:]}")


def _chain(first: np.ndarray, rest: Iterable[np.ndarray]) -> Iterable[np.ndarray]:
    yield first
    yield from rest


def write_animation(frames: Iterable[np.ndarray], path: Path, fps: float) -> Path:
    """Write the frames as path's format (check_output first); returns path."""
    check_output(path)
    if path.suffix.lower() == ".gif":
        write_bytes_atomic(path, gif_bytes(frames, fps))
    else:
        _write_mp4(frames, path, fps)
    return path
