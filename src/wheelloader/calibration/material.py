"""Bulk-material files: the particle shape, the DEM material, its interactions and the virtual tests.

A bulk-material YAML (``examples/materials/ore.yaml`` is the worked example) holds
everything a virtual laboratory test needs, in SI units::

    name: crushed-ore
    particle: {shape: triple_sphere, sphere_radius_m: 0.005, spacing: 0.7,
               scale_low: 0.9, scale_high: 1.1}
    material: {density_kg_m3: 2700, poisson_ratio: 0.25, shear_modulus_pa: 1.0e7}
    interaction: {restitution: 0.5, static_friction: 0.5, rolling_friction: 0.1,
                  rolling_model: edem_standard}
    wall: {density_kg_m3: 7850, poisson_ratio: 0.3, shear_modulus_pa: 7.0e10,
           restitution: 0.5, static_friction: 0.5, rolling_friction: 0.05}
    bucket: {restitution: 0.5, static_friction: 0.6, rolling_friction: 0.05}   # optional
    repose_test: {method: lifted_cylinder, count: 600, lift_speed_m_s: 0.05}
    calibration: {bounds: {restitution: [0.2, 0.8], ...}}

``rolling_model`` names the rolling-friction convention (``edem_standard``: EDEM's
default, each particle's own radius; ``cdt``: LIGGGHTS, effective radius R*; ``epsd``),
so a coefficient calibrated in EDEM means the same here. ``bucket`` (optional) holds the
particle-bucket coefficients, the ones the mechanical calibration fits from a machine's
cylinder curves (the bucket is steel of the ``wall`` solid properties); without it the bucket
takes the ``wall`` coefficients. Piles do not depend on it, so one settled pile serves every
bucket interaction. A calibrated file is the same
model with the calibrated values and a ``calibrated`` record (method, targets, runs); the
mechanical calibration adds the ``bucket`` section and its ``bucket_calibrated`` record.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import Field, model_validator

from ..config import ConfigModel, dump_yaml, load_yaml, quantity, validate_mapping
from ..constants import STEEL_DENSITY, STEEL_POISSON_RATIO, STEEL_SHEAR_MODULUS
from ..errors import InputError

__all__ = [
    "ParticleShape",
    "SolidProperties",
    "ContactCoefficients",
    "WallSpec",
    "BucketInteraction",
    "BUCKET_FIELDS",
    "ReposeTestSpec",
    "BulkDensityTestSpec",
    "CalibrationSpec",
    "CalibrationRecord",
    "BulkMaterial",
    "load_bulk_material",
    "save_bulk_material",
]


class ParticleShape(ConfigModel):
    """Particle shape: ``sphere`` or the paper's ``triple_sphere`` (three equal spheres in a row)."""

    shape: Literal["sphere", "triple_sphere"] = "triple_sphere"
    sphere_radius_m: float = quantity(0.005, unit="m", gt=0, le=1.0, description="radius of each sphere")
    spacing: float = quantity(
        0.7, unit="1", gt=0, lt=2.0, description="centre distance of neighbouring spheres / sphere radius"
    )
    scale_low: float = quantity(1.0, unit="1", gt=0, le=10, description="smallest size scale factor")
    scale_high: float = quantity(1.0, unit="1", gt=0, le=10, description="largest size scale factor")

    @model_validator(mode="after")
    def _scales(self) -> ParticleShape:
        if self.scale_high < self.scale_low:
            raise ValueError("scale_high must be >= scale_low")
        return self


class SolidProperties(ConfigModel):
    """Solid (particle) properties: density, Poisson's ratio, shear modulus (EDEM convention)."""

    density_kg_m3: float = quantity(2700.0, unit="kg/m^3", gt=0, le=25000, description="particle density")
    poisson_ratio: float = quantity(0.25, unit="1", gt=-1, lt=0.5, description="Poisson's ratio")
    shear_modulus_pa: float = quantity(1e7, unit="Pa", gt=0, le=1e12, description="shear modulus")


class _AsInteraction:
    """``dem_interaction`` for a model with ``restitution``, ``static_friction`` and
    ``rolling_friction`` fields (dimensionless)."""

    def dem_interaction(self, rolling_model: str) -> Any:
        """These coefficients as a ``dem.Interaction`` with ``rolling_model``."""
        from .. import dem

        return dem.Interaction(
            restitution=self.restitution,  # type: ignore[attr-defined]
            static_friction=self.static_friction,  # type: ignore[attr-defined]
            rolling_friction=self.rolling_friction,  # type: ignore[attr-defined]
            rolling_model=rolling_model,
        )


class ContactCoefficients(_AsInteraction, ConfigModel):
    """Particle-particle contact coefficients (EDEM's interaction table)."""

    restitution: float = quantity(0.5, unit="1", gt=0, le=1, description="coefficient of restitution")
    static_friction: float = quantity(0.5, unit="1", ge=0, le=2, description="static friction coefficient")
    rolling_friction: float = quantity(0.1, unit="1", ge=0, le=1, description="rolling friction coefficient")
    rolling_model: Literal["edem_standard", "cdt", "epsd"] = "edem_standard"


class WallSpec(SolidProperties, ContactCoefficients):
    """Wall (steel plate, cylinder, container) material and particle-wall coefficients."""

    density_kg_m3: float = quantity(STEEL_DENSITY, unit="kg/m^3", gt=0, le=25000, description="wall density")
    poisson_ratio: float = quantity(
        STEEL_POISSON_RATIO, unit="1", gt=-1, lt=0.5, description="wall Poisson's ratio"
    )
    shear_modulus_pa: float = quantity(
        STEEL_SHEAR_MODULUS, unit="Pa", gt=0, le=1e12, description="wall shear modulus"
    )
    static_friction: float = quantity(0.5, unit="1", ge=0, le=2, description="particle-wall static friction")
    rolling_friction: float = quantity(
        0.05, unit="1", ge=0, le=1, description="particle-wall rolling friction"
    )


class BucketInteraction(_AsInteraction, ConfigModel):
    """Particle-bucket contact coefficients (EDEM's interaction table, particle against the
    bucket's steel). The bucket's solid properties are the ``wall`` ones; the rolling model is
    the particles'."""

    restitution: float = quantity(0.5, unit="1", gt=0, le=1, description="particle-bucket restitution")
    static_friction: float = quantity(
        0.5, unit="1", ge=0, le=2, description="particle-bucket static friction coefficient"
    )
    rolling_friction: float = quantity(
        0.05, unit="1", ge=0, le=1, description="particle-bucket rolling friction coefficient"
    )


#: bucket factor name -> its field in the ``bucket`` section (the mechanical calibration's factors)
BUCKET_FIELDS: dict[str, str] = {
    "bucket_restitution": "restitution",
    "bucket_static_friction": "static_friction",
    "bucket_rolling_friction": "rolling_friction",
}


class ReposeTestSpec(ConfigModel):
    """Angle-of-repose test settings (sizes scale with the particle size)."""

    method: Literal[
        "lifted_cylinder", "pedestal_pour", "funnel_pour", "slice_pedestal_drain", "slice_pedestal_pour"
    ] = "lifted_cylinder"
    count: int = Field(600, ge=50, le=200000, description="number of particles [1], allowed [50, 200000]")
    lift_speed_m_s: float = quantity(0.05, unit="m/s", gt=0, le=10, description="cylinder lift speed")
    aspect: float = quantity(
        1.5, unit="1", gt=0.2, le=5, description="settled fill height / cylinder diameter"
    )
    rest_time_s: float = quantity(
        0.4, unit="s", gt=0, le=60, description="time after the lift for the pile to rest"
    )
    max_time_s: float = quantity(6.0, unit="s", gt=0, le=600, description="simulated time limit of one test")
    n_sectors: int = Field(
        8, ge=3, le=64, description="azimuthal sectors of the angle fit [1], allowed [3, 64]"
    )
    slice_length_diameters: float = quantity(
        12.0,
        unit="1",
        ge=6,
        le=200,
        description="period along the ridge of the slice methods / particle equivalent diameter",
    )
    replicates: int = Field(
        1,
        ge=1,
        le=100,
        description="independent realizations (seeds) averaged per repose result [1], allowed [1, 100]",
    )


class BulkDensityTestSpec(ConfigModel):
    """Bulk-density test settings: a square container at least ``container_diameters`` wide."""

    container_diameters: float = quantity(
        10.0, unit="1", ge=10, le=100, description="container side / particle equivalent diameter"
    )
    fill_height_ratio: float = quantity(0.8, unit="1", gt=0.2, le=3, description="settled bed height / side")


class CalibrationSpec(ConfigModel):
    """Search box of the calibrated factors (name -> [low, high]) and the default method."""

    bounds: dict[str, tuple[float, float]] = Field(
        default_factory=lambda: {
            "restitution": (0.2, 0.8),
            "static_friction": (0.2, 1.0),
            "rolling_friction": (0.02, 0.4),
        }
    )
    method: Literal["grid", "bp", "bayes"] = "bayes"
    seed_scatter_deg: float | None = Field(
        None, gt=0.0, lt=30.0,
        description="seed-to-seed standard deviation of one repose test [deg], if measured: bayes "
        "keeps its GP noise at or above it",
    )
    explore_runs: int = Field(
        0, ge=0, le=64, description="bayes: runs (within the budget) that refine the consistent set"
    )

    @model_validator(mode="after")
    def _check(self) -> CalibrationSpec:
        from .designs import check_bounds

        try:
            check_bounds(self.bounds)
        except InputError as exc:
            raise ValueError(str(exc)) from None
        bucket = [name for name in self.bounds if name in BUCKET_FIELDS]
        if bucket:  # the repose test never touches the bucket: such a factor would be searched blind
            raise ValueError(
                f"{', '.join(bucket)}: a particle-bucket factor is calibrated by `wheelloader calibrate "
                "mechanical`, not by the repose test"
            )
        return self


class CalibrationRecord(ConfigModel):
    """How a calibrated file was obtained (written by ``wheelloader calibrate bulk`` as
    ``calibrated`` and by ``wheelloader calibrate mechanical`` as ``bucket_calibrated``)."""

    method: str
    targets: dict[str, float]
    simulated: dict[str, float]
    dem_runs: int
    converged: bool
    consistent_ranges: dict[str, tuple[float, float]] = Field(default_factory=dict)
    note: str = ""
    tolerances: dict[str, float] = Field(
        default_factory=dict, description="tolerance of each target (the target's unit)"
    )
    bounds: dict[str, tuple[float, float]] = Field(
        default_factory=dict, description="the search box of the calibrated factors"
    )
    runs: list[dict[str, float]] = Field(
        default_factory=list,
        description="every finished DEM run: the factor values and the simulated targets; a later "
        "calibration that moves these factors keeps to the set consistent with the targets by a "
        "surrogate fitted to them",
    )


class BulkMaterial(ConfigModel):
    """A bulk material for the DEM: particle, solid, interactions, walls, virtual-test settings."""

    name: str = "bulk-material"
    description: str = ""
    particle: ParticleShape = Field(default_factory=ParticleShape)
    material: SolidProperties = Field(default_factory=SolidProperties)
    interaction: ContactCoefficients = Field(default_factory=ContactCoefficients)
    wall: WallSpec = Field(default_factory=WallSpec)
    bucket: BucketInteraction | None = Field(
        None, description="particle-bucket coefficients (absent: the wall's)"
    )
    repose_test: ReposeTestSpec = Field(default_factory=ReposeTestSpec)
    bulk_density_test: BulkDensityTestSpec = Field(default_factory=BulkDensityTestSpec)
    calibration: CalibrationSpec = Field(default_factory=CalibrationSpec)
    calibrated: CalibrationRecord | None = None
    bucket_calibrated: CalibrationRecord | None = Field(
        None, description="how the bucket section was obtained (wheelloader calibrate mechanical)"
    )

    def with_factors(self, values: dict[str, float]) -> BulkMaterial:
        """A copy with screening/calibration factors replaced (names as in
        ``designs.SCREENING_FACTORS``, or the bucket factors of :data:`BUCKET_FIELDS`)."""
        data = self.model_dump()
        where = {
            "poisson_ratio": ("material", "poisson_ratio"),
            "particle_density": ("material", "density_kg_m3"),
            "shear_modulus": ("material", "shear_modulus_pa"),
            "restitution": ("interaction", "restitution"),
            "static_friction": ("interaction", "static_friction"),
            "rolling_friction": ("interaction", "rolling_friction"),
        }
        for name, key in BUCKET_FIELDS.items():
            where[name] = ("bucket", key)
        for name, value in values.items():
            if name not in where:
                raise InputError(field="factor", value=name, allowed=f"one of {', '.join(where)}")
            if where[name][0] == "bucket" and data["bucket"] is None:
                data["bucket"] = self.bucket_interaction().model_dump()
            section, key = where[name]
            data[section][key] = float(value)
        return validate_mapping(BulkMaterial, data)

    def factor_values(self) -> dict[str, float]:
        """The six screening factors of this material (SI units)."""
        return {
            "poisson_ratio": self.material.poisson_ratio,
            "particle_density": self.material.density_kg_m3,
            "shear_modulus": self.material.shear_modulus_pa,
            "restitution": self.interaction.restitution,
            "static_friction": self.interaction.static_friction,
            "rolling_friction": self.interaction.rolling_friction,
        }

    def bucket_interaction(self) -> BucketInteraction:
        """The particle-bucket coefficients: the ``bucket`` section, or the wall's without one."""
        if self.bucket is not None:
            return self.bucket
        w = self.wall
        return BucketInteraction(
            restitution=w.restitution, static_friction=w.static_friction, rolling_friction=w.rolling_friction
        )

    def bucket_factor_values(self) -> dict[str, float]:
        """The particle-bucket factors of :data:`BUCKET_FIELDS` (dimensionless)."""
        b = self.bucket_interaction()
        return {name: float(getattr(b, key)) for name, key in BUCKET_FIELDS.items()}

    # DEM objects ---------------------------------------------------------------
    def dem_objects(self) -> dict[str, Any]:
        """``Material``, ``Interaction`` (particle-particle), wall ``Material`` and ``Interaction``,
        bucket ``Material`` (the wall's steel under its own name) and ``Interaction``, the
        ``ClumpTemplate`` (None for plain spheres) and the size distribution (None if fixed)."""
        from .. import dem

        m = self.material
        ore = dem.Material(
            self.name,
            density=m.density_kg_m3,
            poisson_ratio=m.poisson_ratio,
            shear_modulus=m.shear_modulus_pa,
        )
        i = self.interaction
        pp = i.dem_interaction(i.rolling_model)
        w = self.wall
        steel = dem.Material(
            "wall", density=w.density_kg_m3, poisson_ratio=w.poisson_ratio, shear_modulus=w.shear_modulus_pa
        )
        # the walls take the particles' rolling model: one convention per material file
        pw = w.dem_interaction(i.rolling_model)
        bucket = dem.Material(
            "bucket", density=w.density_kg_m3, poisson_ratio=w.poisson_ratio, shear_modulus=w.shear_modulus_pa
        )
        pb = self.bucket_interaction().dem_interaction(i.rolling_model)
        p = self.particle
        template = (
            dem.ClumpTemplate.triple_sphere(radius=p.sphere_radius_m, spacing=p.spacing)
            if p.shape == "triple_sphere"
            else None
        )
        dist = None
        if p.scale_high > p.scale_low:
            from ..dem.distributions import Uniform

            dist = Uniform(p.scale_low, p.scale_high)
        return {
            "material": ore,
            "interaction": pp,
            "wall_material": steel,
            "wall_interaction": pw,
            "bucket_material": bucket,
            "bucket_interaction": pb,
            "template": template,
            "size_distribution": dist,
        }


def load_bulk_material(path: str | Path) -> BulkMaterial:
    """Read and validate a bulk-material YAML file (InputError naming file, field, value, range)."""
    return load_yaml(path, BulkMaterial)


def save_bulk_material(material: BulkMaterial, path: str | Path) -> Path:
    """Write a bulk-material YAML file that :func:`load_bulk_material` reads back."""
    return dump_yaml(material, path)
