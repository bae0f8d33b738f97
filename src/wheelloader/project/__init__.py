"""Projects: one YAML file describing a design job, one command, one report.

A project file (:mod:`.schema`) names the bulk material and its site measurements, the loader
classes, optional machine measurements, the drivetrain and the computations wanted;
:func:`run_project` (:mod:`.runner`) runs the stages (:mod:`.stages`: density and static
calibration -> mechanical calibration -> shovel-force table -> co-simulation -> power matching,
after "Research on Shovel-Force Prediction and Power-Matching Optimization of a Large-Tonnage
Electric Wheel Loader", Applied Sciences 2024, sections 5-6), each stored under a hash of its
inputs and reused, and writes the report (:mod:`wheelloader.report.project`). This package
orchestrates; the physics is in the sub-packages it calls.
"""

from .runner import ProjectRun, StageOutcome, check_out_dir, run_project
from .schema import COMPUTATIONS, LoadedProject, Project, load_project
from .stages import STAGES

__all__ = [
    "COMPUTATIONS",
    "LoadedProject",
    "Project",
    "ProjectRun",
    "STAGES",
    "StageOutcome",
    "check_out_dir",
    "load_project",
    "run_project",
]
