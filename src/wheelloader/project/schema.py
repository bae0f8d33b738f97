"""The project file: one YAML describing a design job, validated before any DEM work.

A project names the bulk material and its site measurements, the loader classes whose shovel
force is wanted, optional machine measurements for the mechanical calibration, the
drivetrain, and which computations to run (the method: "Research on Shovel-Force Prediction
and Power-Matching Optimization of a Large-Tonnage Electric Wheel Loader", Applied Sciences
2024, sections 5-6: static calibration from bulk density and angle of repose, mechanical
calibration from a machine's cylinder curves or its measured shovel force, the shovel force
of each class by DEM, the power matching of the 35 t electric loader). SI units throughout,
angles in degrees; every field's unit and range is in its description.

Paths in the file are relative to the file's folder. :func:`load_project` reads and checks
everything cheap - the schema (unknown keys are errors), the material file, the measured
curves and forces, the classes against the bucket catalog, the drivetrain - and raises one
:class:`~wheelloader.errors.InputError` naming the file and field for the first problem.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import Field, field_validator, model_validator

from ..config import ConfigModel, load_yaml, quantity
from ..errors import InputError

__all__ = [
    "COMPUTATIONS",
    "Project",
    "MaterialSection",
    "StaticCalibrationSection",
    "PaperCalibrationSection",
    "MechanicalSection",
    "TableSection",
    "CosimSection",
    "DrivetrainSection",
    "RunSection",
    "LoadedProject",
    "load_project",
]

COMPUTATIONS = (
    "static_calibration",
    "paper_calibration",
    "mechanical_calibration",
    "shovel_table",
    "cosimulation",
    "power_matching",
)
"""The computations a project can ask for (``run.compute``), in the order they run."""


def _catalog_class(value: str) -> str:
    from ..bucket.catalog import CLASS_NAMES

    value = str(value).strip()
    if value not in CLASS_NAMES:
        raise ValueError(f"class {value!r} is not in the bucket catalog ({', '.join(CLASS_NAMES)})")
    return value


class MaterialSection(ConfigModel):
    """The bulk material and what was measured on site (the static calibration's targets)."""

    file: str = Field(
        ...,
        description="bulk-material YAML (schema: wheelloader.calibration.BulkMaterial), "
        "relative to the project file",
    )
    repose_angle_deg: float = quantity(..., unit="deg", gt=0, lt=90, description="measured angle of repose")
    bulk_density_kg_m3: float | None = quantity(
        None,
        unit="kg/m^3",
        gt=0,
        lt=25000,
        description="measured bulk density (absent: the particle density of the file is kept)",
    )
    pedestal_angle_deg: float | None = quantity(
        None,
        unit="deg",
        gt=0,
        lt=90,
        description="second test: measured pedestal-pour angle (narrows the set)",
    )


class StaticCalibrationSection(ConfigModel):
    """How the static calibration searches (restitution, static and rolling friction)."""

    method: Literal["grid", "bp", "bayes"] = Field("bayes", description="grid | bp | bayes")
    budget: int | None = Field(
        None,
        ge=2,
        le=256,
        description="most repose-angle DEM runs [1] (bayes default "
        "16; grid/bp: levels = floor(budget^(1/3))), allowed [2, 256]",
    )
    tolerance_deg: float = quantity(1.0, unit="deg", gt=0, le=10, description="accepted repose-angle error")
    count: int | None = Field(
        None, ge=50, le=200000, description="particles per repose test [1] (absent: the material file's)"
    )


class PaperCalibrationSection(ConfigModel):
    """The paper's own static calibration on the DEM, beside the Bayesian one (PAPER section 5,
    steps 2-3): the six-factor screening (2^(6-1) fractional factorial + centre points, 0.5x and
    1.5x the file's values), the three calibration factors taken from its result (the largest
    main effects, the particle density left to the density calibration), their full factorial
    and the BP network's inverse, verified by one DEM run."""

    levels: int = Field(
        4,
        ge=2,
        le=6,
        description="levels per factor of the full factorial [1] "
        "(the paper's 4: 4^3 = 64 runs), allowed [2, 6]",
    )
    center_points: int = Field(
        3, ge=0, le=16, description="centre runs of the screening [1], allowed [0, 16]"
    )
    count: int | None = Field(
        None,
        ge=50,
        le=200000,
        description="particles per repose test [1] "
        "(absent: the static calibration's, else the material file's)",
    )


class MechanicalSection(ConfigModel):
    """The machine measurement the particle-bucket interaction is fitted to (PAPER section 5,
    steps 4-5): measured cylinder curves (repeats averaged) or the measured peak shovel force."""

    machine_class: str = Field(..., alias="class", description="catalog class of the measured machine")
    curves: list[str] = Field(
        default_factory=list, description="measured shoveling curves CSV, one per repeat (relative paths)"
    )
    shovel_force_N: float | None = quantity(
        None, unit="N", gt=0, lt=1e8, description="measured peak shovel force (without curves)"
    )
    method: Literal["factorial", "bp", "bayes"] = Field("bayes", description="factorial | bp | bayes")
    budget: int | None = Field(
        None, ge=2, le=64, description="most DEM runs, bayes only [1], allowed [2, 64]"
    )
    scale: float = quantity(5.0, unit="1", ge=1, le=20, description="coarse-graining factor of the pile")

    model_config = {**ConfigModel.model_config, "populate_by_name": True}

    @field_validator("machine_class")
    @classmethod
    def _check_class(cls, v: str) -> str:
        return _catalog_class(v)

    @model_validator(mode="after")
    def _one_measurement(self) -> MechanicalSection:
        if bool(self.curves) == (self.shovel_force_N is not None):
            raise ValueError("give measured curves or shovel_force_N, exactly one")
        if self.budget is not None and self.method != "bayes":
            raise ValueError(f"budget applies to method bayes only ({self.method} runs the 3^3 factorial)")
        return self


class TableSection(ConfigModel):
    """The shovel-force table: the standard S1 pass of each class by DEM beside Eq. 1."""

    classes: list[str] = Field(
        default_factory=lambda: ["3t", "5t", "7t", "9t", "12t", "15t", "35t"],
        description="catalog classes to predict",
    )
    scale: float = quantity(5.0, unit="1", ge=1, le=20, description="coarse-graining factor of the piles")
    measured: str | None = Field(
        None,
        description="measured forces CSV (loader, shovel_force_kN, "
        "bucket_width_m, bucket_depth_m[, insertion_depth_m]); absent: the "
        "paper's 5 t row (160 kN)",
    )

    @field_validator("classes")
    @classmethod
    def _classes(cls, v: list[str]) -> list[str]:
        out: list[str] = []
        for c in v:
            c = _catalog_class(c)
            if c not in out:
                out.append(c)
        if not out:
            raise ValueError("at least one class")
        return out


class CosimSection(ConfigModel):
    """The two-way co-simulation of one class's traction and the DEM pile."""

    machine_class: str = Field("35t", alias="class", description="catalog class with a drivetrain (35t)")
    strategies: list[Literal["equal", "fixed", "load", "slip-control"]] = Field(
        default_factory=lambda: ["slip-control"], min_length=1, description="torque-split strategies to run"
    )
    interval_s: float = quantity(0.01, unit="s", gt=0, le=0.05, description="coupling interval")
    approach_speed_m_s: float = quantity(1.0, unit="m/s", ge=0.05, le=3.0, description="speed at the face")
    scale: float | None = quantity(
        None, unit="1", ge=1, le=20, description="coarse-graining factor (absent: the table's, same pile)"
    )

    model_config = {**ConfigModel.model_config, "populate_by_name": True}

    @field_validator("machine_class")
    @classmethod
    def _check_class(cls, v: str) -> str:
        return _catalog_class(v)


class DrivetrainSection(ConfigModel):
    """The electric drivetrain to match (PAPER section 6)."""

    vehicle: str = Field("35t", description="bundled drivetrain name (35t) or a vehicle YAML (relative path)")
    allowed_slip: float = quantity(0.2, unit="1", gt=0, lt=1, description="slip of an axle's traction limit")
    insertion_speed_m_s: float = quantity(
        0.5, unit="m/s", gt=0, le=5, description="speed up to which full shovel torque is needed"
    )


class RunSection(ConfigModel):
    """How the job runs (no effect on the numbers except through ``seed``)."""

    compute: list[
        Literal[
            "static_calibration",
            "paper_calibration",
            "mechanical_calibration",
            "shovel_table",
            "cosimulation",
            "power_matching",
        ]
    ] = Field(
        default_factory=lambda: [c for c in COMPUTATIONS if c != "paper_calibration"],
        description="computations to run (default: all but the paper's calibration sequence, ~100 repose "
        "tests); the mechanical calibration runs only with a mechanical section",
    )
    workers: int | None = Field(
        None, ge=1, le=1024, description="local worker processes of the sweeps [1] (absent: the cores)"
    )
    seed: int = Field(0, ge=0, description="seed of every DEM run and design [1]")


class Project(ConfigModel):
    """A design job (module doc): material and site tests in, report out."""

    name: str = Field("project", min_length=1, max_length=80, description="title of the report")
    material: MaterialSection = Field(..., description="the bulk material and its site measurements")
    static_calibration: StaticCalibrationSection = Field(
        default_factory=StaticCalibrationSection, description="how the static calibration searches"
    )
    paper_calibration: PaperCalibrationSection = Field(
        default_factory=PaperCalibrationSection, description="the paper's screening + factorial + BP sequence"
    )
    mechanical: MechanicalSection | None = Field(
        None, description="machine measurement for the mechanical calibration (absent: none runs)"
    )
    table: TableSection = Field(default_factory=TableSection, description="the shovel-force table")
    cosimulation: CosimSection = Field(default_factory=CosimSection, description="the coupled pass")
    drivetrain: DrivetrainSection = Field(default_factory=DrivetrainSection, description="the drivetrain")
    run: RunSection = Field(default_factory=RunSection, description="computations, workers, seed")


class LoadedProject:
    """A validated project and what its files hold: ``project`` (:class:`Project`), ``path``,
    ``material`` (:class:`~wheelloader.calibration.BulkMaterial`), ``curves`` (measured
    curves or None), ``measured`` (measured force rows, N), ``vehicle`` (the drivetrain),
    ``file_digests`` (SHA-256 of every input file, for the stage keys)."""

    def __init__(
        self,
        project: Project,
        path: Path,
        material: Any,
        curves: Any,
        measured: list[Any],
        vehicle: Any,
        file_digests: dict[str, str],
    ) -> None:
        self.project = project
        self.path = path
        self.material = material
        self.curves = curves
        self.measured = measured
        self.vehicle = vehicle
        self.file_digests = file_digests

    def wants(self, computation: str) -> bool:
        """Whether ``computation`` (one of :data:`COMPUTATIONS`) runs in this project."""
        if computation == "mechanical_calibration" and self.project.mechanical is None:
            return False
        return computation in self.project.run.compute


def _resolve(base: Path, value: str, field: str, source: str) -> Path:
    path = Path(value).expanduser()
    path = path if path.is_absolute() else base / path
    if not path.is_file():
        raise InputError(
            field=field, value=value, allowed=f"an existing file (not found: {path})", source=source
        )
    return path


def _digest(path: Path) -> str:
    import hashlib

    return hashlib.sha256(path.read_bytes()).hexdigest()


def load_project(path: str | Path) -> LoadedProject:
    """Read and check the project file ``path`` and every file it names (module doc); raises
    :class:`~wheelloader.errors.InputError` naming the file and field. No DEM run starts."""
    from ..bucket import load_class
    from ..calibration.material import load_bulk_material
    from ..calibration.workflow import check_calibration_request

    path = Path(path)
    if path.suffix.lower() not in (".yaml", ".yml"):
        raise InputError(field="project file", value=str(path), allowed="a .yaml or .yml file")
    project = load_yaml(path, Project)
    src = str(path)
    base = path.resolve().parent
    digests: dict[str, str] = {}
    mat_path = _resolve(base, project.material.file, "material.file", src)
    material = load_bulk_material(mat_path)
    digests["material.file"] = _digest(mat_path)
    sc, m = project.static_calibration, project.material
    try:
        check_calibration_request(
            sc.method,
            m.repose_angle_deg,
            sc.tolerance_deg,
            m.bulk_density_kg_m3,
            m.pedestal_angle_deg,
            sc.count,
        )
    except InputError as exc:
        raise InputError(f"material / static_calibration: {exc}", source=src) from None
    curves = None
    mech = project.mechanical
    if mech is not None:
        machine = load_class(mech.machine_class)
        if mech.curves:
            from ..calibration.curves import read_curves

            files = [_resolve(base, c, f"mechanical.curves[{i}]", src) for i, c in enumerate(mech.curves)]
            curves = read_curves(files, machine)
            digests["mechanical.curves"] = "".join(_digest(f) for f in files)
    from ..empirical.io import bundled_measurements_path, read_measurements

    if project.table.measured is not None:
        meas_path = _resolve(base, project.table.measured, "table.measured", src)
    else:
        meas_path = bundled_measurements_path()
    measured = read_measurements(meas_path)
    digests["table.measured"] = _digest(meas_path)
    from ..shovel.cosim import vehicle_for

    co = project.cosimulation
    if "cosimulation" in project.run.compute:
        try:
            vehicle_for(load_class(co.machine_class))
        except InputError as exc:
            raise InputError(
                field="cosimulation.class", value=co.machine_class, allowed=str(exc.allowed), source=src
            ) from None
    vehicle = _load_vehicle(project.drivetrain.vehicle, base, src, digests)
    return LoadedProject(project, path, material, curves, measured, vehicle, digests)


def _load_vehicle(name: str, base: Path, src: str, digests: dict[str, str]) -> Any:
    from ..drivetrain import load_vehicle

    if not name.lower().endswith((".yaml", ".yml")):
        try:
            return load_vehicle(name)
        except InputError as exc:
            raise InputError(
                field="drivetrain.vehicle", value=name, allowed=str(exc.allowed), source=src
            ) from None
    file = _resolve(base, name, "drivetrain.vehicle", src)
    digests["drivetrain.vehicle"] = _digest(file)
    return load_vehicle(file)
