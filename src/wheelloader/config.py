"""YAML configuration files validated by pydantic v2 models.

Conventions for every config model:

* derive from :class:`ConfigModel` (unknown keys are errors, so typos surface);
* declare numeric fields with :func:`quantity`, which records the SI unit and
  the physical range both as pydantic constraints and in the description;
* load files with :func:`load_yaml`, which turns any validation failure into an
  :class:`~wheelloader.errors.InputError` naming the file, field path, value and
  allowed range.

Every YAML file a user gives is read by :func:`read_yaml`, a ``yaml.SafeLoader``
that also refuses duplicate mapping keys (naming the key and its line), names a
tag outside plain YAML (``!!python/...``) as a forbidden tag, and bounds the
size of the document after alias expansion (a "billion laughs" file fails at
once, before anything is built from it). Numeric fields are strict: a boolean
or a quoted number is refused, as are NaN, infinities and magnitudes above
:data:`PLAUSIBLE_MAGNITUDE` (SI units).
"""

from __future__ import annotations

import math
import numbers
import re
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, ValidationInfo, field_validator

from .errors import InputError, short_repr
from .validation import PLAUSIBLE_MAGNITUDE, interval_text

__all__ = ["ConfigModel", "quantity", "load_yaml", "read_yaml", "parse_yaml", "validate_mapping",
           "format_validation_error", "dump_yaml", "PLAUSIBLE_MAGNITUDE", "MAX_YAML_NODES",
           "MAX_YAML_BYTES"]

M = TypeVar("M", bound=BaseModel)

MAX_YAML_NODES = 100_000
"""Most YAML nodes a file may hold once its aliases are expanded (config files have hundreds)."""
MAX_YAML_BYTES = 4 * 1024 * 1024
"""Largest YAML file read [bytes]."""


def _check_typed(annotation: Any, value: Any) -> None:
    """Apply :func:`_check_number` wherever ``annotation`` asks for a float or an int: the
    value itself, the items of a list or tuple, the values of a dict, an Optional's content.
    Unions with text, booleans or models are left to pydantic."""
    if value is None:
        return
    if annotation in (float, int):
        _check_number(value)
        return
    origin = typing.get_origin(annotation)
    args = typing.get_args(annotation)
    if origin in (typing.Union, types.UnionType):
        rest = [a for a in args if a is not type(None)]
        if len(rest) == 1:
            _check_typed(rest[0], value)
    elif origin in (list, tuple) and isinstance(value, (list, tuple)):
        items = [a for a in args if a is not Ellipsis]
        if origin is tuple and Ellipsis not in args and len(items) == len(value):
            for a, v in zip(items, value, strict=True):
                _check_typed(a, v)
        elif len(items) == 1:
            for v in value:
                _check_typed(items[0], v)
    elif origin is dict and isinstance(value, dict) and len(args) == 2:
        for v in value.values():
            _check_typed(args[1], v)


def _check_number(value: Any) -> None:
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        what = "a boolean" if isinstance(value, bool) else f"a {type(value).__name__}"
        raise ValueError(f"expected a number, got {what}")
    if not math.isfinite(value):
        raise ValueError("expected a finite number")
    if abs(value) > PLAUSIBLE_MAGNITUDE:
        raise ValueError(f"implausibly large (beyond {PLAUSIBLE_MAGNITUDE:g} in SI units)")


class ConfigModel(BaseModel):
    """Base of all config models: extra keys forbidden, values validated on assignment.

    Numeric fields (``float``, ``int``, optional, in a list, tuple or dict) are strict: booleans and text
    (YAML ``true``, ``'3200'``) are refused, and so are NaN, infinities and magnitudes above
    :data:`PLAUSIBLE_MAGNITUDE`; an int is accepted where a float belongs.
    """

    model_config = ConfigDict(extra="forbid", validate_assignment=True, frozen=False)

    @field_validator("*", mode="before")
    @classmethod
    def _strict_numbers(cls, value: Any, info: ValidationInfo) -> Any:
        field = cls.model_fields.get(info.field_name or "")
        if field is not None:
            _check_typed(field.annotation, value)
        return value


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
    reason = str(first.get("msg", "invalid")).removeprefix("Value error, ")
    where = f"{source}: " if source else ""
    if first.get("type") == "missing":
        text = f"{where}{path} is required"
    else:
        value = first.get("input")
        if isinstance(value, float) and not math.isfinite(value):
            value = str(value)
        text = f"{where}{path} = {short_repr(value)}: {reason}"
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


class _SafeLoader(yaml.SafeLoader):
    """``yaml.SafeLoader`` that refuses duplicate keys in a mapping (the last would win)."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                first = seen.get(key)
            except TypeError:
                continue  # unhashable: SafeConstructor reports it
            line = key_node.start_mark.line + 1
            if first is not None:
                raise _YamlRefused(f"duplicate key {short_repr(key)} at line {line} (first at line "
                                   f"{first}); each key may appear once in a mapping")
            seen[key] = line
        return super().construct_mapping(node, deep=deep)


# YAML 1.2 floats: PyYAML resolves YAML 1.1, where ``1.0e7`` or ``1e7`` (no exponent sign) is
# text; unquoted they are numbers here, so the strict number check can refuse real text
_SafeLoader.yaml_implicit_resolvers = {k: list(v) for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_SafeLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


class _YamlRefused(Exception):
    """A YAML document refused before or while it is built (the message says why)."""


# merge keys (``<<: *base``) are plain YAML too; their expansion is bounded like any alias
_PLAIN_TAGS = (frozenset(_SafeLoader.yaml_constructors) - {None}) | {"tag:yaml.org,2002:merge"}


def _tag_text(tag: str) -> str:
    return "!!" + tag[len("tag:yaml.org,2002:"):] if tag.startswith("tag:yaml.org,2002:") else tag


def _check_nodes(root: yaml.Node) -> None:
    """Refuse tags outside plain YAML, recursive aliases and documents that expand (through
    aliases) to more than :data:`MAX_YAML_NODES` nodes; linear in the file's size."""
    size: dict[int, int] = {}
    active: set[int] = set()

    def visit(node: yaml.Node, depth: int) -> int:
        key = id(node)
        if key in size:
            return size[key]
        if key in active:
            raise _YamlRefused(f"recursive alias at line {node.start_mark.line + 1}")
        if depth > 200:
            raise _YamlRefused("nested more than 200 levels deep")
        if node.tag not in _PLAIN_TAGS:
            raise _YamlRefused(f"forbidden tag {_tag_text(node.tag)} at line {node.start_mark.line + 1} "
                               "(only plain YAML: mappings, lists, text, numbers, booleans)")
        active.add(key)
        total = 1
        if isinstance(node, yaml.SequenceNode):
            total += sum(visit(child, depth + 1) for child in node.value)
        elif isinstance(node, yaml.MappingNode):
            total += sum(visit(k, depth + 1) + visit(v, depth + 1) for k, v in node.value)
        active.discard(key)
        if total > MAX_YAML_NODES:
            raise _YamlRefused(f"expands to more than {MAX_YAML_NODES} values through its aliases "
                               f"(at line {node.start_mark.line + 1}); write the values out instead")
        size[key] = total
        return total

    visit(root, 0)


def parse_yaml(text: str, source: str) -> Any:
    """Parse YAML text with the package's safe loader (see the module doc); InputError naming
    ``source`` for a syntax error, a duplicate key, a forbidden tag or an alias bomb."""
    loader = _SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _check_nodes(node)
        return loader.construct_document(node)
    except _YamlRefused as exc:
        raise InputError(f"{source}: {exc}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        raise InputError(f"{source}: not valid YAML{line}") from None
    except RecursionError:
        raise InputError(f"{source}: nested too deeply to be a config file") from None
    finally:
        loader.dispose()


def read_yaml(path: str | Path) -> Any:
    """Read a YAML file with the package's safe loader (plain data: dicts, lists, str, numbers).

    Raises InputError for a missing or unreadable file, one over :data:`MAX_YAML_BYTES`, a
    syntax error (with its line), a duplicate key, a forbidden tag or an alias bomb.
    """
    path = Path(path)
    try:
        if path.exists() and not path.is_file() and not path.is_dir():
            # a pipe or a device (/dev/zero) would block or never end
            raise InputError(f"{path}: not a regular file (a pipe or a device); give a YAML file")
        if path.stat().st_size > MAX_YAML_BYTES:
            raise InputError(f"{path}: file is {path.stat().st_size} bytes, a config file may have at "
                             f"most {MAX_YAML_BYTES}")
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError(f"{path}: file not found") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not UTF-8 text (byte {exc.start} is "
                         f"{exc.object[exc.start:exc.start + 1]!r}); "
                         "save the file as UTF-8") from None
    except (IsADirectoryError, PermissionError) as exc:
        raise InputError(f"{path}: cannot read ({exc.__class__.__name__})") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror or exc.__class__.__name__})") from None
    return parse_yaml(text, str(path))


def load_yaml(path: str | Path, model: type[M]) -> M:
    """Read a YAML file (:func:`read_yaml`) and validate it against ``model``.

    Raises InputError for a missing file, a YAML syntax error (with its line), a refused
    document (:func:`read_yaml`) or any field that fails validation.
    """
    data = read_yaml(path)
    if data is None:
        raise InputError(f"{path}: file is empty")
    return validate_mapping(model, data, str(path))


def dump_yaml(model: BaseModel, path: str | Path) -> Path:
    """Write a config model back to YAML (round-trips through :func:`load_yaml`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(model.model_dump(mode="json"), sort_keys=False), encoding="utf-8")
    return path
