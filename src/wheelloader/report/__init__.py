"""Reports: the project report (one self-contained HTML page, figures, tables and JSON from a
project run's stage results) and the former ``wheelloader demo`` stage chain."""

from .demo import DemoSummary, StageReport, run_demo
from .project import write_report

__all__ = ["DemoSummary", "StageReport", "run_demo", "write_report"]
