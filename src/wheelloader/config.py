"""YAML configuration files validated by pydantic v2 models.

Conventions for every config model:

* derive from :class:`ConfigModel` (unknown keys are errors, so typos surface);
* declare numeric fields with :func:`quantity`, which records the SI unit and
  the physical range both as pydantic constraints and in the description;
* load files with :func:`load_yaml`, which turns any validation failure into an
  :class:`~wheelloader.errors.InputError` naming the file, field path, value and
  allowed range.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from .errors import InputError
from .validation import interval_text

__all__ = ["ConfigModel", "quantity", "load_yaml", "validate_mapping", "format_validation_error",
           "dump_yaml"]

M = TypeVar("M", bound=BaseModel)


class ConfigModel(BaseModel):
    """Base of all config models: extra keys forbidden, values validated on assignment."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True, frozen=False)


def quantity(
    default: Any = ...,
    *,
    unit: str,
    description: str = "",
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
) -> Any:
    """A numeric config field with an SI unit and a physical range.

    ``unit`` is written like ``"m"``, ``"kg/m^3"`` or ``"1"`` (dimensionless).
    The description is completed with the unit and the allowed interval, e.g.
    ``"bucket inner width [m], allowed (0, 10]"``.
    """
    text = f"{description} [{unit}], allowed {interval_text(gt, ge, lt, le)}".strip()
    return Field(
        default,
        description=text,
        gt=gt,
        ge=ge,
        lt=lt,
        le=le,
        allow_inf_nan=False,
        json_schema_extra={"unit": unit},
    )


def _field_path(loc: tuple[Any, ...]) -> str:
    parts: list[str] = []
    for item in loc:
        if isinstance(item, int):
            parts.append(f"[{item}]")
        else:
            parts.append(("." if parts else "") + str(item))
    return "".join(parts) or "(top level)"


def _allowed_for(model: type[BaseModel] | None, loc: tuple[Any, ...]) -> str | None:
    """The description of the field at ``loc`` (it states unit and range), if found."""
    current: Any = model
    info = None
    for item in loc:
        if isinstance(item, int) or current is None:
            continue
        fields = getattr(current, "model_fields", None)
        if not fields or item not in fields:
            return None
        info = fields[item]
        ann = info.annotation
        current = ann if isinstance(ann, type) and issubclass(ann, BaseModel) else None
        if current is None:  # Optional[Model] or list[Model]
            for arg in getattr(ann, "__args__", ()) or ():
                if isinstance(arg, type) and issubclass(arg, BaseModel):
                    current = arg
    return info.description if info is not None else None


def format_validation_error(
    exc: ValidationError, source: str | None = None, model: type[BaseModel] | None = None
) -> str:
    """One line: ``file: field.path = value: reason (allowed ...)``; counts further errors."""
    errors = exc.errors()
    first = errors[0]
    path = _field_path(tuple(first.get("loc", ())))
    reason = first.get("msg", "invalid")
    where = f"{source}: " if source else ""
    if first.get("type") == "missing":
        text = f"{where}{path} is required"
    else:
        value = first.get("input")
        if isinstance(value, float) and not math.isfinite(value):
            value = str(value)
        text = f"{where}{path} = {value!r}: {reason}"
    allowed = _allowed_for(model, tuple(first.get("loc", ())))
    if allowed and first.get("type") != "extra_forbidden":
        text += f" ({allowed})"
    if len(errors) > 1:
        text += f" [and {len(errors) - 1} more error(s)]"
    return text


def validate_mapping(model: type[M], data: Any, source: str | None = None) -> M:
    """Validate a plain mapping against ``model``; raise InputError with a one-line message."""
    if not isinstance(data, dict):
        raise InputError(f"expected a mapping of fields, got {type(data).__name__}", source=source)
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        raise InputError(format_validation_error(exc, source, model)) from None


def load_yaml(path: str | Path, model: type[M]) -> M:
    """Read a YAML file and validate it against ``model``.

    Raises InputError for a missing file, a YAML syntax error (with its line) or
    any field that fails validation.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: file not found") from None
    except (IsADirectoryError, PermissionError, UnicodeDecodeError) as exc:
        raise InputError(f"{path}: cannot read ({exc.__class__.__name__})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        raise InputError(f"{path}: not valid YAML{line}") from None
    if data is None:
        raise InputError(f"{path}: file is empty")
    return validate_mapping(model, data, str(path))


def dump_yaml(model: BaseModel, path: str | Path) -> Path:
    """Write a config model back to YAML (round-trips through :func:`load_yaml`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(model.model_dump(mode="json"), sort_keys=False), encoding="utf-8")
    return path
