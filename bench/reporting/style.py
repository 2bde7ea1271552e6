"""Figure plumbing shared by the report's figures: one colour per controller, Agg canvases, PNG bytes.

Figures use matplotlib's object API (no pyplot, so no global figure registry and no GUI backend) and
are cleared as soon as their PNG is taken.
"""

from __future__ import annotations

import io
from collections.abc import Sequence

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

DPI = 90
# matplotlib's tab10 without its grey (kept for ground truth and annotations), then tab10's grey last.
PALETTE = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#bcbd22",
    "#17becf",
    "#7f7f7f",
)
TRUTH_COLOUR = "black"
ONSET_COLOUR = "0.35"
PUSH_SHADE = "#f3d9a4"


def controller_colours(controllers: Sequence[str], registry_order: Sequence[str]) -> dict[str, str]:
    """A colour per controller, fixed by its place in the registry (so the same in every report);
    controllers the registry does not know follow it, in the order given."""
    order = [*registry_order, *(name for name in controllers if name not in registry_order)]
    return {name: PALETTE[order.index(name) % len(PALETTE)] for name in controllers}


def new_figure(width_in: float, height_in: float) -> Figure:
    """A figure on an Agg canvas, laid out by constrained layout (which never warns as tight_layout does)."""
    fig = Figure(figsize=(width_in, height_in), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def new_stacked_figure(width_in: float, height_in: float, top_in: float, bottom_in: float) -> Figure:
    """A figure with fixed margins (in inches) for stacked panels: drawn once, about twice as fast to
    save as constrained layout, which matters for the one figure every scenario gets."""
    fig = Figure(figsize=(width_in, height_in))
    FigureCanvasAgg(fig)
    fig.subplots_adjust(
        left=0.95 / width_in, right=1 - 0.2 / width_in, top=1 - top_in / height_in, bottom=bottom_in / height_in
    )
    return fig


def png_bytes(fig: Figure) -> bytes:
    """The figure as PNG; the figure is cleared afterwards (its artists freed)."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI)
    fig.clear()
    return buffer.getvalue()
