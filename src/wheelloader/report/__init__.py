"""End-to-end report: the ``make demo`` job (calibrate -> shovel force -> power match)."""

from .demo import DemoSummary, StageReport, run_demo

__all__ = ["DemoSummary", "StageReport", "run_demo"]
