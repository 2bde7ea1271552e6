"""The one error of rendering: a ResultsError (the report notes it per scenario), naming the file or choice."""

from __future__ import annotations

from bench.reporting.load import ResultsError


class RenderError(ResultsError):
    """A render request that cannot be met: an unknown scenario, controller or seed, a missing or malformed
    trace (its path named), an output format this machine cannot write."""
