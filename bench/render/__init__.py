"""`touchbench render`: recorded runs replayed as pictures, without re-simulating.

Modules: selection (which runs of a results directory), replay (a trace read for drawing), camera (the fixed
view and its projection), scene (a PyBullet DIRECT world posed at the recorded joint angles, drawn by the
software renderer), overlay (arrows and text drawn on the image: TinyRenderer draws no debug lines), animation
(frames of the selected runs side by side), writers (GIF, MP4 through ffmpeg). Errors are RenderError.
"""

from bench.render.animation import REPORT_FPS, REPORT_PANEL_PX, Animation, render_frames, report_animation
from bench.render.errors import RenderError
from bench.render.selection import Selection, select_runs
from bench.render.writers import check_output, write_animation

__all__ = [
    "REPORT_FPS",
    "REPORT_PANEL_PX",
    "Animation",
    "RenderError",
    "Selection",
    "check_output",
    "render_frames",
    "report_animation",
    "select_runs",
    "write_animation",
]
