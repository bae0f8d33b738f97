"""Working device of a wheel loader: bucket geometry, Z-bar linkage and the loader catalog.

* :class:`BucketDesign` / :class:`Bucket`: parametric bucket, ISO 7546 struck and heaped
  capacity, steel-shell mass and CG, watertight triangle mesh (STL in/out), and
  :func:`mesh_capacity` for a user's CAD bucket;
* :class:`LinkageDesign` / :class:`ZBarLinkage`: closed-form kinematics, inverse
  kinematics, Jacobian, cylinder forces by virtual work;
* :class:`Machine`: vehicle + bucket + linkage, SAE J732 / ISO 14397-2 ratings;
* :func:`catalog`, :func:`load_class`: bundled classes 3t ... 35t;
* :func:`bucket_motion`, :func:`cylinder_history`: strokes -> DEM motion, wrenches ->
  cylinder forces.

Frames: machine frame (x forward, z up, origin on the ground below the front axle);
bucket body frame (origin at the hinge pin, x along the floor to the cutting edge, y along
the pin to the left, z up); DEM world (x forward, y left, z up). SI units.
"""

from __future__ import annotations

from .catalog import CLASS_NAMES, catalog, class_config, load_class
from .demo import BucketDemoResult, demo_stage
from .geometry import Bucket, BucketDesign, BucketSummary, Capacity, fit_to_capacity, heap_volume
from .linkage import CylinderSpec, LinkageDesign, Pose, ZBarLinkage
from .machine import Machine, MachineConfig, MachineSummary, VehicleSpec, load_machine
from .meshcap import load_stl, mesh_capacity, shell_mass
from .trajectory import bucket_motion, bucket_quaternion, cylinder_history

__all__ = [
    "Bucket", "BucketDesign", "BucketSummary", "Capacity", "fit_to_capacity", "heap_volume",
    "mesh_capacity", "load_stl", "shell_mass",
    "CylinderSpec", "LinkageDesign", "ZBarLinkage", "Pose",
    "Machine", "MachineConfig", "MachineSummary", "VehicleSpec", "load_machine",
    "catalog", "load_class", "class_config", "CLASS_NAMES",
    "bucket_motion", "bucket_quaternion", "cylinder_history", "demo_stage",
    "BucketDemoResult",
]
