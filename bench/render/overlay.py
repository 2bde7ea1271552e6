"""What TinyRenderer cannot draw, drawn on its image: per force an arrow whose head is at the contact point and
which points the way the force acts on the arm (its length scaled by the force); per hand push its moving target
(a ring) and its goal (a cross); and the panel's text: the controller's label, the time, each force in newtons."""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from bench.render.camera import Camera
from bench.util.figures import PALETTE

PUSH_ARROW_M_PER_N = 0.006  # world length of an arrow per newton: a 40 N push draws 0.24 m on a 0.41 m forearm
CONTACT_ARROW_M_PER_N = 0.03  # a contact task's 2-12 N on Wang and Li's 1.2 m arm: 12 N draws 0.36 m
MIN_FORCE_N = 0.05  # below this no arrow is drawn (the push is not acting)
ARROW_WIDTH_PX = 3
HEAD_PX = 9.0
MARKER_PX = 5  # a hand's target ring's radius and its goal cross's half-width
TEXT_RGB = (20, 20, 20)
# Pushes take the palette from its end (controllers' colours come from its start in the report's figures).
FORCE_COLOURS = tuple(PALETTE[i] for i in (3, 4, 1, 6, 8, 5))


def force_colour(k: int) -> tuple[int, int, int]:
    """The RGB colour of force (push) k."""
    text = FORCE_COLOURS[k % len(FORCE_COLOURS)].lstrip("#")
    return tuple(int(text[i : i + 2], 16) for i in (0, 2, 4))


@functools.cache
def _font(size_px: int) -> ImageFont.ImageFont | ImageFont.FreeTypeFont:
    try:
        return ImageFont.load_default(size=size_px)
    except (TypeError, OSError):  # no FreeType in this Pillow: its fixed bitmap font
        return ImageFont.load_default()


def arrow_pixels(
    camera: Camera, point_m: np.ndarray, force_n: np.ndarray, m_per_n: float
) -> tuple[np.ndarray, np.ndarray]:
    """(tail, head) in pixels of the arrow of one force: the head at the contact point, the tail m_per_n x |F|
    back along the force (the force pushes from the tail toward the head)."""
    tail_m = point_m - m_per_n * force_n
    tail, head = camera.project(np.array([tail_m, point_m]))
    return tail, head


def _arrow(draw: ImageDraw.ImageDraw, tail: np.ndarray, head: np.ndarray, colour: tuple[int, int, int]) -> None:
    along = head - tail
    length = float(np.hypot(*along))
    if length < 1e-6:
        return
    unit = along / length
    normal = np.array([-unit[1], unit[0]])
    head_len = min(HEAD_PX, length)
    base = head - head_len * unit
    draw.line([tuple(tail), tuple(base)], fill=colour, width=ARROW_WIDTH_PX)
    wing = 0.5 * head_len
    draw.polygon([tuple(head), tuple(base + wing * normal), tuple(base - wing * normal)], fill=colour)


def _hand_markers(
    draw: ImageDraw.ImageDraw, camera: Camera, target_m: np.ndarray, goal_m: np.ndarray, colour: tuple[int, int, int]
) -> None:
    """A hand push's goal as a cross and its target, where it is now on its way there, as a ring."""
    (gx, gy), (tx, ty) = camera.project(np.array([goal_m, target_m]))
    r = MARKER_PX
    draw.line([(gx - r, gy - r), (gx + r, gy + r)], fill=colour, width=2)
    draw.line([(gx - r, gy + r), (gx + r, gy - r)], fill=colour, width=2)
    draw.ellipse([(tx - r, ty - r), (tx + r, ty + r)], outline=colour, width=2)


def draw_overlay(
    image: np.ndarray,
    camera: Camera,
    *,
    label: str,
    time_s: float,
    points_m: np.ndarray,
    forces_n: np.ndarray,
    force_names: Sequence[str],
    targets_m: np.ndarray | None = None,
    goals_m: np.ndarray | None = None,
    m_per_n: float = PUSH_ARROW_M_PER_N,
    ended: bool = False,
    show_time: bool = True,
) -> np.ndarray:
    """The rendered image with the arrows, the hands' markers and the text drawn on it (a new array). targets_m and
    goals_m (k, 3): each hand push's target now and its goal, nan for other forces and outside the hand's push
    (the markers show whatever the force: a hand ahead of its target pushes with 0 N). show_time: write the clock (an
    animation writes it in its first panel only: the time is common, and a still panel then stays unchanged
    from frame to frame, which the GIF stores in a few bytes)."""
    picture = Image.fromarray(image)
    draw = ImageDraw.Draw(picture)
    height = camera.height_px
    font = _font(max(10, height // 18))
    lines = []
    if targets_m is not None and goals_m is not None:
        for k, (target, goal) in enumerate(zip(targets_m, goals_m, strict=True)):
            if np.all(np.isfinite(target)) and np.all(np.isfinite(goal)):
                _hand_markers(draw, camera, target, goal, force_colour(k))
    for k, (point, force) in enumerate(zip(points_m, forces_n, strict=True)):
        magnitude = float(np.linalg.norm(force))
        if magnitude >= MIN_FORCE_N:
            tail, head = arrow_pixels(camera, point, force, m_per_n)
            _arrow(draw, tail, head, force_colour(k))
            lines.append((f"{force_names[k]}: {magnitude:5.1f} N", force_colour(k)))
    margin = max(3, height // 60)
    draw.text((margin, margin), label, fill=TEXT_RGB, font=font)
    step = font.size + 2 if hasattr(font, "size") else 12
    for i, (text, colour) in enumerate(lines):
        draw.text((margin, margin + step * (i + 1)), text, fill=colour, font=font)
    clock = (f"t = {time_s:5.1f} s" if show_time else "") + (" (run ended)" if ended else "")
    if clock:
        draw.text((margin, height - margin - step), clock.strip(), fill=TEXT_RGB, font=font)
    return np.asarray(picture)
