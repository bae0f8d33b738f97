"""Physical constants shared by every sub-package (SI units).

One value of each: the DEM engine, the virtual laboratory tests, the bucket statics and the
drivetrain all take gravity and the default steel from here.
"""

from __future__ import annotations

__all__ = [
    "GRAVITY",
    "STEEL_DENSITY",
    "STEEL_POISSON_RATIO",
    "STEEL_SHEAR_MODULUS",
    "STEEL_YOUNGS_MODULUS",
]

GRAVITY = 9.81
"""Gravitational acceleration [m/s^2]. The value of the DEM literature and of LIGGGHTS'
examples; the standard gravity of ISO 80000-3 (9.80665 m/s^2) differs by 0.035 %, below the
uncertainty of every loader figure the toolkit computes."""

STEEL_DENSITY = 7850.0
"""Structural steel density [kg/m^3] (EN 10025 steels; EDEM's default steel)."""

STEEL_POISSON_RATIO = 0.3
"""Poisson's ratio of steel [-]."""

STEEL_SHEAR_MODULUS = 7.0e10
"""Shear modulus of steel as a DEM wall material [Pa] (EDEM's generic steel, G = 70 GPa)."""

STEEL_YOUNGS_MODULUS = 2.0 * STEEL_SHEAR_MODULUS * (1.0 + STEEL_POISSON_RATIO)
"""Young's modulus consistent with the shear modulus and Poisson ratio [Pa] (E = 2 G (1 + nu))."""
