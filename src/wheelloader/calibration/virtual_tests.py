"""Virtual laboratory tests on the DEM engine: bulk density and angle of repose.

One module per test, all sized from the particle's volume-equivalent diameter ``d`` [m]:

* :mod:`.bulk_density` - poured bulk density in a square container, and the particle-density loop;
* :mod:`.repose_cylinder` - angle of repose by the lifted cylinder;
* :mod:`.repose_pour` - poured heap on a pedestal disc or on the plate (fixed funnel);
* :mod:`.repose_slice` - periodic-slice ridge, poured or drained (low seed scatter, for calibration);
* :mod:`.repose` - one entry for the repose geometries, from the material file's validated spec;
* :mod:`.lab` - what they share: particle sizes, insertion, run-until-rest, meshes.

This module keeps the names of the single module the tests used to be, so
``from wheelloader.calibration.virtual_tests import ...`` keeps working.
"""

from __future__ import annotations

from .bulk_density import (
    BulkDensityResult,
    bulk_density_test,
    calibrate_particle_density,
    measure_bulk_density,
    run_bulk_density_from_config,
)
from .lab import LabObjects, disc_mesh, tube_mesh
from .repose import (
    REPOSE_METHODS,
    SLICE_METHODS,
    check_repose_spec,
    repose_angle_test,
    repose_simulation,
    repose_test,
    run_repose_from_config,
)
from .repose_result import ReposeTestResult, average_replicates, replicate_seeds
from .repose_slice import SLICE_FILL_ASPECT, SLICE_MIN_COUNT, SLICE_POUR_EXCESS, SLICE_RIM_DIAMETERS

__all__ = [
    "replicate_seeds",
    "run_bulk_density_from_config",
    "ReposeTestResult",
    "BulkDensityResult",
    "repose_angle_test",
    "repose_test",
    "bulk_density_test",
    "measure_bulk_density",
    "calibrate_particle_density",
    "repose_simulation",
    "run_repose_from_config",
    "average_replicates",
    "check_repose_spec",
    "LabObjects",
    "tube_mesh",
    "disc_mesh",
    "REPOSE_METHODS",
    "SLICE_METHODS",
    "SLICE_FILL_ASPECT",
    "SLICE_MIN_COUNT",
    "SLICE_POUR_EXCESS",
    "SLICE_RIM_DIAMETERS",
]
