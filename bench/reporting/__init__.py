"""`touchbench report`: an HTML + Markdown report built only from results directories (never simulates).

Modules: load (results files -> run records), stats and tables (numbers), samples (per-sample trace
data), figures / contact / skin (matplotlib figures, object API on Agg), document (the report as data),
html and markdown (its two renderings), build (the whole, written atomically).
"""

from bench.reporting.build import REPORT_HTML, REPORT_MD, build_document, build_report
from bench.reporting.load import ResultsError, load_results

__all__ = ["REPORT_HTML", "REPORT_MD", "ResultsError", "build_document", "build_report", "load_results"]
